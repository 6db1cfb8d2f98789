// libFuzzer harness: the TOML config reader with --set overrides. Input: TOML text, then optionally a
// line "--set" followed by one override per line. Every key the document holds is read back with
// each getter (as the presets' readers do), variants are applied, and unknown keys are checked.
#include <functional>
#include <sstream>
#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "rsd/core/config.h"

// Dotted names of every leaf of a TOML document ({} when it does not parse).
std::vector<std::string> LeafKeys(const std::string& text) {
  std::vector<std::string> keys;
  toml::table root;
  try {
    root = toml::parse(text);
  } catch (const toml::parse_error&) {
    return keys;
  }
  std::function<void(const toml::table&, const std::string&)> walk = [&](const toml::table& t, const std::string& prefix) {
    for (const auto& [key, node] : t) {
      const std::string name = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
      if (node.is_table()) {
        walk(*node.as_table(), name);
      } else {
        keys.push_back(name);
      }
    }
  };
  walk(root, "");
  return keys;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t split = input.find("\n--set\n");
  const std::string toml = input.substr(0, split);
  rsd::fuzz::ExpectOnlyRsdErrors([&] {
    rsd::core::Config config = rsd::core::Config::FromString(toml, "fuzz.toml");
    if (split != std::string::npos) {
      std::istringstream lines(input.substr(split + 7));
      for (std::string line; std::getline(lines, line);) config.Override(line);
    }
    config.ApplyVariant("quality", "medium");
    for (const std::string& name : LeafKeys(toml)) {
      rsd::fuzz::ExpectOnlyRsdErrors([&] { config.GetInt(name, 0); });
      rsd::fuzz::ExpectOnlyRsdErrors([&] { config.GetDouble(name, 0.0); });
      rsd::fuzz::ExpectOnlyRsdErrors([&] { config.GetBool(name, false); });
      rsd::fuzz::ExpectOnlyRsdErrors([&] { config.GetString(name, ""); });
      rsd::fuzz::ExpectOnlyRsdErrors([&] { config.GetIntList(name, {}); });
    }
    for (const char* key : {"train.steps", "model.horizon", "plan.risk", "env.penalty"}) {
      rsd::fuzz::ExpectOnlyRsdErrors([&] { config.GetDouble(key, 1.0); });
    }
    config.CheckAllUsed();
  });
  return 0;
}
