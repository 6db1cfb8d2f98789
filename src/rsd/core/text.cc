#include "rsd/core/text.h"

#include "rsd/core/error.h"

namespace rsd::core {

std::vector<std::string> SplitList(std::string_view text) {
  std::vector<std::string> items;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    items.emplace_back(text.substr(start, comma == std::string_view::npos ? text.npos : comma - start));
    if (comma == std::string_view::npos) return items;
    start = comma + 1;
  }
}

std::vector<double> ParseNumbers(std::string_view text, std::string_view what) {
  std::vector<double> values;
  for (const std::string& item : SplitList(text)) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    RSD_CHECK(used > 0 && item.find_first_not_of(" \t\r", used) == std::string::npos,
              "{}: '{}' is not a number", what, item);
    values.push_back(v);
  }
  return values;
}

}  // namespace rsd::core
