// A thin RAII layer over the HDF5 C API, shared by the D4RL and Minari readers and the writer.
//
// Every read names the file and the key in its errors ("dataset x.h5: key 'actions' has rank 1,
// expected 2"), and HDF5's own stack printing is silenced so the user sees only rsd's message.
//
//   rsd::data::Hdf5File file = rsd::data::Hdf5File::Open("d.h5");
//   rsd::data::NumericArray obs = file.ReadFloats("observations");   // obs.dims == {S, obs_dim}
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rsd::data {

// Owns one hid_t and closes it with the matching H5*close call.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Hid() { Reset(); }
  Hid(Hid&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Hid& operator=(Hid&& other) noexcept;
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void Reset();

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

template <typename T>
struct NumericArray {
  std::vector<hsize_t> dims;
  std::vector<T> values;  // row-major
  int64_t rows() const { return dims.empty() ? 1 : static_cast<int64_t>(dims[0]); }
  int64_t width() const {
    int64_t w = 1;
    for (size_t i = 1; i < dims.size(); ++i) w *= static_cast<int64_t>(dims[i]);
    return w;
  }
};

class Hdf5File {
 public:
  // Opens an existing file read-only; a missing file or one that is not HDF5 is an rsd::Error.
  static Hdf5File Open(const std::filesystem::path& path);
  // Creates (truncates) a file for writing.
  static Hdf5File Create(const std::filesystem::path& path, const std::string& display_name);

  const std::string& name() const { return name_; }
  hid_t id() const { return file_.get(); }

  bool HasLink(const std::string& key) const;
  bool IsGroup(const std::string& key) const;
  // Names of the direct members of a group ("/" for the root).
  std::vector<std::string> Members(const std::string& group) const;

  // Reads a numeric dataset (integer, float, boolean enum) converted to float / uint8.
  NumericArray<float> ReadFloats(const std::string& key) const;
  NumericArray<uint8_t> ReadFlags(const std::string& key) const;
  // Reads a scalar string dataset (fixed or variable length).
  std::string ReadString(const std::string& key) const;
  // A string, or a single number or boolean, as text ("12", "0.5", "true"); empty for anything
  // else (arrays, compound types), with `what` saying what it is ("a 64 × 17 array").
  std::optional<std::string> ReadScalarText(const std::string& key, std::string* what = nullptr) const;

  void WriteFloats(const std::string& key, const std::vector<float>& values,
                   const std::vector<hsize_t>& dims);
  // Writes 0/1 flags as h5py's boolean enum, so Python reads them as numpy bool.
  void WriteFlags(const std::string& key, const std::vector<uint8_t>& values);
  void WriteString(const std::string& key, const std::string& value);
  // An int64 attribute on a group or dataset (Minari's episode ids and step counts).
  void WriteIntAttribute(const std::string& key, const std::string& attribute, int64_t value);
  void CreateGroup(const std::string& key);

 private:
  Hid OpenDataset(const std::string& key) const;
  template <typename T>
  NumericArray<T> ReadNumeric(const std::string& key, hid_t memory_type) const;
  Hid file_;
  std::string name_;
};

}  // namespace rsd::data
