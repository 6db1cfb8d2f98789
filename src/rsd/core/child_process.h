// Child processes that die with their parent: the ranks and seed jobs of `rsd train --nproc/--jobs`
// (distributed/local_launcher.cc) and the cells of `rsd suite run` (suite/suite_runner.cc).
//
//   pid_t pid = core::SpawnChild("/proc/self/exe", {"rsd", "train", …}, {.log = "train.log"}, "seed 3");
//   …  waitpid(pid, &status, 0);   std::string why = core::LastLogLine("train.log");
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace rsd::core {

struct ChildOptions {
  std::filesystem::path log;  // stdout and stderr (empty: the parent's)
  bool append = false;        // append to the log instead of truncating it
  bool single_thread = false;  // OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = 1 (parallelism across children)
};

// Starts `program` with `argv` (argv[0]: its name). The child gets SIGTERM when this process dies
// (PR_SET_PDEATHSIG), so nothing outlives a killed launcher; SIGINT and SIGTERM are back at their
// defaults in it. `what` names the child in the error when it cannot start; a child that cannot
// open its log or exec exits with 127.
pid_t SpawnChild(const std::string& program, const std::vector<std::string>& argv, const ChildOptions& options,
                 const std::string& what);

// The last non-empty line of a log (of a progress line, its last redraw), for failure messages.
std::string LastLogLine(const std::filesystem::path& log);

}  // namespace rsd::core
