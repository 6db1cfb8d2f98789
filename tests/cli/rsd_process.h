// The real `rsd` binary as a child process, for the tests that kill, wait for or race it
// (kill_resume_test.cc, suite_test.cc). RSD_BINARY is defined by rsd_add_binary_test.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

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

}  // namespace rsd::testing
