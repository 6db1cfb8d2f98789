// RunLocalWorkers: `rsd train --nproc N` — starts N copies of this program on this machine, one per
// rank, each with the same arguments plus --world-size N --rank r --master-addr 127.0.0.1
// --master-port P (a free port), and waits for them. When one fails the others stop within the
// job's timeout (their collectives fail), and after a grace period they are killed; the error names
// every rank that failed and how.
//
//   RunLocalWorkers({"train", "--data", "pm.h5", "--out", "runs/pm"}, /*nproc=*/2, /*timeout_s=*/300);
#pragma once

#include <string>
#include <vector>

namespace rsd::distributed {

// `arguments`: the command line after the program name, without --nproc.
void RunLocalWorkers(const std::vector<std::string>& arguments, int nproc, double timeout_s);

// A TCP port on 127.0.0.1 that nothing listens on right now.
int FreeLocalPort();

}  // namespace rsd::distributed
