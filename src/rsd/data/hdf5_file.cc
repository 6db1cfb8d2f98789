#include "rsd/data/hdf5_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "rsd/core/error.h"

#include <fmt/ranges.h>

namespace rsd::data {
namespace {

// Silences HDF5's default error-stack printing once; rsd reports errors itself.
void SilenceHdf5() {
  static const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

std::string ClassName(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER: return "integer";
    case H5T_FLOAT: return "float";
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    case H5T_ENUM: return "enum";
    case H5T_ARRAY: return "array";
    default: return "non-numeric";
  }
}

// Object-creation properties without modification times, so the same data always gives the same
// bytes on disk (HDF5 records a timestamp in every object header by default).
Hid UntimedCreationProperties(hid_t property_class) {
  Hid properties(H5Pcreate(property_class), H5Pclose);
  H5Pset_obj_track_times(properties.get(), false);
  return properties;
}

}  // namespace

Hid& Hid::operator=(Hid&& other) noexcept {
  if (this != &other) {
    Reset();
    id_ = other.id_;
    closer_ = other.closer_;
    other.id_ = -1;
  }
  return *this;
}

void Hid::Reset() {
  if (id_ >= 0 && closer_ != nullptr) closer_(id_);
  id_ = -1;
}

Hdf5File Hdf5File::Open(const std::filesystem::path& path) {
  SilenceHdf5();
  RSD_CHECK(std::filesystem::exists(path), "dataset {} does not exist", path.string());
  {
    // A file another process has open for writing carries HDF5's exclusive lock (flock); say so
    // instead of calling a file that is still being written corrupt.
    const int fd = ::open(path.c_str(), O_RDONLY);
    RSD_CHECK(fd >= 0, "dataset {} cannot be read: {}", path.string(), std::strerror(errno));
    const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
    ::close(fd);
    RSD_CHECK(!locked,
              "dataset {} is open for writing in another process (it holds the file's lock); wait until that "
              "process finishes, then run this again",
              path.string());
  }
  RSD_CHECK(H5Fis_hdf5(path.c_str()) > 0,
            "dataset {} is not an HDF5 file; rsd reads D4RL-layout .h5/.hdf5 files (see `rsd data "
            "info --help`)",
            path.string());
  Hdf5File file;
  file.name_ = path.string();
  file.file_ = Hid(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  RSD_CHECK(file.file_.valid(), "dataset {}: HDF5 could not open it (truncated or corrupt?)",
            path.string());
  return file;
}

Hdf5File Hdf5File::Create(const std::filesystem::path& path, const std::string& display_name) {
  SilenceHdf5();
  Hdf5File file;
  file.name_ = display_name;
  file.file_ = Hid(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  RSD_CHECK(file.file_.valid(), "cannot create HDF5 file {}", path.string());
  return file;
}

bool Hdf5File::HasLink(const std::string& key) const {
  // Check each path prefix: H5Lexists fails (rather than returning false) on a missing parent.
  size_t pos = 0;
  while (true) {
    pos = key.find('/', pos + 1);
    const std::string prefix = key.substr(0, pos);
    if (!prefix.empty() && H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

bool Hdf5File::IsGroup(const std::string& key) const {
  if (key != "/" && !HasLink(key)) return false;
  H5O_info_t info;
  if (H5Oget_info_by_name(file_.get(), key.c_str(), &info, H5P_DEFAULT) < 0) return false;
  return info.type == H5O_TYPE_GROUP;
}

std::vector<std::string> Hdf5File::Members(const std::string& group) const {
  Hid g(H5Gopen2(file_.get(), group.c_str(), H5P_DEFAULT), H5Gclose);
  RSD_CHECK(g.valid(), "dataset {}: '{}' is not a group", name_, group);
  H5G_info_t info;
  H5Gget_info(g.get(), &info);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0,
                                           H5P_DEFAULT);
    std::string name(static_cast<size_t>(len), '\0');
    H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1,
                       H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

Hid Hdf5File::OpenDataset(const std::string& key) const {
  RSD_CHECK(HasLink(key), "dataset {}: missing key '{}'", name_, key);
  Hid d(H5Dopen2(file_.get(), key.c_str(), H5P_DEFAULT), H5Dclose);
  RSD_CHECK(d.valid(), "dataset {}: key '{}' is not a dataset (a group?)", name_, key);
  return d;
}

template <typename T>
NumericArray<T> Hdf5File::ReadNumeric(const std::string& key, hid_t memory_type) const {
  Hid dataset = OpenDataset(key);
  Hid file_type(H5Dget_type(dataset.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(file_type.get());
  RSD_CHECK(cls == H5T_INTEGER || cls == H5T_FLOAT || cls == H5T_ENUM,
            "dataset {}: key '{}' has type {}, expected numbers", name_, key, ClassName(cls));
  Hid space(H5Dget_space(dataset.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  NumericArray<T> out;
  out.dims.resize(static_cast<size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), out.dims.data(), nullptr);
  // The shape is the file's claim: HDF5 stores unwritten (fill-value) data in no space, so a tiny
  // file may claim terabytes. Refuse, before allocating, a shape whose data is not in the file
  // (more than 64× its stored bytes, compression included, beyond 64 MB) or would not fit in memory.
  const double memory = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
  const double stored = static_cast<double>(H5Dget_storage_size(dataset.get()));
  double claimed = sizeof(T);
  hsize_t count = 1;
  for (hsize_t d : out.dims) {
    count *= d;
    claimed *= static_cast<double>(d);
  }
  RSD_CHECK(claimed <= std::max(64.0e6, 64.0 * stored),
            "dataset {}: key '{}' claims shape {} ({:.1f} MB) but stores only {:.0f} bytes; the file is damaged or was "
            "never completely written",
            name_, key, fmt::join(out.dims, "x"), claimed / 1e6, stored);
  RSD_CHECK(claimed <= 0.75 * memory,
            "dataset {}: key '{}' has shape {} ({:.1f} GB as floats), more than this machine's memory ({:.1f} GB); "
            "use a bigger machine or a subset of the file",
            name_, key, fmt::join(out.dims, "x"), claimed / 1e9, memory / 1e9);
  out.values.resize(count);
  if (count == 0) return out;
  herr_t status = 0;
  if (cls == H5T_ENUM) {
    // h5py stores numpy bool as an int8 enum {FALSE, TRUE}; read the base integers, then convert.
    Hid base(H5Tget_super(file_type.get()), H5Tclose);
    Hid native(H5Tget_native_type(base.get(), H5T_DIR_ASCEND), H5Tclose);
    const size_t width = H5Tget_size(native.get());
    std::vector<unsigned char> raw(count * width);
    status = H5Dread(dataset.get(), native.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
    for (hsize_t i = 0; i < count; ++i) {
      int64_t v = 0;
      for (size_t b = 0; b < width && b < sizeof(v); ++b) {
        v |= static_cast<int64_t>(raw[i * width + b]) << (8 * b);
      }
      out.values[i] = static_cast<T>(v);
    }
  } else {
    status = H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.values.data());
  }
  RSD_CHECK(status >= 0, "dataset {}: reading key '{}' failed (truncated file?)", name_, key);
  return out;
}

NumericArray<float> Hdf5File::ReadFloats(const std::string& key) const {
  return ReadNumeric<float>(key, H5T_NATIVE_FLOAT);
}

NumericArray<uint8_t> Hdf5File::ReadFlags(const std::string& key) const {
  // Read through float so that 0.0/1.0 float flags and any integer width convert alike.
  NumericArray<float> f = ReadNumeric<float>(key, H5T_NATIVE_FLOAT);
  NumericArray<uint8_t> out;
  out.dims = f.dims;
  out.values.resize(f.values.size());
  for (size_t i = 0; i < f.values.size(); ++i) {
    RSD_CHECK(f.values[i] == 0.0F || f.values[i] == 1.0F,
              "dataset {}: key '{}' must hold booleans (0/1), row {} has {}", name_, key, i,
              f.values[i]);
    out.values[i] = f.values[i] != 0.0F ? 1 : 0;
  }
  return out;
}

std::string Hdf5File::ReadString(const std::string& key) const {
  Hid dataset = OpenDataset(key);
  Hid type(H5Dget_type(dataset.get()), H5Tclose);
  RSD_CHECK(H5Tget_class(type.get()) == H5T_STRING, "dataset {}: key '{}' is not a string", name_,
            key);
  if (H5Tis_variable_str(type.get()) > 0) {
    Hid memory(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memory.get(), H5T_VARIABLE);
    H5Tset_cset(memory.get(), H5Tget_cset(type.get()));
    char* text = nullptr;
    RSD_CHECK(H5Dread(dataset.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text) >= 0,
              "dataset {}: reading string '{}' failed", name_, key);
    std::string out = text != nullptr ? text : "";
    H5free_memory(text);
    return out;
  }
  const size_t size = H5Tget_size(type.get());
  std::string out(size, '\0');
  RSD_CHECK(H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0,
            "dataset {}: reading string '{}' failed", name_, key);
  out.resize(out.find('\0') == std::string::npos ? out.size() : out.find('\0'));
  return out;
}

std::optional<std::string> Hdf5File::ReadScalarText(const std::string& key, std::string* what) const {
  Hid dataset = OpenDataset(key);
  Hid type(H5Dget_type(dataset.get()), H5Tclose);
  Hid space(H5Dget_space(dataset.get()), H5Sclose);
  const H5T_class_t kind = H5Tget_class(type.get());
  const hssize_t points = H5Sget_simple_extent_npoints(space.get());
  if (kind == H5T_STRING && points == 1) return ReadString(key);
  if (points == 1 && kind == H5T_INTEGER) {
    long long value = 0;
    if (H5Dread(dataset.get(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value) >= 0) return std::to_string(value);
  }
  if (points == 1 && kind == H5T_FLOAT) {
    double value = 0;
    if (H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value) >= 0) return fmt::format("{}", value);
  }
  if (points == 1 && kind == H5T_ENUM) {  // h5py's booleans
    const NumericArray<uint8_t> flag = ReadFlags(key);
    if (flag.values.size() == 1) return flag.values[0] != 0 ? std::string("true") : std::string("false");
  }
  if (what != nullptr) {
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    *what = rank > 0 ? fmt::format("a {} array", fmt::join(dims, " × ")) : std::string("a value of an unsupported type");
  }
  return std::nullopt;
}

void Hdf5File::CreateGroup(const std::string& key) {
  if (HasLink(key)) return;
  const Hid properties = UntimedCreationProperties(H5P_GROUP_CREATE);
  Hid g(H5Gcreate2(file_.get(), key.c_str(), H5P_DEFAULT, properties.get(), H5P_DEFAULT), H5Gclose);
  RSD_CHECK(g.valid(), "{}: cannot create group '{}'", name_, key);
}

void Hdf5File::WriteFloats(const std::string& key, const std::vector<float>& values,
                           const std::vector<hsize_t>& dims) {
  Hid space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Hid d(H5Dcreate2(file_.get(), key.c_str(), H5T_IEEE_F32LE, space.get(), H5P_DEFAULT,
                   UntimedCreationProperties(H5P_DATASET_CREATE).get(), H5P_DEFAULT),
        H5Dclose);
  RSD_CHECK(d.valid(), "{}: cannot create dataset '{}'", name_, key);
  RSD_CHECK(H5Dwrite(d.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0,
            "{}: writing '{}' failed (disk full?)", name_, key);
}

void Hdf5File::WriteFlags(const std::string& key, const std::vector<uint8_t>& values) {
  Hid type(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
  const int8_t no = 0;
  const int8_t yes = 1;
  H5Tenum_insert(type.get(), "FALSE", &no);
  H5Tenum_insert(type.get(), "TRUE", &yes);
  const hsize_t dims[1] = {values.size()};
  Hid space(H5Screate_simple(1, dims, nullptr), H5Sclose);
  Hid d(H5Dcreate2(file_.get(), key.c_str(), type.get(), space.get(), H5P_DEFAULT,
                   UntimedCreationProperties(H5P_DATASET_CREATE).get(), H5P_DEFAULT),
        H5Dclose);
  RSD_CHECK(d.valid(), "{}: cannot create dataset '{}'", name_, key);
  RSD_CHECK(H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0,
            "{}: writing '{}' failed (disk full?)", name_, key);
}

void Hdf5File::WriteString(const std::string& key, const std::string& value) {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid d(H5Dcreate2(file_.get(), key.c_str(), type.get(), space.get(), H5P_DEFAULT,
                   UntimedCreationProperties(H5P_DATASET_CREATE).get(), H5P_DEFAULT),
        H5Dclose);
  RSD_CHECK(d.valid(), "{}: cannot create dataset '{}'", name_, key);
  const char* text = value.c_str();
  RSD_CHECK(H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text) >= 0,
            "{}: writing '{}' failed", name_, key);
}

void Hdf5File::WriteIntAttribute(const std::string& key, const std::string& attribute, int64_t value) {
  Hid object(H5Oopen(file_.get(), key.c_str(), H5P_DEFAULT), H5Oclose);
  RSD_CHECK(object.valid(), "{}: no '{}' to attach attribute '{}' to", name_, key, attribute);
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid a(H5Acreate2(object.get(), attribute.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  RSD_CHECK(a.valid(), "{}: cannot create attribute '{}' on '{}'", name_, attribute, key);
  RSD_CHECK(H5Awrite(a.get(), H5T_NATIVE_INT64, &value) >= 0, "{}: writing attribute '{}' failed", name_, attribute);
}

}  // namespace rsd::data
