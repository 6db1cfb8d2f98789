// TempDir: a fresh directory per test, removed when the test ends (no LibTorch, for every test binary).
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <fmt/format.h>

namespace rsd::testing {

// A fresh directory under the system temp dir, removed when the test ends.
class TempDir {
 public:
  TempDir() {
    // Outside a test body (e.g. in SetUpTestSuite) there is no current test: use the suite's name.
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const auto* suite = ::testing::UnitTest::GetInstance()->current_test_suite();
    path_ = std::filesystem::temp_directory_path() /
            fmt::format("rsd-test-{}-{}-{}", suite != nullptr ? suite->name() : "suite",
                        info != nullptr ? info->name() : "shared", ::getpid());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace rsd::testing
