#include "rsd/core/config.h"

#include "test_util.h"

namespace rsd::core {
namespace {

constexpr const char* kPreset = R"(
[train]
steps = 1000
lr = 3e-4
name = "cpu"
[model]
seeds = [0, 1]
)";

TEST(Config, ReadsFileValuesAndDefaults) {
  Config c = Config::FromString(kPreset, "preset.toml");
  EXPECT_EQ(c.GetInt("train.steps", 5), 1000);
  EXPECT_DOUBLE_EQ(c.GetDouble("train.lr", 1.0), 3e-4);
  EXPECT_EQ(c.GetString("train.name", "x"), "cpu");
  EXPECT_EQ(c.GetIntList("model.seeds", {}), (std::vector<int64_t>{0, 1}));
  EXPECT_TRUE(c.GetBool("train.ema", true));  // absent: the default
}

TEST(Config, OverridesReplaceValuesAndAddKeys) {
  Config c = Config::FromString(kPreset);
  c.Override(std::vector<std::string>{"train.steps=20", "train.lr=1", "eval.risk=cvar:0.1"});
  EXPECT_EQ(c.GetInt("train.steps", 0), 20);
  EXPECT_DOUBLE_EQ(c.GetDouble("train.lr", 0), 1.0);  // an integer may replace a float
  EXPECT_EQ(c.GetString("eval.risk", ""), "cvar:0.1");  // a bare word becomes a string
}

TEST(Config, OverrideWithWrongTypeNamesKeyAndTypes) {
  Config c = Config::FromString(kPreset);
  RSD_EXPECT_ERROR(c.Override("train.steps=fast"), "train.steps");
  RSD_EXPECT_ERROR(c.Override("train.steps=fast"), "integer");
  RSD_EXPECT_ERROR(c.Override("steps"), "section.key=value");
}

TEST(Config, WrongTypeInFileNamesTheKey) {
  Config c = Config::FromString("[train]\nsteps = \"many\"\n", "p.toml");
  RSD_EXPECT_ERROR(c.GetInt("train.steps", 1), "'train.steps' must be an integer, got a string");
}

TEST(Config, UnknownKeysAreErrors) {
  Config c = Config::FromString(kPreset);
  c.Override("train.stpes=3");
  c.GetInt("train.steps", 0);
  c.GetDouble("train.lr", 0);
  c.GetString("train.name", "");
  c.GetIntList("model.seeds", {});
  RSD_EXPECT_ERROR(c.CheckAllUsed(), "train.stpes");
}

TEST(Config, ParseErrorsGiveTheLine) {
  RSD_EXPECT_ERROR(Config::FromString("[train]\nsteps = = 3\n", "bad.toml"), "line 2");
  RSD_EXPECT_ERROR(Config::FromFile("/nonexistent/x.toml"), "does not exist");
}

TEST(Config, ResolvedConfigRoundTrips) {
  Config c = Config::FromString(kPreset);
  c.Override("train.steps=7");
  c.GetInt("train.steps", 0);
  c.GetDouble("model.width", 256.5);  // default recorded too
  Config again = Config::FromString(c.ResolvedToml());
  EXPECT_EQ(again.GetInt("train.steps", 0), 7);
  EXPECT_DOUBLE_EQ(again.GetDouble("model.width", 0), 256.5);
  EXPECT_FALSE(again.Has("train.lr"));  // never read, so not part of the resolved config
}

}  // namespace
}  // namespace rsd::core

namespace rsd::core {
namespace {

// Assignments replays a section onto another config with the same values and types.
TEST(Config, AssignmentsReplayASection) {
  Config a = Config::FromString("[env]\nmax_steps = 200\nrisk_threshold = 10.0\nmodel_xml = \"my ant.xml\"\n[train]\nsteps = 3\n");
  const std::vector<std::string> env = a.Assignments("env");
  ASSERT_EQ(env.size(), 3u);
  Config b;
  b.Override(env);
  EXPECT_EQ(b.GetInt("env.max_steps", 0), 200);
  EXPECT_DOUBLE_EQ(b.GetDouble("env.risk_threshold", 0), 10.0);
  EXPECT_EQ(b.GetString("env.model_xml", ""), "my ant.xml");
  EXPECT_FALSE(b.Has("train.steps"));
  EXPECT_TRUE(a.Assignments("missing").empty());
}

constexpr const char* kPresetWithQualities = R"(
[plan]
scale = 10.0
steps = 20
[quality.expert.plan]
scale = 3.0
[quality.mixed.train]
steps = 4000
)";

// The selected variant's keys replace the base preset's; the others change nothing; --set, applied
// afterwards, still wins; and the variant table itself is not a setting CheckAllUsed complains about.
TEST(Config, SelectedVariantReplacesBaseKeysAndSetStillWins) {
  Config expert = Config::FromString(kPresetWithQualities, "hopper.toml");
  EXPECT_EQ(expert.ApplyVariant("quality", "expert"), (std::vector<std::string>{"plan.scale=3.0"}));
  EXPECT_DOUBLE_EQ(expert.GetDouble("plan.scale", 0), 3.0);
  EXPECT_EQ(expert.GetInt("plan.steps", 0), 20);
  EXPECT_EQ(expert.GetInt("train.steps", 1000), 1000);  // the mixed variant is not applied
  EXPECT_FALSE(expert.Has("quality"));
  expert.CheckAllUsed();

  Config medium = Config::FromString(kPresetWithQualities, "hopper.toml");
  EXPECT_TRUE(medium.ApplyVariant("quality", "medium").empty());
  EXPECT_DOUBLE_EQ(medium.GetDouble("plan.scale", 0), 10.0);
  EXPECT_EQ(medium.GetInt("plan.steps", 0), 20);
  EXPECT_EQ(medium.GetInt("train.steps", 1000), 1000);
  medium.CheckAllUsed();

  Config with_set = Config::FromString(kPresetWithQualities);
  with_set.ApplyVariant("quality", "expert");
  with_set.Override("plan.scale=5");
  EXPECT_DOUBLE_EQ(with_set.GetDouble("plan.scale", 0), 5.0);

  Config no_variants = Config::FromString(kPreset);
  EXPECT_TRUE(no_variants.ApplyVariant("quality", "expert").empty());
}

// A misspelt key in any variant, selected or not, is an error naming the variant's key; a variant
// may not change a key's type.
TEST(Config, VariantKeysAreCheckedEvenWhenNotSelected) {
  Config c = Config::FromString("[plan]\nscale = 10.0\n[quality.expert.plan]\nscael = 3.0\n", "hopper.toml");
  c.ApplyVariant("quality", "medium");
  c.GetDouble("plan.scale", 0);
  RSD_EXPECT_ERROR(c.CheckAllUsed(), "quality.expert.plan.scael");

  Config typed = Config::FromString("[plan]\nscale = 10.0\n[quality.expert.plan]\nscale = \"big\"\n", "hopper.toml");
  RSD_EXPECT_ERROR(typed.ApplyVariant("quality", "expert"), "[quality.expert] sets plan.scale to a string");

  Config flat = Config::FromString("quality = \"expert\"\n", "hopper.toml");
  RSD_EXPECT_ERROR(flat.ApplyVariant("quality", "expert"), "section of variants");
}

}  // namespace
}  // namespace rsd::core
