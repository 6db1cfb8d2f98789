#include "rsd/core/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "rsd/core/error.h"

namespace rsd::core {

pid_t SpawnChild(const std::string& program, const std::vector<std::string>& argv, const ChildOptions& options,
                 const std::string& what) {
  std::fflush(stdout);  // what the parent has printed is not printed again by the child
  std::fflush(stderr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  RSD_CHECK(pid >= 0, "cannot start {}: fork failed", what);
  if (pid != 0) return pid;
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(1);  // the parent died before prctl took effect
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  if (!options.log.empty()) {
    const int fd = open(options.log.c_str(), O_WRONLY | O_CREAT | (options.append ? O_APPEND : O_TRUNC), 0644);
    if (fd < 0) _exit(127);
    dup2(fd, 1);
    dup2(fd, 2);
    close(fd);
  }
  if (options.single_thread) {
    setenv("OMP_NUM_THREADS", "1", 1);
    setenv("OPENBLAS_NUM_THREADS", "1", 1);
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  execv(program.c_str(), args.data());
  std::fprintf(stderr, "%s: cannot run %s\n", what.c_str(), program.c_str());
  _exit(127);
}

std::string LastLogLine(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    const size_t cr = line.rfind('\r');  // a progress line's last redraw
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (!line.empty()) last = line;
  }
  return last;
}

}  // namespace rsd::core
