#include "h5_file.hpp"

#include "femdem/fem/results.hpp"

#include <unistd.h>

#include <stdexcept>

namespace femdem::couple::h5 {

namespace {
std::runtime_error error(const std::filesystem::path& path, const std::string& what) {
  return std::runtime_error(path.string() + ": " + what);
}
}  // namespace

Reader::Reader(const std::filesystem::path& path, const std::string& format, int version)
    : path_(path),
      file_(
          [&] {
            // HDF5's own error stack printing stays off (as in libdem's reader): every failed
            // call below is reported by an exception naming the file and the item, and a
            // dataset of a type that does not convert would otherwise print a stack dump.
            H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
            return H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
          }(),
          H5Fclose) {
  if (!file_.valid()) throw error(path, "cannot open as HDF5 (missing or not an HDF5 file)");
  const std::string found = string_attribute("format");
  if (found != format)
    throw error(path, "attribute 'format' is '" + found + "', expected '" + format + "'");
  const double found_version = attribute("version");  // compared as read: any number
  if (found_version != static_cast<double>(version))
    throw error(path, "format version " + std::to_string(found_version) + ", this build reads " +
                          std::to_string(version));
}

namespace {
// One value: an attribute of another shape would overflow the buffer it is read into.
bool scalar_attribute(hid_t attribute) {
  Handle space(H5Aget_space(attribute), H5Sclose);
  return space.valid() && H5Sget_simple_extent_npoints(space.get()) == 1;
}
}  // namespace

double Reader::attribute(const char* name) const {
  if (H5Aexists(file_.get(), name) <= 0)
    throw error(path_, std::string("missing attribute '") + name + "'");
  Handle a(H5Aopen(file_.get(), name, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || !scalar_attribute(a.get()))
    throw error(path_, std::string("attribute '") + name + "': expected a single number");
  double value = 0.0;
  if (!a.valid() || H5Aread(a.get(), H5T_NATIVE_DOUBLE, &value) < 0)
    throw error(path_, std::string("attribute '") + name + "': not a number");
  return value;
}

double Reader::attribute_or(const char* name, double absent) const {
  return H5Aexists(file_.get(), name) > 0 ? attribute(name) : absent;
}

bool Reader::has_attribute(const char* name) const {
  return H5Aexists(file_.get(), name) > 0;
}

std::string Reader::string_attribute(const char* name) const {
  if (H5Aexists(file_.get(), name) <= 0)
    throw error(path_, std::string("missing attribute '") + name + "'");
  Handle a(H5Aopen(file_.get(), name, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || !scalar_attribute(a.get()))
    throw error(path_, std::string("attribute '") + name + "': expected a single string");
  Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw error(path_, std::string("attribute '") + name + "': not a string");
  const std::size_t size = H5Tget_size(type.get());
  std::string value(size, '\0');
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), size);
  if (H5Aread(a.get(), mem.get(), value.data()) < 0)
    throw error(path_, std::string("attribute '") + name + "': unreadable");
  value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
  return value;
}

std::vector<double> Reader::doubles(const char* name, std::size_t rows, std::size_t columns) const {
  if (H5Lexists(file_.get(), name, H5P_DEFAULT) <= 0)
    throw error(path_, std::string("missing dataset '") + name + "'");
  Handle set(H5Dopen2(file_.get(), name, H5P_DEFAULT), H5Dclose);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  hsize_t dims[2] = {0, 1};
  if (rank < 1 || rank > 2 || H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0)
    throw error(path_, std::string("dataset '") + name + "': expected a 1D or 2D array");
  if (rank == 1) dims[1] = 1;
  if (dims[0] != rows || (columns > 0 && dims[1] != columns))
    throw error(path_, std::string("dataset '") + name + "': shape " + std::to_string(dims[0]) +
                           " x " + std::to_string(dims[1]) + ", expected " + std::to_string(rows) +
                           " x " + std::to_string(columns));
  std::vector<double> data(dims[0] * dims[1]);
  if (!data.empty() &&
      H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw error(path_, std::string("dataset '") + name + "': unreadable");
  return data;
}

std::vector<std::uint64_t> Reader::uint64s(const char* name, std::size_t count) const {
  if (H5Lexists(file_.get(), name, H5P_DEFAULT) <= 0)
    throw error(path_, std::string("missing dataset '") + name + "'");
  Handle set(H5Dopen2(file_.get(), name, H5P_DEFAULT), H5Dclose);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != static_cast<hssize_t>(count))
    throw error(path_, std::string("dataset '") + name + "': expected " + std::to_string(count) +
                           " values");
  std::vector<std::uint64_t> data(count);
  if (count > 0 &&
      H5Dread(set.get(), H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw error(path_, std::string("dataset '") + name + "': unreadable");
  return data;
}

Writer::Writer(const std::filesystem::path& path, const std::string& format, int version)
    : path_(path) {
  string_attribute("format", format);
  attribute("version", version);
}

void Writer::attribute(const char* name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(file_.id(), name, H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!a.valid() || H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value) < 0)
    throw error(path_, std::string("cannot write attribute ") + name);
}

void Writer::string_attribute(const char* name, const std::string& value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(1, value.size()));
  Handle a(H5Acreate2(file_.id(), name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  if (!a.valid() || H5Awrite(a.get(), type.get(), padded.data()) < 0)
    throw error(path_, std::string("cannot write attribute ") + name);
}

void Writer::doubles(const char* name, std::span<const double> data, std::size_t rows,
                     std::size_t columns) {
  const hsize_t dims[2] = {rows, columns};
  Handle space(H5Screate_simple(columns > 0 ? 2 : 1, dims, nullptr), H5Sclose);
  Handle set(H5Dcreate2(file_.id(), name, H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT),
             H5Dclose);
  if (!set.valid() || (!data.empty() && H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                                                 H5P_DEFAULT, data.data()) < 0))
    throw error(path_, std::string("cannot write dataset ") + name);
}

void Writer::uint64s(const char* name, const std::vector<std::uint64_t>& data) {
  const hsize_t count = data.size();
  Handle space(H5Screate_simple(1, &count, nullptr), H5Sclose);
  Handle set(H5Dcreate2(file_.id(), name, H5T_NATIVE_UINT64, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT),
             H5Dclose);
  if (!set.valid() || (!data.empty() && H5Dwrite(set.get(), H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL,
                                                 H5P_DEFAULT, data.data()) < 0))
    throw error(path_, std::string("cannot write dataset ") + name);
}

std::filesystem::path Writer::temporary() const {
  return path_.string() + ".tmp." + std::to_string(::getpid());
}

// (fem::Error, which it throws on a failed write, is a std::runtime_error.)
void Writer::commit() {
  file_.commit(path_, temporary());
}

}  // namespace femdem::couple::h5
