#include "rsd/core/atomic_file.h"
#include "rsd/data/dataset_io.h"
#include "rsd/data/hdf5_file.h"
#include "test_util.h"

namespace rsd::data {
namespace {


TEST(MinariIo, FlattensEpisodesInOrder) {
  testing::TempDir dir;
  testing::WriteMinari(dir / "ds");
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
