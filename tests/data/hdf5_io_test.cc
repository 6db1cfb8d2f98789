#include <cmath>
#include <cstring>
#include <fstream>

#include "rsd/core/atomic_file.h"
#include "rsd/data/dataset_io.h"
#include "rsd/data/dataset_summary.h"
#include "rsd/data/hdf5_file.h"
#include "test_util.h"

namespace rsd::data {
namespace {

bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

OfflineDataset Example() {
  OfflineDataset d = testing::RandomEpisodes(11, 6, 9);
  // next_observations continue each episode; after an episode's last row, a state of its own.
  const std::vector<Episode> episodes = d.Episodes();  // from the flags, before next_observations
  d.next_observations = d.observations;
  for (const Episode& e : episodes) {
    for (int64_t t = e.begin; t < e.end; ++t) {
      for (int k = 0; k < d.obs_dim; ++k) {
        d.next_observations[t * d.obs_dim + k] =
            t + 1 < e.end ? d.observations[(t + 1) * d.obs_dim + k] : d.observations[t * d.obs_dim + k] + 0.125F;
      }
    }
  }
  d.infos["risky"].assign(d.size(), 0.0F);
  d.infos["penalized"].assign(d.size(), 0.0F);
  d.infos["risky"][1] = 1.0F;
  d.infos["penalized"][1] = 1.0F;
  d.rewards[0] = -0.1F / 3.0F;  // a value with no short decimal form
  d.metadata["env"] = "risky-pointmass";
  d.metadata["seed"] = "7";
  return d;
}

// Writes the D4RL columns of `d` with the raw writer, optionally leaving one out or corrupting one.
void WriteRaw(const std::filesystem::path& path, const OfflineDataset& d,
              const std::string& skip = "") {
  Hdf5File f = Hdf5File::Create(path, path.string());
  const auto rows = static_cast<hsize_t>(d.size());
  if (skip != "observations") {
    f.WriteFloats("observations", d.observations, {d.observations.size() / d.obs_dim,
                                                   static_cast<hsize_t>(d.obs_dim)});
  }
  if (skip != "actions") {
    f.WriteFloats("actions", d.actions, {d.actions.size() / d.act_dim, static_cast<hsize_t>(d.act_dim)});
  }
  f.WriteFloats("rewards", d.rewards, {rows});
  f.WriteFlags("terminals", d.terminals);
  f.WriteFlags("timeouts", d.timeouts);
}

TEST(D4rlIo, RoundTripIsBitExact) {
  testing::TempDir dir;
  const OfflineDataset d = Example();
  SaveD4rl(d, dir / "d.h5");
  const OfflineDataset r = LoadD4rl(dir / "d.h5");
  EXPECT_EQ(r.obs_dim, d.obs_dim);
  EXPECT_EQ(r.act_dim, d.act_dim);
  EXPECT_TRUE(SameBits(r.observations, d.observations));
  EXPECT_TRUE(SameBits(r.actions, d.actions));
  EXPECT_TRUE(SameBits(r.rewards, d.rewards));
  EXPECT_TRUE(SameBits(r.next_observations, d.next_observations));
  EXPECT_EQ(r.terminals, d.terminals);
  EXPECT_EQ(r.timeouts, d.timeouts);
  ASSERT_EQ(r.infos.size(), 2U);
  EXPECT_TRUE(SameBits(r.infos.at("risky"), d.infos.at("risky")));
  EXPECT_EQ(r.metadata, d.metadata);
}

// The same dataset gives the same bytes (no timestamps in the file), so a seed reproduces a file.
TEST(D4rlIo, SavingTwiceGivesIdenticalFiles) {
  testing::TempDir dir;
  SaveD4rl(Example(), dir / "a.h5");
  SaveD4rl(Example(), dir / "b.h5");
  EXPECT_EQ(core::ReadFile(dir / "a.h5"), core::ReadFile(dir / "b.h5"));
}

TEST(D4rlIo, SaveIsAtomicOnInvalidData) {
  testing::TempDir dir;
  SaveD4rl(Example(), dir / "d.h5");
  OfflineDataset bad = Example();
  bad.rewards[3] = NAN;
  RSD_EXPECT_ERROR(SaveD4rl(bad, dir / "d.h5"), "non-finite");
  EXPECT_EQ(LoadD4rl(dir / "d.h5").size(), Example().size());  // old file intact
}

TEST(D4rlIo, MissingKey) {
  testing::TempDir dir;
  WriteRaw(dir / "m.h5", Example(), "actions");
  RSD_EXPECT_ERROR(LoadD4rl(dir / "m.h5"), "missing key 'actions'");
}

TEST(D4rlIo, RowMismatch) {
  testing::TempDir dir;
  OfflineDataset d = Example();
  d.actions.resize(d.actions.size() - d.act_dim);  // one row short
  WriteRaw(dir / "r.h5", d);
  RSD_EXPECT_ERROR(LoadD4rl(dir / "r.h5"),
                   fmt::format("key 'actions' has {} rows, 'observations' has {}", d.size() - 1,
                               d.size()));
}

TEST(D4rlIo, NaNNamesKeyAndRow) {
  testing::TempDir dir;
  OfflineDataset d = Example();
  d.observations[4 * d.obs_dim + 1] = NAN;
  WriteRaw(dir / "n.h5", d);
  RSD_EXPECT_ERROR(LoadD4rl(dir / "n.h5"), "key 'observations' has a non-finite value (nan) at row 4");
}

TEST(D4rlIo, WrongRank) {
  testing::TempDir dir;
  const OfflineDataset d = Example();
  {
    Hdf5File f = Hdf5File::Create(dir / "k.h5", "k.h5");
    f.WriteFloats("observations", d.observations, {d.observations.size()});
  }
  RSD_EXPECT_ERROR(LoadD4rl(dir / "k.h5"), "key 'observations' has rank 1, expected a matrix");
}

// A dataset created with a shape but never written holds no data: HDF5 reads it as fill values, so
// a file of a few kilobytes can claim 10^12 rows. The reader must refuse it before allocating
// (found by fuzz_dataset), not try to allocate terabytes.
TEST(D4rlIo, ShapeLargerThanTheStoredDataIsRefusedBeforeAllocating) {
  testing::TempDir dir;
  {
    Hdf5File f = Hdf5File::Create(dir / "huge.h5", "huge.h5");
    const hsize_t dims[2] = {1000000000000ULL, 4};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t d = H5Dcreate2(f.id(), "observations", H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(d, 0);
    H5Dclose(d);
    H5Sclose(space);
  }
  EXPECT_LT(std::filesystem::file_size(dir / "huge.h5"), 100000U);
  RSD_EXPECT_ERROR(LoadD4rl(dir / "huge.h5"), "key 'observations' claims shape 1000000000000x4");
}

TEST(D4rlIo, NotHdf5) {
  testing::TempDir dir;
  core::WriteFileAtomic(dir / "x.h5", "observations,actions\n1,2\n");
  RSD_EXPECT_ERROR(LoadD4rl(dir / "x.h5"), "is not an HDF5 file");
  RSD_EXPECT_ERROR(LoadD4rl(dir / "absent.h5"), "does not exist");
}

TEST(D4rlIo, ActionsOutsideDeclaredBounds) {
  testing::TempDir dir;
  OfflineDataset d = Example();
  d.metadata["act_low"] = "-1";
  d.metadata["act_high"] = "1";
  d.actions[2 * d.act_dim + 1] = 1.5F;
  SaveD4rl(d, dir / "b.h5");
  RSD_EXPECT_ERROR(LoadD4rl(dir / "b.h5"), "row 2 column 1 is 1.5, outside the declared bounds");
}

TEST(D4rlIo, SummaryCountsEpisodesPenaltiesAndViolations) {
  const OfflineDataset d = Example();
  const DatasetSummary s = Summarize(d);
  EXPECT_EQ(s.episodes, 6);
  EXPECT_EQ(s.penalties, 1);
  EXPECT_EQ(s.violations, 1);
  EXPECT_NE(FormatSummary(s, "x.h5").find("CVaR_0.1"), std::string::npos);
}

// Risky and penalised rows are counted per row and per episode: three risky rows in two episodes,
// one of them penalised twice, make 3 violations in 2 episodes and 2 penalties in 1 episode.
TEST(D4rlIo, SummaryCountsTheEpisodesARiskyRegionIsSeenIn) {
  OfflineDataset d = Example();
  const std::vector<Episode> episodes = d.Episodes();
  ASSERT_GE(episodes.size(), 3U);
  ASSERT_GE(episodes[0].length(), 2);
  std::fill(d.infos["risky"].begin(), d.infos["risky"].end(), 0.0F);
  std::fill(d.infos["penalized"].begin(), d.infos["penalized"].end(), 0.0F);
  for (int64_t row : {episodes[0].begin, episodes[0].begin + 1, episodes[2].begin}) d.infos["risky"][row] = 1.0F;
  for (int64_t row : {episodes[0].begin, episodes[0].begin + 1}) d.infos["penalized"][row] = 1.0F;
  const DatasetSummary s = Summarize(d);
  EXPECT_EQ(s.violations, 3);
  EXPECT_EQ(s.episodes_with_violations, 2);
  EXPECT_EQ(s.penalties, 2);
  EXPECT_EQ(s.episodes_with_penalties, 1);
  const std::string text = FormatSummary(s, "x.h5");
  EXPECT_NE(text.find("penalties    2   (in 1 episode; 66.7 % of the risky steps)"), std::string::npos) << text;
  EXPECT_NE(text.find("violations   3   (steps in the risky condition, in 2 episodes)"), std::string::npos) << text;
  d.infos.erase("penalized");
  EXPECT_EQ(Summarize(d).episodes_with_penalties, -1);
  EXPECT_NE(FormatSummary(Summarize(d), "x.h5").find("penalties    n/a"), std::string::npos);
}

}  // namespace
}  // namespace rsd::data
