// The real `rsd` binary as a child process, for the tests that kill, wait for or race it
// (kill_resume_test.cc, suite_test.cc). RSD_BINARY is defined by rsd_add_binary_test.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_util.h"

namespace rsd::testing {

// `rsd ARGS` with stdout and stderr to `log` (the shell execs rsd, so the pid is rsd's own).
inline pid_t SpawnRsd(const std::string& arguments, const std::filesystem::path& log) {
  const std::string command = "exec " + std::string(RSD_BINARY) + " " + arguments + " > " + log.string() + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Waits for the child; its exit code, or 128 + the signal that ended it.
inline int WaitForRsd(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Runs `rsd ARGS` to the end; its exit code (as WaitForRsd).
inline int RunToEnd(const std::string& arguments, const std::filesystem::path& log) {
  return WaitForRsd(SpawnRsd(arguments, log));
}

// A small Risky PointMass dataset (400 transitions, SAC of width 32) at `out`, for the tests that
// train through the binary; the exit code of `rsd collect`.
inline int CollectTinyPointMass(const std::filesystem::path& out, const std::filesystem::path& log) {
  return RunToEnd("collect --env risky-pointmass --out " + out.string() +
                      " --set collect.total_steps=400 --set collect.random_steps=200 --set sac.hidden=32"
                      " --set sac.batch=32",
                  log);
}

// A fixture base whose whole suite shares one tiny PointMass dataset (data_dir() / "pm.h5").
template <class Base = ::testing::Test>
class TinyPointMassSuite : public Base {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    ASSERT_EQ(CollectTinyPointMass(dir_->path() / "pm.h5", dir_->path() / "collect.log"), 0);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path data_dir() { return dir_->path(); }

 private:
  static inline TempDir* dir_ = nullptr;
};

}  // namespace rsd::testing
