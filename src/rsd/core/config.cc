#include "rsd/core/config.h"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"

namespace rsd::core {

struct Config::State {
  std::string source;         // file name, for messages
  toml::table given;          // file contents plus overrides
  toml::table resolved;       // every key read, with the value used
  std::set<std::string> used;
  // Keys that preset variants (ApplyVariant) set, as "<table>.<name>.<key>" → "<key>", checked
  // against `used` by CheckAllUsed.
  std::map<std::string, std::string> variant_keys;
  std::set<std::string> from_set;  // keys given with --set, for messages
};

namespace {

// Levenshtein distance, for "did you mean" suggestions on a misspelt key.
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::vector<std::string> SplitKey(std::string_view key) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    parts.emplace_back(key.substr(start, dot == std::string_view::npos ? key.npos : dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  for (const auto& part : parts) {
    RSD_CHECK(!part.empty(), "config key '{}' has an empty part; write it as section.key", key);
  }
  return parts;
}

// Returns the table that holds the last part of `key`, creating intermediate tables.
toml::table& ParentTable(toml::table& root, const std::vector<std::string>& parts,
                         std::string_view key) {
  toml::table* table = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* child = table->get(parts[i]);
    if (child == nullptr) {
      table->insert(parts[i], toml::table{});
      child = table->get(parts[i]);
    }
    RSD_CHECK(child->is_table(), "config key '{}': '{}' is a value, not a section", key, parts[i]);
    table = child->as_table();
  }
  return *table;
}

const toml::node* Find(const toml::table& root, std::string_view key) {
  const toml::table* table = &root;
  const auto parts = SplitKey(key);
  for (size_t i = 0; i < parts.size(); ++i) {
    const toml::node* child = table->get(parts[i]);
    if (child == nullptr) return nullptr;
    if (i + 1 == parts.size()) return child;
    if (!child->is_table()) return nullptr;
    table = child->as_table();
  }
  return nullptr;
}

std::string TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::string: return "string";
    case toml::node_type::array: return "array";
    case toml::node_type::table: return "section";
    default: return "date/time";
  }
}

// "an integer", "a string": for messages.
std::string WithArticle(const std::string& noun) {
  return (noun.find_first_of("aeiou") == 0 ? "an " : "a ") + noun;
}

// A value may replace one of the same type; an integer may also replace a float.
bool CanReplace(const toml::node& existing, const toml::node& value) {
  return existing.type() == value.type() || (existing.is_floating_point() && value.is_integer());
}

void CollectLeaves(const toml::table& table, const std::string& prefix,
                   std::vector<std::string>& out) {
  for (const auto& [name, node] : table) {
    const std::string key = prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
    if (const toml::table* sub = node.as_table()) {
      CollectLeaves(*sub, key, out);
    } else {
      out.push_back(key);
    }
  }
}

}  // namespace

Config::Config() : state_(std::make_unique<State>()) {}
Config::~Config() = default;
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;
Config::Config(const Config& other) : state_(std::make_unique<State>(*other.state_)) {}
Config& Config::operator=(const Config& other) {
  state_ = std::make_unique<State>(*other.state_);
  return *this;
}

Config Config::FromString(std::string_view toml_text, std::string_view source_name) {
  Config config;
  config.state_->source = std::string(source_name);
  try {
    config.state_->given = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    RSD_FAIL("config {}: {} (line {}, column {})", source_name, e.description(),
             e.source().begin.line, e.source().begin.column);
  }
  return config;
}

Config Config::FromFile(const std::filesystem::path& path) {
  RSD_CHECK(std::filesystem::exists(path), "config file {} does not exist; presets live in configs/",
            path.string());
  return FromString(ReadFile(path), path.string());
}

void Config::Override(std::string_view assignment) {
  const size_t eq = assignment.find('=');
  RSD_CHECK(eq != std::string_view::npos && eq > 0,
            "--set '{}' is not of the form section.key=value", assignment);
  const std::string key(assignment.substr(0, eq));
  const std::string value_text(assignment.substr(eq + 1));
  // Parse the value as TOML; a bare word such as cvar:0.1 becomes a string.
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value_text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", value_text);
  }
  toml::node& value = *parsed.get("v");
  const auto parts = SplitKey(key);
  toml::table& parent = ParentTable(state_->given, parts, key);
  if (const toml::node* existing = parent.get(parts.back())) {
    RSD_CHECK(CanReplace(*existing, value),
              "--set {}: the config has {} there, but '{}' is {}", key, WithArticle(TypeName(*existing)),
              value_text, WithArticle(TypeName(value)));
  }
  parent.insert_or_assign(parts.back(), std::move(value));
  state_->from_set.insert(key);
}

void Config::Override(const std::vector<std::string>& assignments) {
  for (const auto& a : assignments) Override(a);
}

bool Config::Has(std::string_view key) const { return Find(state_->given, key) != nullptr; }

namespace {
template <typename T>
void Record(toml::table& resolved, std::string_view key, T value) {
  const auto parts = SplitKey(key);
  ParentTable(resolved, parts, key).insert_or_assign(parts.back(), std::move(value));
}
}  // namespace

double Config::GetDouble(std::string_view key, double default_value) {
  state_->used.emplace(key);
  double value = default_value;
  if (const toml::node* node = Find(state_->given, key)) {
    if (node->is_integer()) {
      value = static_cast<double>(node->as_integer()->get());
    } else {
      RSD_CHECK(node->is_floating_point(), "config {}: '{}' must be a number, got a {}",
                state_->source, key, TypeName(*node));
      value = node->as_floating_point()->get();
    }
  }
  Record(state_->resolved, key, value);
  return value;
}

int64_t Config::GetInt(std::string_view key, int64_t default_value) {
  state_->used.emplace(key);
  int64_t value = default_value;
  if (const toml::node* node = Find(state_->given, key)) {
    RSD_CHECK(node->is_integer(), "config {}: '{}' must be an integer, got a {}", state_->source,
              key, TypeName(*node));
    value = node->as_integer()->get();
  }
  Record(state_->resolved, key, value);
  return value;
}

bool Config::GetBool(std::string_view key, bool default_value) {
  state_->used.emplace(key);
  bool value = default_value;
  if (const toml::node* node = Find(state_->given, key)) {
    RSD_CHECK(node->is_boolean(), "config {}: '{}' must be true or false, got a {}",
              state_->source, key, TypeName(*node));
    value = node->as_boolean()->get();
  }
  Record(state_->resolved, key, value);
  return value;
}

std::string Config::GetString(std::string_view key, std::string_view default_value) {
  state_->used.emplace(key);
  std::string value(default_value);
  if (const toml::node* node = Find(state_->given, key)) {
    RSD_CHECK(node->is_string(), "config {}: '{}' must be a string, got a {}", state_->source, key,
              TypeName(*node));
    value = node->as_string()->get();
  }
  Record(state_->resolved, key, value);
  return value;
}

std::vector<int64_t> Config::GetIntList(std::string_view key,
                                        const std::vector<int64_t>& default_value) {
  state_->used.emplace(key);
  std::vector<int64_t> value = default_value;
  if (const toml::node* node = Find(state_->given, key)) {
    RSD_CHECK(node->is_array(), "config {}: '{}' must be an array of integers, got a {}",
              state_->source, key, TypeName(*node));
    value.clear();
    for (const toml::node& item : *node->as_array()) {
      RSD_CHECK(item.is_integer(), "config {}: '{}' must hold integers only", state_->source, key);
      value.push_back(item.as_integer()->get());
    }
  }
  toml::array array;
  for (int64_t v : value) array.push_back(v);
  Record(state_->resolved, key, std::move(array));
  return value;
}

std::vector<std::string> Config::ApplyVariant(std::string_view table, std::string_view name) {
  const std::string table_name(table);
  const toml::node* node = state_->given.get(table_name);
  if (node == nullptr) return {};
  RSD_CHECK(node->is_table(), "config {}: '{}' must be a section of variants such as [{}.expert.plan]",
            state_->source, table_name, table_name);
  const toml::table variants = *node->as_table();
  state_->given.erase(table_name);
  std::vector<std::string> applied;
  for (const auto& [variant_name, variant] : variants) {
    const std::string prefix = table_name + "." + std::string(variant_name.str());
    RSD_CHECK(variant.is_table(), "config {}: '{}' must be a section such as [{}.plan]", state_->source,
              prefix, prefix);
    std::vector<std::string> keys;
    CollectLeaves(*variant.as_table(), "", keys);
    for (const std::string& key : keys) {
      state_->variant_keys.emplace(prefix + "." + key, key);
      if (variant_name.str() != name) continue;
      const toml::node& value = *Find(*variant.as_table(), key);
      const auto parts = SplitKey(key);
      toml::table& parent = ParentTable(state_->given, parts, key);
      if (const toml::node* existing = parent.get(parts.back())) {
        RSD_CHECK(CanReplace(*existing, value),
                  "config {}: [{}] sets {} to a {}, but the base preset has a {} there", state_->source,
                  prefix, key, TypeName(value), TypeName(*existing));
      }
      std::ostringstream text;
      value.visit([&](const auto& v) {
        text << v;
        parent.insert_or_assign(parts.back(), v);
      });
      applied.push_back(key + "=" + text.str());
    }
  }
  return applied;
}

void Config::CheckAllUsed() const {
  std::vector<std::string> leaves;
  CollectLeaves(state_->given, "", leaves);
  std::vector<std::string> unknown;
  for (const auto& key : leaves) {
    if (state_->used.count(key) == 0) unknown.push_back(key);
  }
  for (const auto& [variant_key, key] : state_->variant_keys) {
    if (state_->used.count(key) == 0) unknown.push_back(variant_key);
  }
  if (unknown.empty()) return;
  // Each unknown key with where it came from and the closest key rsd reads, when one is close.
  std::vector<std::string> described;
  for (const std::string& key : unknown) {
    std::string best;
    size_t best_distance = std::max<size_t>(2, key.size() / 4) + 1;
    for (const std::string& known : state_->used) {
      const size_t distance = EditDistance(key, known);
      if (distance < best_distance) {
        best = known;
        best_distance = distance;
      }
    }
    std::string text = key;
    if (state_->from_set.count(key) > 0) text += " (from --set)";
    if (!best.empty()) text += " (did you mean " + best + "?)";
    described.push_back(text);
  }
  RSD_FAIL("config {}: unknown key(s) {}; check the spelling against the preset files in configs/",
           state_->source.empty() ? std::string("(defaults and --set)") : state_->source, fmt::join(described, ", "));
}

std::vector<std::string> Config::Assignments(std::string_view section) const {
  std::vector<std::string> out;
  const toml::node* node = Find(state_->given, section);
  if (node == nullptr || !node->is_table()) return out;
  std::vector<std::string> keys;
  CollectLeaves(*node->as_table(), std::string(section), keys);
  for (const std::string& key : keys) {
    std::ostringstream value;
    Find(state_->given, key)->visit([&](const auto& v) { value << v; });
    out.push_back(key + "=" + value.str());
  }
  return out;
}

std::vector<std::string> Config::Sections() const {
  std::vector<std::string> out;
  for (const auto& [key, node] : state_->given) {
    if (node.is_table()) out.emplace_back(key.str());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string Config::ResolvedToml() const {
  std::ostringstream out;
  out << toml::toml_formatter(state_->resolved) << "\n";
  return out.str();
}

void Config::WriteResolved(const std::filesystem::path& path) const {
  WriteFileAtomic(path, ResolvedToml());
}

}  // namespace rsd::core
