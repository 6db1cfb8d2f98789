// Config: TOML presets plus `--set section.key=value` overrides, with strict key and type checking.
//
// A component reads its Options from a section; every read records the key as used and writes the
// value it resolved (file value, override, or the component's default) into the resolved table, so
// the run directory's config.toml lists every setting that produced the run. After all components
// have read their sections, CheckAllUsed() turns any key nobody read into an error that names it:
// a typo never silently falls back to a default.
//
//   rsd::core::Config config = rsd::core::Config::FromFile("configs/pointmass_cpu.toml");
//   config.Override("train.steps=2000");
//   int64_t steps = config.GetInt("train.steps", 1000);
//   config.CheckAllUsed();
//   config.WriteResolved(run_dir / "config.toml");
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace rsd::core {

class Config {
 public:
  Config();
  ~Config();
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;
  Config(const Config&);
  Config& operator=(const Config&);

  static Config FromFile(const std::filesystem::path& path);
  static Config FromString(std::string_view toml_text, std::string_view source_name = "<string>");

  // Applies "dotted.key=value"; the value is parsed as a TOML value (42, 0.5, true, "text", [1, 2])
  // and, if that fails, taken as a bare string. Overriding an existing key with another type is an
  // error naming the key and both types (an integer may replace a float).
  void Override(std::string_view assignment);
  void Override(const std::vector<std::string>& assignments);

  // Typed reads with a default. A present key of the wrong type is an error naming the key.
  // Integers are accepted where floats are expected.
  double GetDouble(std::string_view key, double default_value);
  int64_t GetInt(std::string_view key, int64_t default_value);
  bool GetBool(std::string_view key, bool default_value);
  std::string GetString(std::string_view key, std::string_view default_value);
  std::vector<int64_t> GetIntList(std::string_view key, const std::vector<int64_t>& default_value);

  bool Has(std::string_view key) const;

  // Preset variants: a preset may hold `[<table>.<name>.<section>]` tables (e.g. `[quality.expert.plan]`)
  // whose keys replace the base preset's when the variant `name` is selected (rsd train selects the
  // training data's recorded quality). Call it before the --set overrides so those still win. The
  // whole `<table>` is removed from the settings; every key of every variant, selected or not, must
  // name a key some component reads, which CheckAllUsed() enforces, so a typo in the expert variant
  // fails on medium data too. Returns the applied assignments ("plan.scale=3.0"), empty when the
  // preset has no such variant.
  std::vector<std::string> ApplyVariant(std::string_view table, std::string_view name);

  // Every key under `section` (e.g. "env") as "section.key=value" (value in TOML syntax), so one
  // config's settings can be replayed onto another with Override.
  std::vector<std::string> Assignments(std::string_view section) const;
  // The top-level tables of the given settings ("model", "train", …), in name order.
  std::vector<std::string> Sections() const;

  // Throws rsd::Error naming every key present in the file or overrides that no component read.
  void CheckAllUsed() const;

  // The resolved configuration as TOML text (every key that was read, with its resolved value).
  std::string ResolvedToml() const;
  // Writes ResolvedToml() atomically.
  void WriteResolved(const std::filesystem::path& path) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace rsd::core
