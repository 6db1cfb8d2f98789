// The table of bad inputs (issue #17 part 5): every line of bad_inputs.txt runs the real `rsd`
// binary on a broken file, flag or option and checks what a user sees and what is left on disk.
//
// Properties checked for every case:
//   - the exit status is an ordinary failure (1..127): no signal, no abort, no uncaught exception;
//   - one line of the output names what was wrong (every expected fragment on that same line);
//   - no stack trace (LibTorch's "Exception raised from", "frame #", "terminate called");
//   - no temporary file is left anywhere in the scratch folder, the case's output path does not exist,
//     and the shared trained run is byte-for-byte what it was (nothing lost, nothing half-written).
#include <fcntl.h>
#include <hdf5.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "rsd/core/text.h"
#include "rsd/data/dataset_io.h"
#include "test_util.h"

namespace rsd {
namespace {

namespace fs = std::filesystem;

struct BadInputCase {
  std::string name;
  std::string arguments;
  std::vector<std::string> expected;  // fragments of the one error line
  std::string must_not_exist;         // empty: no such check
};

// gtest prints a failing parameter with this instead of a byte dump.
void PrintTo(const BadInputCase& c, std::ostream* out) { *out << c.name; }

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t") - begin + 1);
}

std::vector<std::string> SplitOn(const std::string& s, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, separator)) parts.push_back(Trim(part));
  return parts;
}

std::vector<BadInputCase> ReadCases() {
  std::ifstream in(RSD_SOURCE_DIR "/tests/cli/bad_inputs.txt");
  std::vector<BadInputCase> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (Trim(line).empty() || Trim(line)[0] == '#') continue;
    const std::vector<std::string> fields = SplitOn(line, '|');
    if (fields.size() < 3) throw std::runtime_error("bad_inputs.txt: malformed line: " + line);
    BadInputCase c{fields[0], fields[1], {}, fields.size() > 3 ? fields[3] : ""};
    for (const std::string& fragment : SplitOn(fields[2], ';')) {
      if (!fragment.empty()) c.expected.push_back(fragment);
    }
    cases.push_back(c);
  }
  return cases;
}

std::string Substitute(std::string text, const std::map<std::string, std::string>& values) {
  for (const auto& [key, value] : values) {
    for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size())) {
      text.replace(at, key.size(), value);
    }
  }
  return text;
}

// Every regular file under `dir` with its contents.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) files[entry.path().string()] = core::ReadFile(entry.path());
  }
  return files;
}

// Overwrites element `index` (row-major) of a float dataset in an existing HDF5 file, bypassing
// rsd's writer (which refuses to write non-finite values).
void OverwriteFloat(const fs::path& path, const char* key, hsize_t index, float value) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t dataset = H5Dopen2(file, key, H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  const hid_t space = H5Dget_space(dataset);
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  hsize_t start[2] = {rank == 2 ? index / dims[1] : index, rank == 2 ? index % dims[1] : 0};
  hsize_t count[2] = {1, 1};
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hid_t memory = H5Screate_simple(1, count, nullptr);
  EXPECT_GE(H5Dwrite(dataset, H5T_NATIVE_FLOAT, memory, space, H5P_DEFAULT, &value), 0);
  H5Sclose(memory);
  H5Sclose(space);
  H5Dclose(dataset);
  H5Fclose(file);
}

class BadInputs : public ::testing::TestWithParam<BadInputCase> {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const fs::path d = dir_->path();
    const std::string rsd = RSD_BINARY;
    // A tiny real dataset and a tiny real run: the good inputs the bad ones are made from.
    ASSERT_EQ(std::system((rsd + " collect --env risky-pointmass --out " + (d / "pm.h5").string() +
                           " --set collect.total_steps=400 --set collect.random_steps=200 --set sac.hidden=32"
                           " --set sac.batch=32 > /dev/null 2>&1").c_str()), 0);
    ASSERT_EQ(std::system((rsd + " train --data " + (d / "pm.h5").string() + " --config " RSD_SOURCE_DIR
                           "/configs/pointmass_cpu.toml --out " + (d / "run").string() + " --seeds 0 " + Tiny() +
                           " > /dev/null 2>&1").c_str()), 0);
    const data::OfflineDataset pm = data::LoadDataset(d / "pm.h5");

    fs::copy_file(d / "pm.h5", d / "nan_reward.h5");
    OverwriteFloat(d / "nan_reward.h5", "rewards", 7, std::numeric_limits<float>::quiet_NaN());
    fs::copy_file(d / "pm.h5", d / "inf_obs.h5");
    OverwriteFloat(d / "inf_obs.h5", "observations", 13 * pm.obs_dim + 1, std::numeric_limits<float>::infinity());
    data::OfflineDataset bad = pm;
    bad.infos.clear();
    data::SaveD4rl(bad, d / "no_infos.h5");
    data::SaveD4rl(testing::RandomEpisodes(1, 40, 30, 11, 3), d / "wide.h5");
    {  // every column present with zero rows (rsd's own writer refuses to write that)
      data::Hdf5File empty = data::Hdf5File::Create(d / "empty.h5", "empty.h5");
      empty.WriteFloats("observations", {}, {0, 4});
      empty.WriteFloats("actions", {}, {0, 2});
      empty.WriteFloats("rewards", {}, {0});
      empty.WriteFlags("terminals", {});
      empty.WriteFlags("timeouts", {});
    }
    bad = pm;  // every episode three steps long
    for (int64_t row = 0; row < bad.size(); ++row) {
      bad.terminals[row] = 0;
      bad.timeouts[row] = row % 3 == 2 ? 1 : 0;
    }
    if (bad.has_next_observations()) bad.next_observations.clear();
    data::SaveD4rl(bad, d / "short.h5");

    // Checkpoints: cut in half, replaced by another file, and a model.json from something else.
    const fs::path checkpoint = fs::path("seed_0") / "checkpoints" / "00000003";
    for (const char* copy : {"run_truncated", "run_foreign", "run_bad_json", "run_damaged_state", "run_unfinished"}) {
      fs::copy(d / "run", d / copy, fs::copy_options::recursive);
    }
    // A run whose seed stopped at step 3 of the 6 its config asks for (killed, or still training).
    std::string unfinished = core::ReadFile(d / "run_unfinished" / "config.toml");
    const size_t train_steps = unfinished.find("\nsteps = 3\n", unfinished.find("[train]"));
    ASSERT_NE(train_steps, std::string::npos) << unfinished;
    unfinished.replace(train_steps, std::string("\nsteps = 3\n").size(), "\nsteps = 6\n");
    core::WriteFileAtomic(d / "run_unfinished" / "config.toml", unfinished);
    const std::string weights = core::ReadFile(d / "run" / checkpoint / "model.pt");
    core::WriteFileAtomic(d / "run_truncated" / checkpoint / "model.pt", weights.substr(0, weights.size() / 2));
    fs::copy_file(d / "pm.h5", d / "run_foreign" / checkpoint / "model.pt", fs::copy_options::overwrite_existing);
    core::WriteFileAtomic(d / "run_bad_json" / checkpoint / "model.json", "{\"format\": \"keras\", \"layers\": []}\n");
    std::string optimizer_state = core::ReadFile(d / "run" / checkpoint / "train_state.pt");
    optimizer_state[optimizer_state.size() / 2] ^= 0x5a;  // same size: only the digest can tell
    core::WriteFileAtomic(d / "run_damaged_state" / checkpoint / "train_state.pt", optimizer_state);

    core::WriteFileAtomic(d / "typo.toml", "[train]\nsetps = 3\n");
    core::WriteFileAtomic(d / "string_steps.toml", "[train]\nsteps = \"many\"\n");
    core::WriteFileAtomic(d / "broken.toml", "[train]\nsteps = = 3\n");
    core::WriteFileAtomic(d / "text.h5", "observations,actions\n1,2\n");
    core::WriteFileAtomic(d / "short_plan.csv", "plan,frame,s0,s1,s2,s3\n0,0,0.8,0.8,0.1,0.1\n");

    // A dataset another process is still writing: this process creates it and keeps it open
    // (HDF5 holds an exclusive lock on a file open for writing).
    locked_file_ = H5Fcreate((d / "locked.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(locked_file_, 0);

    // A folder nobody can write into. Root ignores permission bits, so as root use sysfs, where
    // nobody may create anything.
    if (geteuid() == 0) {
      read_only_ = "/sys/rsd-read-only-test";
    } else {
      read_only_ = (d / "read_only").string();
      fs::create_directories(read_only_);
      fs::permissions(read_only_, fs::perms::owner_read | fs::perms::owner_exec);
    }
  }

  static void TearDownTestSuite() {
    H5Fclose(locked_file_);
    if (geteuid() != 0) fs::permissions(read_only_, fs::perms::owner_all);
    delete dir_;
  }

  static std::string Tiny() {
    return "--set train.steps=3 --set train.batch=8 --set model.horizon=4 --set model.planner_d_model=16"
           " --set model.critic_d_model=16 --set train.checkpoint_every=2 --set model.ranking_critic=clean";
  }

  static testing::TempDir* dir_;
  static hid_t locked_file_;
  static std::string read_only_;
};

testing::TempDir* BadInputs::dir_ = nullptr;
hid_t BadInputs::locked_file_ = -1;
std::string BadInputs::read_only_;

TEST_P(BadInputs, FailsCleanlyWithOneLineSayingWhatIsWrong) {
  const BadInputCase& c = GetParam();
  const fs::path d = dir_->path();
  const std::map<std::string, std::string> values = {
      {"{d}", d.string()}, {"{run}", (d / "run").string()}, {"{cfg}", RSD_SOURCE_DIR "/configs"},
      {"{tiny}", Tiny()}, {"{ro}", read_only_}};
  const std::string arguments = Substitute(c.arguments, values);
  const std::map<std::string, std::string> run_before = Snapshot(d / "run");

  const fs::path log = d / ("log-" + c.name + ".txt");
  const int status = std::system((std::string(RSD_BINARY) + " " + arguments + " > " + log.string() + " 2>&1").c_str());
  const std::string output = core::ReadFile(log);
  fs::remove(log);
  SCOPED_TRACE("rsd " + arguments + "\n--- output ---\n" + output);

  ASSERT_TRUE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  EXPECT_GE(code, 1) << "a bad input must fail";
  EXPECT_LE(code, 127) << "exit status " << code << " is a signal or abort seen through the shell";
  for (const char* trace : {"Exception raised from", "frame #", "terminate called", "Aborted", "Segmentation"}) {
    EXPECT_EQ(output.find(trace), std::string::npos) << "stack trace or crash: " << trace;
  }
  bool one_line = false;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    bool all = true;
    for (const std::string& fragment : c.expected) all = all && line.find(Substitute(fragment, values)) != std::string::npos;
    if (all && !one_line) std::cout << "[ message  ] " << line << "\n";  // the table, for the docs and the note
    one_line = one_line || all;
  }
  EXPECT_TRUE(one_line) << "no single line contains every expected fragment";

  for (const auto& entry : fs::recursive_directory_iterator(d)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
        << "left behind: " << entry.path();
  }
  if (!c.must_not_exist.empty()) {
    EXPECT_FALSE(fs::exists(Substitute(c.must_not_exist, values))) << "created: " << c.must_not_exist;
  }
  EXPECT_TRUE(Snapshot(d / "run") == run_before) << "the trained run changed";
  fs::remove_all(d / "out");
}

INSTANTIATE_TEST_SUITE_P(Table, BadInputs, ::testing::ValuesIn(ReadCases()),
                         [](const ::testing::TestParamInfo<BadInputCase>& info) { return info.param.name; });

}  // namespace
}  // namespace rsd
