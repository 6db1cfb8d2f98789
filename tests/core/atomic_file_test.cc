#include "rsd/core/atomic_file.h"

#include "test_util.h"

namespace rsd::core {
namespace {

TEST(AtomicFile, WritesAndReplaces) {
  testing::TempDir dir;
  WriteFileAtomic(dir / "a.txt", "one");
  WriteFileAtomic(dir / "a.txt", "two");
  EXPECT_EQ(ReadFile(dir / "a.txt"), "two");
}

TEST(AtomicFile, FailedWriteLeavesOldFileAndNoTemporary) {
  testing::TempDir dir;
  WriteFileAtomic(dir / "a.txt", "old");
  EXPECT_THROW(WriteAtomic(dir / "a.txt",
                           [](const std::filesystem::path& temp) {
                             WriteFileAtomic(temp, "partial");
                             throw std::runtime_error("killed mid-write");
                           }),
               std::runtime_error);
  EXPECT_EQ(ReadFile(dir / "a.txt"), "old");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(AtomicFile, ReplacesDirectoriesWhole) {
  testing::TempDir dir;
  for (const char* content : {"first", "second"}) {
    WriteAtomic(dir / "ckpt", [&](const std::filesystem::path& temp) {
      std::filesystem::create_directories(temp);
      WriteFileAtomic(temp / "w.bin", content);
    });
  }
  EXPECT_EQ(ReadFile(dir / "ckpt" / "w.bin"), "second");
}

TEST(AtomicFile, MissingFileIsAClearError) {
  RSD_EXPECT_ERROR(ReadFile("/nonexistent/file"), "cannot read /nonexistent/file");
}

}  // namespace
}  // namespace rsd::core
