#include "rsd/distributed/local_launcher.h"

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <thread>

#include "rsd/core/atomic_file.h"
#include "rsd/core/child_process.h"
#include "rsd/core/error.h"

namespace rsd::distributed {
namespace {

std::string DescribeStatus(int status) {
  if (WIFEXITED(status)) return fmt::format("exited with status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("was killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  return "ended abnormally";
}

}  // namespace

int FreeLocalPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  RSD_CHECK(fd >= 0, "cannot open a socket to find a free port for the job's rendezvous");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;  // the kernel picks
  socklen_t length = sizeof(address);
  const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
                  getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
  close(fd);
  RSD_CHECK(ok, "cannot find a free port on 127.0.0.1 for the job's rendezvous; pass --master-port");
  return ntohs(address.sin_port);
}

void RunLocalWorkers(const std::vector<std::string>& arguments, int nproc, double timeout_s) {
  RSD_CHECK(nproc >= 1, "--nproc must be at least 1, got {}", nproc);
  const int port = FreeLocalPort();
  std::map<pid_t, int> rank_of;
  for (int rank = 0; rank < nproc; ++rank) {
    std::vector<std::string> argv = {"rsd"};
    argv.insert(argv.end(), arguments.begin(), arguments.end());
    for (const std::string& extra :
         {std::string("--world-size"), std::to_string(nproc), std::string("--rank"), std::to_string(rank),
          std::string("--master-addr"), std::string("127.0.0.1"), std::string("--master-port"), std::to_string(port),
          std::string("--dist-timeout"), fmt::format("{}", timeout_s)}) {
      argv.push_back(extra);
    }
    rank_of[core::SpawnChild("/proc/self/exe", argv, {}, fmt::format("rank {}", rank))] = rank;
  }

  // Wait for every rank. Once one has failed the job cannot finish (every step needs all ranks):
  // the others get a few seconds to notice and print their own error (a dead peer is seen in well
  // under a second), then SIGTERM, then SIGKILL. Without this a rank still waiting in the
  // rendezvous for one that failed before it would sit out the whole --dist-timeout.
  constexpr auto kGrace = std::chrono::seconds(5);
  std::vector<std::string> failures;
  std::chrono::steady_clock::time_point first_failure{};
  bool failing = false, terminated = false;
  while (!rank_of.empty()) {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, failing ? WNOHANG : 0);
    if (pid > 0) {
      const int rank = rank_of.at(pid);
      rank_of.erase(pid);
      if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
        failures.push_back(terminated && WIFSIGNALED(status)
                               ? fmt::format("rank {} was stopped by the launcher", rank)
                               : fmt::format("rank {} {}", rank, DescribeStatus(status)));
        if (!failing) {
          failing = true;
          first_failure = std::chrono::steady_clock::now();
        }
      }
      continue;
    }
    if (pid < 0 && errno != EINTR) break;
    if (failing) {
      const auto waited = std::chrono::steady_clock::now() - first_failure;
      if (waited > 2 * kGrace) {
        for (const auto& [p, rank] : rank_of) kill(p, SIGKILL);
      } else if (waited > kGrace && !terminated) {
        for (const auto& [p, rank] : rank_of) kill(p, SIGTERM);
        terminated = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  RSD_CHECK(failures.empty(), "the {}-process job failed: {}; the error each rank printed is above",
            nproc, fmt::format("{}", fmt::join(failures, "; ")));
}

void RunSeedJobs(const std::vector<std::string>& arguments, const std::vector<int64_t>& seeds, int jobs,
                 const std::filesystem::path& log_dir, const std::function<void(const SeedJob&)>& done) {
  RSD_CHECK(jobs >= 1, "--jobs must be at least 1, got {}", jobs);
  core::CreateDirectories(log_dir);
  std::map<pid_t, SeedJob> running;
  std::vector<std::string> failures;
  size_t next = 0;
  while (next < seeds.size() || !running.empty()) {
    while (next < seeds.size() && static_cast<int>(running.size()) < jobs) {
      SeedJob job;
      job.seed = seeds[next++];
      job.log = log_dir / fmt::format("train_seed_{}.log", job.seed);
      std::vector<std::string> argv = {"rsd"};
      argv.insert(argv.end(), arguments.begin(), arguments.end());
      for (const std::string& extra : {std::string("--seeds"), std::to_string(job.seed), std::string("--jobs"),
                                       std::string("1"), std::string("--seed-worker")}) {
        argv.push_back(extra);
      }
      running[core::SpawnChild("/proc/self/exe", argv, {job.log}, fmt::format("seed {}", job.seed))] = job;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    SeedJob job = it->second;
    running.erase(it);
    job.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    job.last_line = core::LastLogLine(job.log);
    if (!job.ok) {
      failures.push_back(fmt::format("seed {} {} ({}; log {})", job.seed, DescribeStatus(status), job.last_line,
                                     job.log.string()));
    }
    done(job);
  }
  RSD_CHECK(failures.empty(), "{} of {} seeds failed: {}", failures.size(), seeds.size(),
            fmt::format("{}", fmt::join(failures, "; ")));
}

}  // namespace rsd::distributed
