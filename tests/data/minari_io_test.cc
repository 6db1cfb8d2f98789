#include "rsd/core/atomic_file.h"
#include "rsd/data/dataset_io.h"
#include "rsd/data/hdf5_file.h"
#include "test_util.h"

namespace rsd::data {
namespace {

// Writes a two-episode Minari dataset: episode_0 with 3 steps ending in a termination, episode_1
// with 2 steps ending in a truncation. obs[t] = (10·e + t, −t).
void WriteMinari(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "data");
  Hdf5File f = Hdf5File::Create(dir / "data" / "main_data.hdf5", "main_data.hdf5");
  const int lengths[2] = {3, 2};
  // Written in reverse order on purpose: the reader must order episodes by number.
  for (int e = 1; e >= 0; --e) {
    const std::string g = "episode_" + std::to_string(e);
    f.CreateGroup(g);
    const int n = lengths[e];
    std::vector<float> obs, act, rew;
    for (int t = 0; t <= n; ++t) {
      obs.push_back(static_cast<float>(10 * e + t));
      obs.push_back(static_cast<float>(-t));
    }
    for (int t = 0; t < n; ++t) {
      act.push_back(0.5F);
      rew.push_back(static_cast<float>(t));
    }
    std::vector<uint8_t> term(n, 0), trunc(n, 0);
    (e == 0 ? term : trunc)[n - 1] = 1;
    f.WriteFloats(g + "/observations", obs, {static_cast<hsize_t>(n + 1), 2});
    f.WriteFloats(g + "/actions", act, {static_cast<hsize_t>(n), 1});
    f.WriteFloats(g + "/rewards", rew, {static_cast<hsize_t>(n)});
    f.WriteFlags(g + "/terminations", term);
    f.WriteFlags(g + "/truncations", trunc);
  }
  core::WriteFileAtomic(dir / "data" / "metadata.json",
                        R"({"dataset_id": "pointmaze/test-v0", "total_steps": 5})");
}

TEST(MinariIo, FlattensEpisodesInOrder) {
  testing::TempDir dir;
  WriteMinari(dir / "ds");
  const OfflineDataset d = LoadDataset(dir / "ds");
  ASSERT_EQ(d.size(), 5);
  EXPECT_EQ(d.obs_dim, 2);
  EXPECT_EQ(d.act_dim, 1);
  EXPECT_EQ(d.observations[0], 0.0F);
  EXPECT_EQ(d.observations[3 * 2], 10.0F);         // row 3 is episode_1's first state
  EXPECT_EQ(d.next_observations[2 * 2], 3.0F);     // episode_0's final successor state
  EXPECT_EQ(d.terminals, (std::vector<uint8_t>{0, 0, 1, 0, 0}));
  EXPECT_EQ(d.timeouts, (std::vector<uint8_t>{0, 0, 0, 0, 1}));
  const auto episodes = d.Episodes();
  ASSERT_EQ(episodes.size(), 2U);
  EXPECT_TRUE(episodes[0].terminated);
  EXPECT_FALSE(episodes[1].terminated);
  EXPECT_EQ(d.metadata.at("minari_dataset_id"), "pointmaze/test-v0");
}

TEST(MinariIo, ObservationRowCountIsChecked) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "ds" / "data");
  {
    Hdf5File f = Hdf5File::Create(dir / "ds" / "data" / "main_data.hdf5", "m");
    f.CreateGroup("episode_0");
    f.WriteFloats("episode_0/observations", {0, 1}, {2, 1});
    f.WriteFloats("episode_0/actions", {0, 1}, {2, 1});
    f.WriteFloats("episode_0/rewards", {0, 1}, {2});
    f.WriteFlags("episode_0/terminations", {0, 1});
    f.WriteFlags("episode_0/truncations", {0, 0});
  }
  RSD_EXPECT_ERROR(LoadMinari(dir / "ds"), "expected actions + 1 = 3");
  RSD_EXPECT_ERROR(LoadMinari(dir / "nothing"), "no data/main_data.hdf5");
}

}  // namespace
}  // namespace rsd::data
