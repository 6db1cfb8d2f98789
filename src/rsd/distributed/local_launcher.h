// RunLocalWorkers: `rsd train --nproc N` — starts N copies of this program on this machine, one per
// rank, each with the same arguments plus --world-size N --rank r --master-addr 127.0.0.1
// --master-port P (a free port), and waits for them. When one fails, the others get 5 s to report
// their own error (a dead peer ends their next collective), then are stopped (SIGTERM, then
// SIGKILL); the error names every rank that failed and how.
//
//   RunLocalWorkers({"train", "--data", "pm.h5", "--out", "runs/pm"}, /*nproc=*/2, /*timeout_s=*/300);
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace rsd::distributed {

// `arguments`: the command line after the program name, without --nproc.
void RunLocalWorkers(const std::vector<std::string>& arguments, int nproc, double timeout_s);

// `rsd train --seeds 0,1,2 --jobs N`: trains each seed in its own process, at most `jobs` at a time,
// each with `arguments` (the command line without --seeds and --jobs) plus `--seeds S --jobs 1
// --seed-worker`, its output to `log_dir/train_seed_S.log`. Seeds are independent and each process
// uses the threads the config asks for, so every seed's result is the one a sequential run gives,
// bit for bit. `done` is called as each seed ends, with its log's last line; a failed seed does not
// stop the others, and the error after all have ended names every one that failed.
struct SeedJob {
  int64_t seed = 0;
  bool ok = false;
  std::string last_line;  // the seed's summary line, or its error
  std::filesystem::path log;
};
void RunSeedJobs(const std::vector<std::string>& arguments, const std::vector<int64_t>& seeds, int jobs,
                 const std::filesystem::path& log_dir, const std::function<void(const SeedJob&)>& done);

// A TCP port on 127.0.0.1 that nothing listens on right now.
int FreeLocalPort();

}  // namespace rsd::distributed
