// libFuzzer harness: the HDF5 dataset readers, D4RL layout (LoadD4rl) and Minari layout
// (LoadMinari). Structure-aware: the input chooses which keys exist, each one's HDF5 type, rank,
// shape and values (NaN and infinities included), and the harness writes that as a real HDF5 file
// with the HDF5 library before rsd reads it. The bytes of HDF5's own format are not mutated: that
// parser is the HDF5 library's, not rsd's; what is fuzzed is every decision rsd makes about keys,
// types, shapes, flags and values. A dataset that loads must pass its own Validate.
#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>

#include <string>
#include <vector>

#include "fuzz_common.h"
#include "rsd/data/dataset_io.h"

namespace {

// Writes one dataset `key` (parents created) with a type, rank and shape the input chooses.
void WriteFuzzedKey(FuzzedDataProvider& in, hid_t file, const std::string& key) {
  hid_t links = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(links, 1);
  const int kind = in.ConsumeIntegralInRange(0, 6);
  if (kind == 6) {  // a group where a dataset is expected
    const hid_t g = H5Gcreate2(file, key.c_str(), links, H5P_DEFAULT, H5P_DEFAULT);
    if (g >= 0) H5Gclose(g);
    H5Pclose(links);
    return;
  }
  if (kind == 5) {  // a string
    const std::string text = in.ConsumeRandomLengthString(64);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t d = H5Dcreate2(file, key.c_str(), type, space, links, H5P_DEFAULT, H5P_DEFAULT);
    const char* p = text.c_str();
    if (d >= 0) {
      H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p);
      H5Dclose(d);
    }
    H5Sclose(space);
    H5Tclose(type);
    H5Pclose(links);
    return;
  }
  const int rank = in.ConsumeIntegralInRange(0, 3);
  hsize_t dims[3] = {1, 1, 1};
  size_t count = 1;
  for (int r = 0; r < rank; ++r) {
    dims[r] = in.ConsumeIntegralInRange<hsize_t>(0, 12);
    count *= dims[r];
  }
  // Now and then a shape of up to 10^13 rows that is never written: HDF5 keeps it in no space and
  // reads it as fill values, so a tiny file can claim more than any machine's memory.
  const bool huge = rank > 0 && in.ConsumeIntegralInRange(0, 15) == 0;
  if (huge) {
    dims[0] = in.ConsumeIntegralInRange<hsize_t>(1000000, 10000000000000ULL);
    count = 0;
  }
  const hid_t space = rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims, nullptr);
  hid_t file_type = -1, memory_type = -1;
  std::vector<uint8_t> bytes;
  if (kind == 4) {  // h5py's boolean enum
    file_type = H5Tenum_create(H5T_NATIVE_INT8);
    const int8_t no = 0, yes = 1;
    H5Tenum_insert(file_type, "FALSE", &no);
    H5Tenum_insert(file_type, "TRUE", &yes);
    memory_type = H5Tcopy(file_type);
    bytes = in.ConsumeBytes<uint8_t>(count);
    for (uint8_t& b : bytes) b &= 1;
  } else {
    const hid_t types[4][2] = {{H5T_IEEE_F32LE, H5T_NATIVE_FLOAT},
                               {H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE},
                               {H5T_STD_I32LE, H5T_NATIVE_INT32},
                               {H5T_STD_U8LE, H5T_NATIVE_UINT8}};
    file_type = H5Tcopy(types[kind][0]);
    memory_type = H5Tcopy(types[kind][1]);
    bytes = in.ConsumeBytes<uint8_t>(count * H5Tget_size(memory_type));
  }
  bytes.resize(count * H5Tget_size(memory_type), 0);  // short input: the rest is zeros
  const hid_t d = H5Dcreate2(file, key.c_str(), file_type, space, links, H5P_DEFAULT, H5P_DEFAULT);
  if (d >= 0) {
    if (count > 0) H5Dwrite(d, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    H5Dclose(d);
  }
  H5Tclose(memory_type);
  H5Tclose(file_type);
  H5Sclose(space);
  H5Pclose(links);
}

const char* const kD4rlKeys[] = {"observations", "actions", "rewards", "terminals", "timeouts", "next_observations",
                                 "infos/risky", "infos/penalty_shift", "infos/qpos/x", "metadata/env",
                                 "metadata/quality"};
const char* const kEpisodeKeys[] = {"observations", "actions", "rewards", "terminations", "truncations"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  FuzzedDataProvider in(data, size);
  const bool minari = in.ConsumeBool();
  const std::filesystem::path folder = rsd::fuzz::ScratchDir() / "dataset";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder / "data");
  const std::filesystem::path path = minari ? folder / "data" / "main_data.hdf5" : folder / "d.h5";
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) return 0;
  if (minari) {
    const int episodes = in.ConsumeIntegralInRange(0, 4);
    for (int e = 0; e < episodes; ++e) {
      const std::string group = in.ConsumeBool() ? "episode_" + std::to_string(in.ConsumeIntegralInRange(-2, 40))
                                                 : in.ConsumeRandomLengthString(12);
      if (group.empty() || group.find('/') != std::string::npos || group.find('.') == 0) continue;
      for (const char* key : kEpisodeKeys) {
        if (in.ConsumeIntegralInRange(0, 7) != 0) WriteFuzzedKey(in, file, group + "/" + key);
      }
    }
  } else {
    for (const char* key : kD4rlKeys) {
      if (in.ConsumeIntegralInRange(0, 5) != 0) WriteFuzzedKey(in, file, key);
    }
  }
  H5Fclose(file);
  if (minari && in.ConsumeBool()) {
    const std::string json = in.ConsumeRemainingBytesAsString();
    FILE* f = std::fopen((folder / "data" / "metadata.json").c_str(), "wb");
    if (f != nullptr) {
      std::fwrite(json.data(), 1, json.size(), f);
      std::fclose(f);
    }
  }
  rsd::fuzz::ExpectOnlyRsdErrors([&] {
    const rsd::data::OfflineDataset d = minari ? rsd::data::LoadMinari(folder) : rsd::data::LoadD4rl(path);
    d.Validate("fuzzed dataset");
    d.Episodes();
  });
  return 0;
}
