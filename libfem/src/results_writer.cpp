#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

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

void check(herr_t status, const std::string& what) {
  if (status < 0) throw Error("HDF5 error while writing " + what);
}

void write_matrix(hid_t loc, const std::string& name, const std::vector<double>& data, hsize_t rows,
                  hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
  const hid_t set = H5Dcreate2(loc, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0) throw Error("HDF5: cannot create dataset " + name);
  check(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), name);
  H5Dclose(set);
  H5Sclose(space);
}

void write_ints(hid_t loc, const std::string& name, const std::vector<long long>& data,
                hsize_t rows, hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
  const hid_t set =
      H5Dcreate2(loc, name.c_str(), H5T_NATIVE_LLONG, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0) throw Error("HDF5: cannot create dataset " + name);
  check(H5Dwrite(set, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), name);
  H5Dclose(set);
  H5Sclose(space);
}

void write_attribute(hid_t loc, const std::string& name, double value) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr =
      H5Acreate2(loc, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(attr, H5T_NATIVE_DOUBLE, &value), name);
  H5Aclose(attr);
  H5Sclose(space);
}

void write_attribute(hid_t loc, const std::string& name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(attr, type, value.c_str()), name);
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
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

}  // namespace

struct ResultsWriter::Impl {
  std::filesystem::path folder;
  std::vector<std::string> groups;
  hid_t h5 = -1;
  std::ofstream csv;
  std::vector<std::pair<int, double>> written;  // increment, time
  std::vector<std::string> cell_fields;
  std::size_t n_nodes = 0, n_elements = 0, nodes_per_element = 0;
  ElementType type = ElementType::Q8;
  bool single_type = true;
  bool finished = false;

  std::filesystem::path tmp(const std::string& name) const { return folder / (name + ".tmp"); }
};

ResultsWriter::ResultsWriter(const std::filesystem::path& folder, const StaticSolver& solver,
                             std::vector<std::string> history_groups)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.folder = folder;
  m.groups = std::move(history_groups);
  std::filesystem::create_directories(folder);
  const Mesh& mesh = solver.mesh();
  m.h5 = H5Fcreate(m.tmp("results.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (m.h5 < 0) throw Error("cannot create " + m.tmp("results.h5").string());
  m.csv.open(m.tmp("history.csv"));
  if (!m.csv) throw Error("cannot create " + m.tmp("history.csv").string());
  m.csv << "increment,time,newton_iterations";
  for (const auto& g : m.groups)
    m.csv << "," << g << "_fx," << g << "_fy," << g << "_ux," << g << "_uy";
  m.csv << "\n" << std::setprecision(12);

  // Mesh, once.
  m.n_nodes = mesh.nodes.size();
  m.n_elements = mesh.elements.size();
  m.type = mesh.elements.front().type;
  for (const auto& el : mesh.elements) m.single_type = m.single_type && el.type == m.type;
  m.nodes_per_element = node_count(m.type);
  const hid_t g = H5Gcreate2(m.h5, "mesh", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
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
  H5Gclose(g);
  // Gauss-point addressing: (element id, point index) and reference position.
  const hid_t gp = H5Gcreate2(m.h5, "gauss", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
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
  H5Gclose(gp);
  H5Gcreate2(m.h5, "increments", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
}

ResultsWriter::~ResultsWriter() {
  if (impl_->h5 >= 0) H5Fclose(impl_->h5);
}

void ResultsWriter::write_increment(const StaticSolver& solver, const IncrementReport& report,
                                    bool fields) {
  auto& m = *impl_;
  m.csv << report.increment << "," << report.time << "," << report.iterations;
  for (const auto& g : m.groups) {
    const Vec2 f = solver.reaction(g), u = solver.mean_displacement(g);
    m.csv << "," << f(0) << "," << f(1) << "," << u(0) << "," << u(1);
  }
  m.csv << "\n";
  m.csv.flush();
  if (!fields) return;

  std::ostringstream name;
  name << "increments/" << std::setw(6) << std::setfill('0') << report.increment;
  const hid_t g = H5Gcreate2(m.h5, name.str().c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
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
  const hid_t gg = H5Gcreate2(g, "gauss", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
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
  H5Gclose(gg);
  // Cell averages for the XDMF view.
  const hid_t gc = H5Gcreate2(g, "cell", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  std::vector<double> cs(3 * m.n_elements, 0.0);
  for (std::size_t e = 0; e < m.n_elements; ++e) {
    const double n = double(off[e + 1] - off[e]);
    for (std::size_t p = off[e]; p < off[e + 1]; ++p)
      for (int k = 0; k < 3; ++k) cs[3 * e + k] += sig[3 * p + k] / n;
  }
  write_matrix(gc, "cauchy_stress", cs, m.n_elements, 3);
  m.cell_fields = {"cauchy_stress"};
  for (const auto& [fname, v] : scalar) {
    std::vector<double> c(m.n_elements, 0.0);
    for (std::size_t e = 0; e < m.n_elements; ++e) {
      const double n = double(off[e + 1] - off[e]);
      for (std::size_t p = off[e]; p < off[e + 1]; ++p) c[e] += v[p] / n;
    }
    write_matrix(gc, fname, c, m.n_elements, 1);
    m.cell_fields.push_back(fname);
  }
  H5Gclose(gc);
  H5Gclose(g);
  H5Fflush(m.h5, H5F_SCOPE_GLOBAL);
  m.written.push_back({report.increment, report.time});
}

void ResultsWriter::finish() {
  auto& m = *impl_;
  if (m.finished) return;
  m.finished = true;
  H5Fclose(m.h5);
  m.h5 = -1;
  m.csv.close();
  {
    std::ofstream x(m.tmp("results.xdmf"));
    x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
    if (m.single_type) {
      x << "  <Grid Name=\"fem\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
      for (const auto& [inc, t] : m.written) {
        std::ostringstream grp;
        grp << "/increments/" << std::setw(6) << std::setfill('0') << inc;
        x << "   <Grid Name=\"increment " << inc << "\" GridType=\"Uniform\">\n"
          << "    <Time Value=\"" << std::setprecision(12) << t << "\"/>\n"
          << "    <Topology TopologyType=\"" << xdmf_topology(m.type) << "\" NumberOfElements=\""
          << m.n_elements << "\">\n     <DataItem Dimensions=\"" << m.n_elements << " "
          << m.nodes_per_element
          << "\" NumberType=\"Int\" Precision=\"8\" "
             "Format=\"HDF\">results.h5:/mesh/connectivity</DataItem>\n"
          << "    </Topology>\n    <Geometry GeometryType=\"XY\">\n     <DataItem Dimensions=\""
          << m.n_nodes
          << " 2\" NumberType=\"Float\" Precision=\"8\" "
             "Format=\"HDF\">results.h5:/mesh/nodes</DataItem>\n"
          << "    </Geometry>\n"
          << "    <Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">\n"
          << "     <DataItem Dimensions=\"" << m.n_nodes
          << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">results.h5:" << grp.str()
          << "/displacement</DataItem>\n    </Attribute>\n";
        for (const auto& f : m.cell_fields) {
          const bool vec = f == "cauchy_stress";
          x << "    <Attribute Name=\"" << f << (vec ? " (xx yy xy)" : "") << "\" AttributeType=\""
            << (vec ? "Vector" : "Scalar") << "\" Center=\"Cell\">\n     <DataItem Dimensions=\""
            << m.n_elements << (vec ? " 3" : "")
            << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">results.h5:" << grp.str()
            << "/cell/" << f << "</DataItem>\n    </Attribute>\n";
        }
        x << "   </Grid>\n";
      }
      x << "  </Grid>\n";
    }
    x << " </Domain>\n</Xdmf>\n";
  }
  for (const char* f : {"results.h5", "history.csv", "results.xdmf"}) {
    std::error_code ec;
    std::filesystem::rename(m.tmp(f), m.folder / f, ec);
    if (ec) throw Error("cannot rename " + m.tmp(f).string() + ": " + ec.message());
  }
}

}  // namespace femdem::fem
