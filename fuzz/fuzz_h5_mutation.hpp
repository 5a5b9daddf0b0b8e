#pragma once
// Structure-aware mutation of a valid HDF5 file for the fuzz targets of femdem's HDF5 readers:
// the input bytes pick one object of the file (a dataset or an attribute of a group) and replace
// it by one of another shape, type or value (NaN, infinities, huge, negative, empty), delete it,
// or truncate the file. The HDF5 library's own byte-level robustness is not under test (it is
// not femdem's code); femdem's checks of what the library returns are.
#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace femdem::fuzz {

struct H5Object {
  std::string group, name;
  bool attribute = false;
};

struct AttributeNames {
  std::vector<H5Object>* objects;
  std::string group;
};

inline herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* out) {
  auto* names = static_cast<AttributeNames*>(out);
  if (std::string(name) != "format" && std::string(name) != "version")
    names->objects->push_back({names->group, name, true});
  return 0;
}

inline herr_t collect_dataset(hid_t root, const char* name, const H5O_info_t* info, void* out) {
  if (info->type == H5O_TYPE_DATASET)
    static_cast<std::vector<H5Object>*>(out)->push_back({"/", name, false});
  if (info->type == H5O_TYPE_GROUP) {
    // The attributes the group really has (a checkpoint keeps its scalars as attributes of the
    // root), then the usual format attributes whether it has them or not.
    AttributeNames names{static_cast<std::vector<H5Object>*>(out), name};
    H5Aiterate_by_name(root, name, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute, &names,
                       H5P_DEFAULT);
    static_cast<std::vector<H5Object>*>(out)->push_back({name, "format", true});
    static_cast<std::vector<H5Object>*>(out)->push_back({name, "format_version", true});
    static_cast<std::vector<H5Object>*>(out)->push_back({name, "version", true});
    static_cast<std::vector<H5Object>*>(out)->push_back({name, "config", true});
  }
  return 0;
}

/// Copies `base` to `out` with one mutation chosen by `in`.
inline void mutate_h5(const std::filesystem::path& base, const std::filesystem::path& out,
                      FuzzedDataProvider& in) {
  std::filesystem::copy_file(base, out, std::filesystem::copy_options::overwrite_existing);
  const int action = in.ConsumeIntegralInRange(0, 9);
  if (action == 9) {  // truncate
    const auto size = std::filesystem::file_size(out);
    std::filesystem::resize_file(out, in.ConsumeIntegralInRange<std::uintmax_t>(0, size));
    return;
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen(out.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) return;
  std::vector<H5Object> objects;
  H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &objects, H5O_INFO_BASIC);
  if (objects.empty()) {
    H5Fclose(file);
    return;
  }
  const H5Object& target = objects[in.ConsumeIntegralInRange<std::size_t>(0, objects.size() - 1)];
  const hid_t location = H5Oopen(file, target.group.c_str(), H5P_DEFAULT);
  if (location < 0) {
    H5Fclose(file);
    return;
  }
  if (target.attribute) {
    if (H5Aexists(location, target.name.c_str()) > 0) H5Adelete(location, target.name.c_str());
  } else {
    H5Ldelete(location, target.name.c_str(), H5P_DEFAULT);
  }
  if (action > 0) {  // action 0 only deletes; the others write a replacement
    const double values[] = {0.0,
                             -1.0,
                             1.0,
                             7.0,
                             1e308,
                             -1e308,
                             4e9,
                             std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             0.5};
    const hsize_t rows = in.ConsumeIntegralInRange<hsize_t>(0, 64);
    const hsize_t cols = in.ConsumeIntegralInRange<hsize_t>(1, 3);
    const int rank = in.ConsumeIntegralInRange(0, 2);  // scalar, 1D, 2D
    std::vector<double> data(std::max<hsize_t>(1, rows * cols));
    const double fill = values[in.ConsumeIntegralInRange(0, 9)];
    for (double& v : data) v = in.ConsumeBool() ? fill : in.ConsumeFloatingPoint<double>();
    const hsize_t dims[2] = {rows, cols};
    const hid_t space = rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims, nullptr);
    const bool as_string = action == 8;
    const bool as_int = action == 7;
    hid_t type = H5Tcopy(as_string ? H5T_C_S1 : as_int ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE);
    if (as_string) H5Tset_size(type, 8);
    std::vector<int> ints(data.size());
    for (std::size_t i = 0; i < data.size(); ++i)
      ints[i] = std::isfinite(data[i]) && std::abs(data[i]) < 2e9 ? int(data[i]) : -7;
    std::vector<char> text(8 * data.size(), 'x');
    const void* buffer = as_string ? static_cast<const void*>(text.data())
                         : as_int  ? static_cast<const void*>(ints.data())
                                   : static_cast<const void*>(data.data());
    const bool empty = rank > 0 && rows == 0;
    if (target.attribute) {
      const hid_t a =
          H5Acreate2(location, target.name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) {
        if (!empty) H5Awrite(a, type, buffer);
        H5Aclose(a);
      }
    } else {
      const hid_t d = H5Dcreate2(location, target.name.c_str(), type, space, H5P_DEFAULT,
                                 H5P_DEFAULT, H5P_DEFAULT);
      if (d >= 0) {
        if (!empty) H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
        H5Dclose(d);
      }
    }
    H5Tclose(type);
    H5Sclose(space);
  }
  H5Oclose(location);
  H5Fclose(file);
}

}  // namespace femdem::fuzz
