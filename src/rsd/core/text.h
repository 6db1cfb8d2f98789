// Small text parsers shared by the command line: comma lists and number lists, with errors that
// name the offending entry.
//
//   std::vector<std::string> risks = rsd::core::SplitList("cvar:0.1,mean");     // {"cvar:0.1", "mean"}
//   std::vector<double> state = rsd::core::ParseNumbers("0.5,0.2", "--state");  // {0.5, 0.2}
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rsd::core {

// Splits on commas; empty entries are kept (callers decide whether they are errors).
std::vector<std::string> SplitList(std::string_view text);

// Parses comma-separated numbers; a non-number is an rsd::Error naming `what` and the entry.
std::vector<double> ParseNumbers(std::string_view text, std::string_view what);

}  // namespace rsd::core
