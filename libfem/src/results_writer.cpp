#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "femdem/fem/h5_memory_file.hpp"
#include "femdem/fem/results.hpp"

namespace femdem::fem {

StrainInvariants strain_invariants(const Mat2& F, Kinematics kinematics) {
  Mat2 E;
  if (kinematics == Kinematics::large) {
    E = 0.5 * (F.transpose() * F - Mat2::Identity());
  } else {
    const Mat2 H = F - Mat2::Identity();
    E = 0.5 * (H + H.transpose());
  }
  const double tr = E.trace();
  Eigen::Matrix3d e = Eigen::Matrix3d::Zero();
  e.topLeftCorner<2, 2>() = E;
  e -= tr / 3 * Eigen::Matrix3d::Identity();
  return {tr, 0.5 * (e.array() * e.array()).sum()};
}

Mat2 cauchy_stress(const Mat2& F, const Mat2& P, Kinematics kinematics) {
  if (kinematics == Kinematics::small) return 0.5 * (P + P.transpose());
  return P * F.transpose() / F.determinant();
}

namespace {

// RAII for HDF5 ids: every id is closed on every path, an exception included.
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

void check(herr_t status, const std::string& what) {
  if (status < 0) throw Error("HDF5 error while writing " + what);
}

template <typename T>
void write_dataset(hid_t loc, const std::string& name, hid_t type, const std::vector<T>& data,
                   hsize_t rows, hsize_t cols) {
  const hsize_t dims[2] = {rows, cols};
  Handle space(H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), H5Sclose);
  Handle set(
      H5Dcreate2(loc, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!set.valid()) throw Error("HDF5: cannot create dataset " + name);
  if (!data.empty())
    check(H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), name);
}

void write_matrix(hid_t loc, const std::string& name, const std::vector<double>& data, hsize_t rows,
                  hsize_t cols) {
  write_dataset(loc, name, H5T_NATIVE_DOUBLE, data, rows, cols);
}

void write_ints(hid_t loc, const std::string& name, const std::vector<long long>& data,
                hsize_t rows, hsize_t cols) {
  write_dataset(loc, name, H5T_NATIVE_LLONG, data, rows, cols);
}

void write_attribute(hid_t loc, const std::string& name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(
      H5Acreate2(loc, name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  if (!attr.valid()) throw Error("HDF5: cannot create attribute " + name);
  check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), name);
}

void write_attribute(hid_t loc, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  check(H5Tset_size(type.get(), value.size() + 1), name);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
  if (!attr.valid()) throw Error("HDF5: cannot create attribute " + name);
  check(H5Awrite(attr.get(), type.get(), value.c_str()), name);
}

// A group that closes itself.
Handle make_group(hid_t loc, const std::string& name) {
  const hid_t id = H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw Error("HDF5: cannot create group " + name);
  return Handle(id, H5Gclose);
}

const char* xdmf_topology(ElementType t) {
  switch (t) {
    case ElementType::Q4:
      return "Quadrilateral";
    case ElementType::Q8:
      return "Quadrilateral_8";
    case ElementType::T6:
      return "Triangle_6";
  }
  return "";
}

std::string increment_name(int increment) {
  std::ostringstream name;
  name << std::setw(6) << std::setfill('0') << increment;
  return name.str();
}

// HDF5 without its error stack printed (a missing or foreign file is reported by the caller).
hid_t open_quietly(const std::filesystem::path& path) {
  H5E_auto2_t old_func;
  void* old_data;
  H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  H5Eset_auto2(H5E_DEFAULT, old_func, old_data);
  return id;
}

}  // namespace

std::string csv_rows_up_to(const std::string& text, int last_increment) {
  std::string kept;
  std::size_t begin = 0;
  bool header = true;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) break;  // an unterminated last line is half written
    const std::string line = text.substr(begin, end - begin + 1);
    begin = end + 1;
    if (header) {
      kept += line;
      header = false;
      continue;
    }
    char* after = nullptr;
    const long increment = std::strtol(line.c_str(), &after, 10);
    if (after != line.c_str() && increment <= last_increment) kept += line;
  }
  return kept;
}

struct ResultsWriter::Impl {
  std::filesystem::path folder;
  std::vector<std::string> groups;
  AppendFile csv;
  std::vector<std::pair<int, double>> written;  // increment, time
  std::vector<std::string> cell_fields;
  std::size_t n_nodes = 0, n_elements = 0, nodes_per_element = 0;
  ElementType type = ElementType::Q8;
  bool single_type = true;
  bool finished = false;

  // While the run goes on: one file per increment and the mesh file, under increments/.
  std::filesystem::path increments_folder() const { return folder / "increments"; }
  std::filesystem::path increment_file(int increment) const {
    return increments_folder() / (increment_name(increment) + ".h5");
  }
  std::filesystem::path mesh_file() const { return increments_folder() / "mesh.h5"; }

  // The XDMF time series over the increments written so far; `file_of(increment)` (or of -1,
  // the mesh) names the HDF5 file holding it, relative to the folder.
  void write_xdmf(const std::function<std::string(int)>& file_of) const {
    std::ostringstream x;
    x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
    if (single_type) {
      x << "  <Grid Name=\"fem\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
      const std::string mesh_h5 = file_of(-1);
      for (const auto& [inc, t] : written) {
        const std::string data = file_of(inc) + ":/increments/" + increment_name(inc);
        x << "   <Grid Name=\"increment " << inc << "\" GridType=\"Uniform\">\n"
          << "    <Time Value=\"" << std::setprecision(12) << t << "\"/>\n"
          << "    <Topology TopologyType=\"" << xdmf_topology(type) << "\" NumberOfElements=\""
          << n_elements << "\">\n     <DataItem Dimensions=\"" << n_elements << " "
          << nodes_per_element << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << mesh_h5
          << ":/mesh/connectivity</DataItem>\n"
          << "    </Topology>\n    <Geometry GeometryType=\"XY\">\n     <DataItem Dimensions=\""
          << n_nodes << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << mesh_h5
          << ":/mesh/nodes</DataItem>\n"
          << "    </Geometry>\n"
          << "    <Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">\n"
          << "     <DataItem Dimensions=\"" << n_nodes
          << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << data
          << "/displacement</DataItem>\n    </Attribute>\n";
        for (const auto& f : cell_fields) {
          const bool vec = f == "cauchy_stress";
          x << "    <Attribute Name=\"" << f << (vec ? " (xx yy xy)" : "") << "\" AttributeType=\""
            << (vec ? "Vector" : "Scalar") << "\" Center=\"Cell\">\n     <DataItem Dimensions=\""
            << n_elements << (vec ? " 3" : "")
            << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << data << "/cell/" << f
            << "</DataItem>\n    </Attribute>\n";
        }
        x << "   </Grid>\n";
      }
      x << "  </Grid>\n";
    }
    x << " </Domain>\n</Xdmf>\n";
    write_text_atomically(folder / "results.xdmf", x.str());
  }
  std::string running_file(int increment) const {
    return increment < 0 ? "increments/mesh.h5" : "increments/" + increment_name(increment) + ".h5";
  }
};

ResultsWriter::ResultsWriter(const std::filesystem::path& folder, const StaticSolver& solver,
                             std::vector<std::string> history_groups, int resume_after)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.folder = folder;
  m.groups = std::move(history_groups);
  std::filesystem::create_directories(m.increments_folder());
  const Mesh& mesh = solver.mesh();
  m.n_nodes = mesh.nodes.size();
  m.n_elements = mesh.elements.size();
  m.type = mesh.elements.front().type;
  for (const auto& el : mesh.elements) m.single_type = m.single_type && el.type == m.type;
  m.nodes_per_element = node_count(m.type);
  // The cell fields of every increment (written by write_increment in this order).
  m.cell_fields = {"cauchy_stress", "strain_volumetric", "strain_deviator_J2"};
  for (const auto& f : solver.output_names()) m.cell_fields.push_back(f);

  // history.csv: a new one, or on a restart the rows up to the restart increment.
  std::string header = "increment,time,newton_iterations";
  for (const auto& g : m.groups) header += "," + g + "_fx," + g + "_fy," + g + "_ux," + g + "_uy";
  header += "\n";
  std::string kept = header;
  if (resume_after >= 0 && std::filesystem::exists(folder / "history.csv")) {
    std::ifstream in(folder / "history.csv", std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    kept = csv_rows_up_to(text, resume_after);
    if (kept.empty()) kept = header;
  }
  write_text_atomically(folder / "history.csv", kept);
  m.csv.open(folder / "history.csv");

  // Increment files: a restart keeps those up to its increment; a new run starts empty.
  for (const auto& entry : std::filesystem::directory_iterator(m.increments_folder())) {
    const std::string name = entry.path().filename().string();
    int increment = -1;
    char tail = 0;
    const bool data = std::sscanf(name.c_str(), "%d.h%c", &increment, &tail) == 2 &&
                      name == increment_name(increment) + ".h5";
    if (data && resume_after >= 0 && increment <= resume_after) {
      const Handle f(open_quietly(entry.path()), H5Fclose);
      if (!f.valid()) throw Error(entry.path().string() + ": not a readable HDF5 file");
      double time = 0.0;
      const std::string group = "/increments/" + increment_name(increment);
      const Handle a(H5Aopen_by_name(f.get(), group.c_str(), "time", H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose);
      const bool ok = a.valid() && H5Aread(a.get(), H5T_NATIVE_DOUBLE, &time) >= 0;
      if (!ok) throw Error(entry.path().string() + ": no time attribute in " + group);
      m.written.push_back({increment, time});
    } else if (!(resume_after >= 0 && entry.path() == m.mesh_file())) {
      // Later than the restart, stale or temporary. A restart keeps mesh.h5 (rewritten below
      // whole): results.xdmf names it, and a kill in between must not leave it dangling.
      std::filesystem::remove(entry.path());
    }
  }
  std::sort(m.written.begin(), m.written.end());

  // Mesh and Gauss-point addressing, once.
  H5MemoryFile h5;
  {
    const Handle mesh_group = make_group(h5.id(), "mesh");
    const hid_t g = mesh_group.get();
    std::vector<double> xy;
    for (const auto& x : mesh.nodes) {
      xy.push_back(x(0));
      xy.push_back(x(1));
    }
    write_matrix(g, "nodes", xy, m.n_nodes, 2);
    std::vector<long long> ids(mesh.node_ids.begin(), mesh.node_ids.end());
    write_ints(g, "node_ids", ids, m.n_nodes, 1);
    std::vector<long long> eids, conn;
    for (const auto& el : mesh.elements) {
      eids.push_back(static_cast<long long>(el.id));
      if (m.single_type) conn.insert(conn.end(), el.nodes.begin(), el.nodes.end());
    }
    write_ints(g, "element_ids", eids, m.n_elements, 1);
    if (m.single_type) {
      write_ints(g, "connectivity", conn, m.n_elements, m.nodes_per_element);
      write_attribute(g, "element_type", to_string(m.type));
    }
  }
  // Gauss-point addressing: (element id, point index) and reference position.
  {
    const Handle gauss_group = make_group(h5.id(), "gauss");
    const hid_t gp = gauss_group.get();
    const auto& off = solver.point_offsets();
    std::vector<long long> pe, pq;
    std::vector<double> pos;
    for (std::size_t e = 0; e < m.n_elements; ++e)
      for (std::size_t p = off[e]; p < off[e + 1]; ++p) {
        pe.push_back(static_cast<long long>(mesh.elements[e].id));
        pq.push_back(static_cast<long long>(p - off[e]));
        const Vec2 x = solver.point_position(p);
        pos.push_back(x(0));
        pos.push_back(x(1));
      }
    write_ints(gp, "element_id", pe, pe.size(), 1);
    write_ints(gp, "point_index", pq, pq.size(), 1);
    write_matrix(gp, "position", pos, pe.size(), 2);
    write_attribute(gp, "strain_measure",
                    solver.kinematics() == Kinematics::large ? "Green-Lagrange E = (F^T F - I)/2"
                                                             : "linear sym(F - I)");
  }
  h5.commit(m.mesh_file());
  m.write_xdmf([&](int increment) { return m.running_file(increment); });
}

ResultsWriter::~ResultsWriter() = default;

void ResultsWriter::write_increment(const StaticSolver& solver, const IncrementReport& report,
                                    bool fields) {
  auto& m = *impl_;
  // One write per row, flushed: a killed run leaves at most an unterminated last line, which
  // readers and restarts drop.
  std::ostringstream row;
  row << std::setprecision(12) << report.increment << "," << report.time << ","
      << report.iterations;
  for (const auto& g : m.groups) {
    const Vec2 f = solver.reaction(g), u = solver.mean_displacement(g);
    row << "," << f(0) << "," << f(1) << "," << u(0) << "," << u(1);
  }
  row << "\n";
  m.csv.append(row.str());
  if (!fields) return;
  const std::filesystem::path path = m.increment_file(report.increment);
  H5MemoryFile h5;
  {
    const Handle top = make_group(h5.id(), "increments");
    const Handle increment_group = make_group(top.get(), increment_name(report.increment));
    const hid_t g = increment_group.get();
    write_attribute(g, "time", report.time);
    write_attribute(g, "newton_iterations", static_cast<double>(report.iterations));
    const auto& u = solver.displacement();
    std::vector<double> uv(u.data(), u.data() + u.size());
    write_matrix(g, "displacement", uv, m.n_nodes, 2);
    const auto& F = solver.deformation_gradients();
    const auto& P = solver.stresses();
    const auto& off = solver.point_offsets();
    const std::size_t np = F.size();
    std::vector<double> sig(3 * np), Fv(4 * np), Pv(4 * np), vol(np), j2(np);
    for (std::size_t p = 0; p < np; ++p) {
      const Mat2 s = cauchy_stress(F[p], P[p], solver.kinematics());
      sig[3 * p] = s(0, 0);
      sig[3 * p + 1] = s(1, 1);
      sig[3 * p + 2] = s(0, 1);
      for (int k = 0; k < 4; ++k) {
        Fv[4 * p + k] = F[p](k / 2, k % 2);
        Pv[4 * p + k] = P[p](k / 2, k % 2);
      }
      const auto inv = strain_invariants(F[p], solver.kinematics());
      vol[p] = inv.volumetric;
      j2[p] = inv.deviator_J2;
    }
    const Handle gauss_group = make_group(g, "gauss");
    const hid_t gg = gauss_group.get();
    write_matrix(gg, "cauchy_stress", sig, np, 3);
    write_matrix(gg, "deformation_gradient", Fv, np, 4);
    write_matrix(gg, "first_piola_kirchhoff", Pv, np, 4);
    write_matrix(gg, "strain_volumetric", vol, np, 1);
    write_matrix(gg, "strain_deviator_J2", j2, np, 1);
    std::vector<std::pair<std::string, std::vector<double>>> scalar = {{"strain_volumetric", vol},
                                                                       {"strain_deviator_J2", j2}};
    for (const auto& f : solver.output_names()) {
      auto v = solver.output(f);
      write_matrix(gg, f, v, np, 1);
      scalar.push_back({f, std::move(v)});
    }
    // Cell averages for the XDMF view.
    const Handle cell_group = make_group(g, "cell");
    const hid_t gc = cell_group.get();
    std::vector<double> cs(3 * m.n_elements, 0.0);
    for (std::size_t e = 0; e < m.n_elements; ++e) {
      const double n = double(off[e + 1] - off[e]);
      for (std::size_t p = off[e]; p < off[e + 1]; ++p)
        for (int k = 0; k < 3; ++k) cs[3 * e + k] += sig[3 * p + k] / n;
    }
    write_matrix(gc, "cauchy_stress", cs, m.n_elements, 3);
    for (const auto& [fname, v] : scalar) {
      std::vector<double> c(m.n_elements, 0.0);
      for (std::size_t e = 0; e < m.n_elements; ++e) {
        const double n = double(off[e + 1] - off[e]);
        for (std::size_t p = off[e]; p < off[e + 1]; ++p) c[e] += v[p] / n;
      }
      write_matrix(gc, fname, c, m.n_elements, 1);
    }
  }
  h5.commit(path);
  m.written.push_back({report.increment, report.time});
  m.write_xdmf([&](int increment) { return m.running_file(increment); });
}

void ResultsWriter::finish() {
  auto& m = *impl_;
  if (m.finished) return;
  m.finished = true;
  m.csv.close();  // fsync'ed, checked
  // One results.h5 with every increment, then the XDMF pointing to it, then the increment
  // files go: at every moment the XDMF on disk references complete files.
  H5MemoryFile file;
  const hid_t h5 = file.id();
  auto copy = [&](const std::filesystem::path& from, const std::string& object) {
    const Handle source(open_quietly(from), H5Fclose);
    if (!source.valid()) throw Error(from.string() + ": not a readable HDF5 file");
    const herr_t status =
        H5Ocopy(source.get(), object.c_str(), h5, object.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    if (status < 0) throw Error("HDF5: cannot copy " + object + " from " + from.string());
  };
  // What the file is, for readers (fem-plot-map checks both).
  write_attribute(h5, "format", std::string(kResultsFormat));
  write_attribute(h5, "version", static_cast<double>(kResultsVersion));
  copy(m.mesh_file(), "/mesh");
  copy(m.mesh_file(), "/gauss");
  make_group(h5, "increments");
  for (const auto& [increment, time] : m.written)
    copy(m.increment_file(increment), "/increments/" + increment_name(increment));
  file.commit(m.folder / "results.h5");
  m.write_xdmf([](int) { return std::string("results.h5"); });
  std::filesystem::remove_all(m.increments_folder());
}

}  // namespace femdem::fem
