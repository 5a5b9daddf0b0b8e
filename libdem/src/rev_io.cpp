#include "femdem/dem/rev_io.hpp"

#include <hdf5.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "femdem/dem/atomic_file.hpp"
#include "femdem/dem/error.hpp"

namespace femdem::dem {

namespace {

// RAII for HDF5 identifiers.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

template <typename T>
hid_t native_type();
template <>
hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t native_type<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}
template <>
hid_t native_type<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}
template <>
hid_t native_type<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}
template <>
hid_t native_type<int>() {
  return H5T_NATIVE_INT;
}

template <typename T>
void write_array(hid_t location, const char* name, const T* data, hsize_t count) {
  Handle space(H5Screate_simple(1, &count, nullptr), H5Sclose);
  Handle set(H5Dcreate2(location, name, native_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT),
             H5Dclose);
  if (!set.valid() ||
      (count && H5Dwrite(set.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
    throw DemError(std::string("HDF5: cannot write dataset '") + name + "'");
}

template <typename T>
void write_vector(hid_t location, const char* name, const std::vector<T>& values) {
  write_array(location, name, values.data(), values.size());
}

template <typename T>
std::vector<T> read_vector(hid_t location, const char* name, const std::string& where) {
  if (H5Lexists(location, name, H5P_DEFAULT) <= 0)
    throw DemError(where + ": missing dataset '" + name + "'");
  Handle set(H5Dopen2(location, name, H5P_DEFAULT), H5Dclose);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  if (!set.valid() || !space.valid() || H5Sget_simple_extent_ndims(space.get()) != 1)
    throw DemError(where + ": dataset '" + name + "' is not a one-dimensional array");
  hsize_t count = 0;
  H5Sget_simple_extent_dims(space.get(), &count, nullptr);
  std::vector<T> values(count);
  if (count &&
      H5Dread(set.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw DemError(where + ": cannot read dataset '" + name + "' (truncated or wrong type)");
  return values;
}

template <typename T>
std::vector<T> read_exact(hid_t location, const char* name, std::size_t count,
                          const std::string& where) {
  std::vector<T> values = read_vector<T>(location, name, where);
  if (values.size() != count)
    throw DemError(where + ": dataset '" + name + "' has " + std::to_string(values.size()) +
                   " entries, expected " + std::to_string(count));
  return values;
}

void write_matrix(hid_t location, const char* name, const Eigen::Matrix2d& m) {
  const double values[4] = {m(0, 0), m(0, 1), m(1, 0), m(1, 1)};
  write_array(location, name, values, 4);
}
Eigen::Matrix2d read_matrix(hid_t location, const char* name, const std::string& where) {
  const std::vector<double> v = read_exact<double>(location, name, 4, where);
  Eigen::Matrix2d m;
  m << v[0], v[1], v[2], v[3];
  return m;
}

void write_string_attribute(hid_t location, const char* name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.empty() ? 1 : value.size());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(H5Acreate2(location, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose);
  const std::string stored = value.empty() ? std::string(1, '\0') : value;
  if (!attribute.valid() || H5Awrite(attribute.get(), type.get(), stored.data()) < 0)
    throw DemError(std::string("HDF5: cannot write attribute '") + name + "'");
}

// One value: an attribute of another shape would overflow the buffer it is read into.
bool scalar_attribute(hid_t attribute) {
  Handle space(H5Aget_space(attribute), H5Sclose);
  return space.valid() && H5Sget_simple_extent_npoints(space.get()) == 1;
}

std::string read_string_attribute(hid_t location, const char* name) {
  if (H5Aexists(location, name) <= 0) return {};
  Handle attribute(H5Aopen(location, name, H5P_DEFAULT), H5Aclose);
  if (!attribute.valid() || !scalar_attribute(attribute.get())) return {};
  Handle type(H5Aget_type(attribute.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) return {};
  std::string value(H5Tget_size(type.get()), '\0');
  Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(memory.get(), value.size());
  H5Aread(attribute.get(), memory.get(), value.data());
  while (!value.empty() && value.back() == '\0') value.pop_back();
  return value;
}

void write_int_attribute(hid_t location, const char* name, int value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(
      H5Acreate2(location, name, H5T_NATIVE_INT, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attribute.valid() || H5Awrite(attribute.get(), H5T_NATIVE_INT, &value) < 0)
    throw DemError(std::string("HDF5: cannot write attribute '") + name + "'");
}

int read_int_attribute(hid_t location, const char* name, const std::string& where) {
  if (H5Aexists(location, name) <= 0)
    throw DemError(where + ": missing attribute '" + name + "' (not a femdem REV state?)");
  Handle attribute(H5Aopen(location, name, H5P_DEFAULT), H5Aclose);
  if (!attribute.valid() || !scalar_attribute(attribute.get()))
    throw DemError(where + ": attribute '" + name + "' is not a single integer");
  int value = 0;
  if (H5Aread(attribute.get(), H5T_NATIVE_INT, &value) < 0)
    throw DemError(where + ": attribute '" + name + "' is not an integer");
  return value;
}

// Silence HDF5's own error stack printing; femdem reports errors itself.
struct QuietHdf5 {
  QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};

}  // namespace

void write_rev_state(long long location_id, const RevState& s) {
  const hid_t g = static_cast<hid_t>(location_id);
  write_string_attribute(g, "format", "femdem-rev");
  write_int_attribute(g, "format_version", kRevFormatVersion);
  write_vector(g, "radius", s.radius);
  write_vector(g, "sx", s.sx);
  write_vector(g, "sy", s.sy);
  write_vector(g, "vx", s.vx);
  write_vector(g, "vy", s.vy);
  write_vector(g, "omega", s.omega);
  write_matrix(g, "h", s.h);
  write_matrix(g, "h_reference", s.h_reference);
  const int remap[4] = {s.remap(0, 0), s.remap(0, 1), s.remap(1, 0), s.remap(1, 1)};
  write_array(g, "remap", remap, 4);
  write_matrix(g, "velocity_gradient", s.velocity_gradient);
  write_vector(g, "pair_first", s.pair_first);
  write_vector(g, "pair_second", s.pair_second);
  write_vector(g, "tangential_force", s.tangential_force);
  write_vector(g, "pair_flags", s.pair_flags);
  write_vector(g, "build_sx", s.build_sx);
  write_vector(g, "build_sy", s.build_sy);
  write_matrix(g, "build_h", s.build_h);
  const ContactMaterial& m = s.material;
  const std::vector<double> scalars{m.normal_stiffness,
                                    m.tangential_stiffness,
                                    m.friction,
                                    m.cohesion_force,
                                    m.damping_ratio,
                                    s.time_step,
                                    s.skin,
                                    s.time,
                                    s.energy.work_on_cell,
                                    s.energy.friction_dissipated,
                                    s.energy.damping_dissipated,
                                    s.energy.breakage_released,
                                    s.energy.initial_kinetic,
                                    s.energy.initial_potential,
                                    s.controller.integral(0),
                                    s.controller.integral(1),
                                    s.controller.integral(2)};
  write_vector(g, "scalars", scalars);
  const std::vector<std::uint64_t> counters{s.steps,
                                            s.list_builds,
                                            s.remaps,
                                            s.cemented_at_reference,
                                            s.broken_by_sliding,
                                            s.broken_by_opening,
                                            s.track_energy ? 1u : 0u};
  write_vector(g, "counters", counters);
}

RevState read_rev_state(long long location_id, const std::string& where) {
  const hid_t g = static_cast<hid_t>(location_id);
  const std::string format = read_string_attribute(g, "format");
  if (format != "femdem-rev") throw DemError(where + ": not a femdem REV state (format attribute)");
  const int version = read_int_attribute(g, "format_version", where);
  if (version != kRevFormatVersion)
    throw DemError(where + ": REV format version " + std::to_string(version) +
                   ", this femdem reads version " + std::to_string(kRevFormatVersion));
  RevState s;
  s.radius = read_vector<double>(g, "radius", where);
  const std::size_t n = s.radius.size();
  s.sx = read_exact<double>(g, "sx", n, where);
  s.sy = read_exact<double>(g, "sy", n, where);
  s.vx = read_exact<double>(g, "vx", n, where);
  s.vy = read_exact<double>(g, "vy", n, where);
  s.omega = read_exact<double>(g, "omega", n, where);
  s.h = read_matrix(g, "h", where);
  s.h_reference = read_matrix(g, "h_reference", where);
  const std::vector<int> remap = read_exact<int>(g, "remap", 4, where);
  s.remap << remap[0], remap[1], remap[2], remap[3];
  s.velocity_gradient = read_matrix(g, "velocity_gradient", where);
  s.pair_first = read_vector<std::uint32_t>(g, "pair_first", where);
  const std::size_t pairs = s.pair_first.size();
  s.pair_second = read_exact<std::uint32_t>(g, "pair_second", pairs, where);
  s.tangential_force = read_exact<double>(g, "tangential_force", pairs, where);
  s.pair_flags = read_exact<std::uint8_t>(g, "pair_flags", pairs, where);
  s.build_sx = read_exact<double>(g, "build_sx", n, where);
  s.build_sy = read_exact<double>(g, "build_sy", n, where);
  s.build_h = read_matrix(g, "build_h", where);
  const std::vector<double> v = read_exact<double>(g, "scalars", 17, where);
  s.material = ContactMaterial{v[0], v[1], v[2], v[3], v[4]};
  s.time_step = v[5];
  s.skin = v[6];
  s.time = v[7];
  s.energy = EnergyLedger{v[8], v[9], v[10], v[11], v[12], v[13]};
  s.controller.integral = Eigen::Vector3d(v[14], v[15], v[16]);
  const std::vector<std::uint64_t> c = read_exact<std::uint64_t>(g, "counters", 7, where);
  s.steps = c[0];
  s.list_builds = c[1];
  s.remaps = c[2];
  s.cemented_at_reference = c[3];
  s.broken_by_sliding = c[4];
  s.broken_by_opening = c[5];
  s.track_energy = c[6] != 0;
  // Structural checks: indices in range and sorted, finite numbers, a proper cell.
  for (std::size_t k = 0; k < pairs; ++k) {
    if (s.pair_first[k] >= s.pair_second[k] || s.pair_second[k] >= n ||
        (k && (static_cast<std::uint64_t>(s.pair_first[k - 1]) << 32 | s.pair_second[k - 1]) >=
                  (static_cast<std::uint64_t>(s.pair_first[k]) << 32 | s.pair_second[k])))
      throw DemError(where + ": neighbour pairs out of range or not sorted");
  }
  // Every number finite, named by its dataset: one NaN spreads to the whole REV in one step.
  const std::pair<const char*, const std::vector<double>*> arrays[] = {
      {"radius", &s.radius},
      {"sx", &s.sx},
      {"sy", &s.sy},
      {"vx", &s.vx},
      {"vy", &s.vy},
      {"omega", &s.omega},
      {"build_sx", &s.build_sx},
      {"build_sy", &s.build_sy},
      {"tangential_force", &s.tangential_force},
      {"scalars", &v}};
  for (const auto& [name, array] : arrays)
    for (double x : *array)
      if (!std::isfinite(x))
        throw DemError(where + ": dataset '" + name + "' has a non-finite value");
  const std::pair<const char*, const Eigen::Matrix2d*> matrices[] = {
      {"h", &s.h},
      {"h_reference", &s.h_reference},
      {"velocity_gradient", &s.velocity_gradient},
      {"build_h", &s.build_h}};
  for (const auto& [name, matrix] : matrices)
    if (!matrix->allFinite())
      throw DemError(where + ": dataset '" + name + "' has a non-finite value");
  for (double r : s.radius)
    if (!(r > 0.0)) throw DemError(where + ": dataset 'radius' has a non-positive radius");
  // Reduced coordinates are kept in [0, 1) (wrap_unit); the cell lists index bins with them.
  for (const auto& [name, array] : {std::pair{"sx", &s.sx}, std::pair{"sy", &s.sy}})
    for (double x : *array)
      if (!(x >= 0.0 && x < 1.0))
        throw DemError(where + ": dataset '" + name +
                       "' has a reduced coordinate outside [0, 1) (a position outside the cell)");
  if (!(s.h.determinant() > 0.0) || !(s.h_reference.determinant() > 0.0))
    throw DemError(where + ": dataset '" +
                   std::string(s.h.determinant() > 0.0 ? "h_reference" : "h") +
                   "': the cell matrix has det <= 0");
  const ContactMaterial& m = s.material;
  if (!(m.normal_stiffness > 0.0) || !(m.tangential_stiffness >= 0.0) || !(m.friction >= 0.0) ||
      !(m.cohesion_force >= 0.0) || !(m.damping_ratio >= 0.0 && m.damping_ratio < 1.0))
    throw DemError(where +
                   ": dataset 'scalars': contact law out of range (need kn > 0, kt >= 0, "
                   "mu >= 0, f_c >= 0, damping ratio in [0, 1))");
  if (!(s.time_step > 0.0) || !(s.skin > 0.0))
    throw DemError(where + ": dataset 'scalars': the time step and the skin must be > 0");
  return s;
}

namespace {

// The file is built in memory (HDF5's core driver, no backing store) and written by
// write_file_atomically: HDF5 never writes to the disk itself. A failed H5Fclose on a full disk
// leaves HDF5 1.10 with a half-destroyed file that its exit handler then closes again (a
// segfault at exit), and its writes report no cause; here every disk write is checked by us.
std::string rev_file_image(const RevState& state, const std::string& config_yaml) {
  Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!access.valid() || H5Pset_fapl_core(access.get(), 1 << 20, 0) < 0)
    throw DemError("HDF5: cannot set up an in-memory file");
  std::string image;
  {
    // Each file its own name: HDF5 takes two open core files of one name for the same file.
    static std::atomic<long> count{0};
    const std::string name = "rev-in-memory-" + std::to_string(++count) + ".h5";
    Handle file(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), H5Fclose);
    if (!file.valid()) throw DemError("HDF5: cannot create an in-memory file");
    {
      Handle group(H5Gcreate2(file.get(), "rev", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      if (!group.valid()) throw DemError("HDF5: cannot create group '/rev'");
      write_rev_state(group.get(), state);
      write_string_attribute(group.get(), "config", config_yaml);
    }
    // Flushed first: the image holds the superblock as last written (end of file included).
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) throw DemError("HDF5: cannot flush");
    const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
    if (size > 0) {
      image.resize(static_cast<std::size_t>(size));
      if (H5Fget_file_image(file.get(), image.data(), image.size()) != size) image.clear();
    }
    if (image.empty()) throw DemError("HDF5: cannot get the in-memory file's image");
  }
  return image;
}

}  // namespace

void save_rev(const std::string& path, const RevState& state, const std::string& config_yaml) {
  static QuietHdf5 quiet;
  write_file_atomically(path, rev_file_image(state, config_yaml));
}

RevState load_rev(const std::string& path, std::string* config_yaml) {
  static QuietHdf5 quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw DemError(path + ": not an HDF5 file (missing, truncated or another format)");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) throw DemError(path + ": cannot open");
  if (H5Lexists(file.get(), "rev", H5P_DEFAULT) <= 0)
    throw DemError(path + ": no group '/rev' (not a femdem REV file)");
  Handle group(H5Gopen2(file.get(), "rev", H5P_DEFAULT), H5Gclose);
  RevState state = read_rev_state(group.get(), path);
  if (config_yaml) *config_yaml = read_string_attribute(group.get(), "config");
  return state;
}

}  // namespace femdem::dem
