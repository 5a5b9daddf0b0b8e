// rev-paraview: REV grains and contacts as an XDMF 3 + HDF5 time series that ParaView opens
// directly (File > Open > OUT/rev.xdmf, Xdmf3ReaderS). Frames come from REV state files
// (dem-pack, dem-run --out, `femdem run`'s rev.h5), or from a biaxial run of the first REV with
// a snapshot every --every of axial strain. Layout: docs/formats.md "REV time series".
#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "output_guard.hpp"
#include "femdem/dem/atomic_file.hpp"
#include "femdem/dem/error.hpp"
#include "femdem/dem/load_path.hpp"
#include "femdem/dem/rev.hpp"
#include "femdem/dem/rev_io.hpp"

namespace {

using femdem::dem::DemError;
using femdem::dem::RevState;

// One frame: grains as points with a radius, contacts as 2-point lines between the centre of
// the first grain and the (minimum-image) centre of the second, so that a contact across the
// periodic boundary is drawn as a short line sticking out of the cell, not across it.
struct Frame {
  double time = 0.0, axial_strain = 0.0;
  std::vector<double> points, radius;  // points: N x 3 (z = 0 for ParaView)
  std::vector<double> contact_points;  // 2C x 3
  std::vector<double> normal_force;    // C, elastic part, compression positive, REV units
  std::vector<int> cemented;           // C, 1 for an intact cement bond
  std::vector<int> grains;             // C x 2: the pair (first, second)
  std::vector<double> cell;            // 4 x 3: the cell's corners (0, h1, h1 + h2, h2)
};

double minimum_image(double d) {
  return d - std::round(d);
}

Frame make_frame(const RevState& s) {
  Frame f;
  f.time = s.time;
  const Eigen::Matrix2d F = femdem::dem::deformation_gradient(s);
  f.axial_strain = 1.0 - F(0, 0);
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d x = s.h * Eigen::Vector2d(s.sx[i], s.sy[i]);
    f.points.insert(f.points.end(), {x.x(), x.y(), 0.0});
    f.radius.push_back(s.radius[i]);
  }
  const auto& m = s.material;
  for (std::size_t k = 0; k < s.pair_first.size(); ++k) {
    if (!(s.pair_flags[k] & femdem::dem::kTouching)) continue;
    const std::uint32_t i = s.pair_first[k], j = s.pair_second[k];
    const Eigen::Vector2d l =
        s.h * Eigen::Vector2d(minimum_image(s.sx[j] - s.sx[i]), minimum_image(s.sy[j] - s.sy[i]));
    const Eigen::Vector2d xi = s.h * Eigen::Vector2d(s.sx[i], s.sy[i]);
    const bool cemented = (s.pair_flags[k] & femdem::dem::kCemented) != 0;
    const double overlap = s.radius[i] + s.radius[j] - l.norm();
    f.contact_points.insert(f.contact_points.end(),
                            {xi.x(), xi.y(), 0.0, xi.x() + l.x(), xi.y() + l.y(), 0.0});
    f.normal_force.push_back(m.normal_stiffness * overlap - (cemented ? m.cohesion_force : 0.0));
    f.cemented.push_back(cemented ? 1 : 0);
    f.grains.insert(f.grains.end(), {static_cast<int>(i), static_cast<int>(j)});
  }
  const Eigen::Vector2d a = s.h.col(0), b = s.h.col(1);
  f.cell = {0, 0, 0, a.x(), a.y(), 0, a.x() + b.x(), a.y() + b.y(), 0, b.x(), b.y(), 0};
  return f;
}

// An HDF5 file built in memory (HDF5's core driver) and put on disk whole by
// dem::write_file_atomically: HDF5 never writes to the disk itself (a failed close on a full disk
// makes HDF5 1.10 crash at exit), and every disk write is checked.
class H5File {
 public:
  explicit H5File(const std::string& path) : path_(path) {
    const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
    if (access >= 0 && H5Pset_fapl_core(access, 1 << 20, 0) >= 0)
      id_ = H5Fcreate(("rev-paraview-" + std::to_string(::getpid()) + ".h5").c_str(), H5F_ACC_TRUNC,
                      H5P_DEFAULT, access);
    if (access >= 0) H5Pclose(access);
    if (id_ < 0) throw DemError(path + ": cannot create an in-memory HDF5 file");
  }
  ~H5File() {
    if (id_ >= 0) H5Fclose(id_);
  }
  // Writes the complete file as `path` ("PATH: cannot write: CAUSE" on a full disk).
  void commit() {
    std::string image;
    if (H5Fflush(id_, H5F_SCOPE_GLOBAL) >= 0) {
      const ssize_t size = H5Fget_file_image(id_, nullptr, 0);
      image.resize(size > 0 ? static_cast<std::size_t>(size) : 0);
      if (size <= 0 || H5Fget_file_image(id_, image.data(), image.size()) != size) image.clear();
    }
    if (image.empty()) throw DemError(path_ + ": cannot build the HDF5 file in memory");
    femdem::dem::write_file_atomically(path_, image);
  }
  hid_t group(const std::string& name) {
    const hid_t g = H5Gcreate2(id_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) throw DemError(path_ + ": cannot create group " + name);
    return g;
  }
  template <class T>
  void write(hid_t where, const std::string& name, const std::vector<T>& data, hsize_t rows,
             hsize_t cols) {
    const hsize_t dims[2] = {rows, cols};
    const hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
    const hid_t type = std::is_same_v<T, int> ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE;
    const hid_t file_type = std::is_same_v<T, int> ? H5T_STD_I32LE : H5T_IEEE_F64LE;
    const hid_t set =
        H5Dcreate2(where, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (set < 0 ||
        (rows > 0 && H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0))
      throw DemError(path_ + ": cannot write " + name);
    H5Dclose(set);
    H5Sclose(space);
  }
  void attribute(hid_t where, const std::string& name, double value) {
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a =
        H5Acreate2(where, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &value);
    H5Aclose(a);
    H5Sclose(space);
  }

 private:
  std::string path_;
  hid_t id_ = -1;
};

std::string frame_group(std::size_t k) {
  std::ostringstream s;
  s << "/frames/" << std::setw(6) << std::setfill('0') << k;
  return s.str();
}

std::string data_item(const std::string& h5, const std::string& path, std::size_t rows, int cols,
                      bool integer) {
  std::ostringstream s;
  s << "<DataItem Dimensions=\"" << rows << (cols > 1 ? " " + std::to_string(cols) : "")
    << "\" NumberType=\"" << (integer ? "Int" : "Float") << "\" Precision=\"" << (integer ? 4 : 8)
    << "\" Format=\"HDF\">" << h5 << ":" << path << "</DataItem>";
  return s.str();
}

// Writes OUT/rev.h5, then OUT/rev.xdmf, each whole and checked (write_file_atomically).
void write_series(const std::filesystem::path& out, const std::vector<Frame>& frames) {
  std::filesystem::create_directories(out);
  const std::string h5_name = "rev.h5";
  {
    H5File h5((out / h5_name).string());
    H5Gclose(h5.group("/frames"));
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const Frame& f = frames[k];
      const hid_t g = h5.group(frame_group(k));
      h5.attribute(g, "time", f.time);
      h5.attribute(g, "axial_strain", f.axial_strain);
      const std::size_t n = f.radius.size(), c = f.normal_force.size();
      h5.write(g, "points", f.points, n, 3);
      h5.write(g, "radius", f.radius, n, 1);
      std::vector<int> lines(2 * c);
      for (std::size_t i = 0; i < 2 * c; ++i) lines[i] = static_cast<int>(i);
      h5.write(g, "contact_points", f.contact_points, 2 * c, 3);
      h5.write(g, "contact_lines", lines, c, 2);
      h5.write(g, "normal_force", f.normal_force, c, 1);
      h5.write(g, "cemented", f.cemented, c, 1);
      h5.write(g, "contact_grains", f.grains, c, 2);
      h5.write(g, "cell_points", f.cell, 4, 3);
      h5.write(g, "cell_polygon", std::vector<int>{0, 1, 2, 3}, 1, 4);
      H5Gclose(g);
    }
    h5.commit();
  }
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  // Three temporal collections (ParaView shows them as blocks): grains, contacts, cell outline.
  for (const char* block : {"grains", "contacts", "cell"}) {
    x << "  <Grid Name=\"" << block << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const Frame& f = frames[k];
      const std::string g = frame_group(k);
      const std::size_t n = f.radius.size(), c = f.normal_force.size();
      x << "   <Grid Name=\"" << block << " " << k << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << std::setprecision(12) << f.time << "\"/>\n";
      const std::string block_name = block;
      if (block_name == "grains") {
        x << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
          << "\" NodesPerElement=\"1\"/>\n"
          << "    <Geometry GeometryType=\"XYZ\">\n     "
          << data_item(h5_name, g + "/points", n, 3, false) << "\n    </Geometry>\n"
          << "    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n     "
          << data_item(h5_name, g + "/radius", n, 1, false) << "\n    </Attribute>\n";
      } else if (block_name == "contacts") {
        x << "    <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << c
          << "\" NodesPerElement=\"2\">\n     "
          << data_item(h5_name, g + "/contact_lines", c, 2, true) << "\n    </Topology>\n"
          << "    <Geometry GeometryType=\"XYZ\">\n     "
          << data_item(h5_name, g + "/contact_points", 2 * c, 3, false) << "\n    </Geometry>\n"
          << "    <Attribute Name=\"normal_force\" AttributeType=\"Scalar\" Center=\"Cell\">\n     "
          << data_item(h5_name, g + "/normal_force", c, 1, false) << "\n    </Attribute>\n"
          << "    <Attribute Name=\"cemented\" AttributeType=\"Scalar\" Center=\"Cell\">\n     "
          << data_item(h5_name, g + "/cemented", c, 1, true) << "\n    </Attribute>\n";
      } else {
        x << "    <Topology TopologyType=\"Polygon\" NumberOfElements=\"1\" "
             "NodesPerElement=\"4\">\n     "
          << data_item(h5_name, g + "/cell_polygon", 1, 4, true) << "\n    </Topology>\n"
          << "    <Geometry GeometryType=\"XYZ\">\n     "
          << data_item(h5_name, g + "/cell_points", 4, 3, false) << "\n    </Geometry>\n";
      }
      x << "   </Grid>\n";
    }
    x << "  </Grid>\n";
  }
  x << " </Domain>\n</Xdmf>\n";
  femdem::dem::write_file_atomically((out / "rev.xdmf").string(), x.str());
}

}  // namespace

int main(int argc, char** argv) {
  femdem::cli::Arguments args(
      "rev-paraview",
      "REV grains and contacts as an XDMF + HDF5 time series for ParaView: OUT/rev.xdmf and\n"
      "OUT/rev.h5 (blocks grains: points with radius; contacts: lines with normal_force and\n"
      "cemented; cell: the periodic cell outline). Frames: the REV files given with --rev (in\n"
      "order; time = the REV's time), or, with --strain, a biaxial run of the first one with a\n"
      "frame every --every of axial strain (REV units, docs/formats.md).\n"
      "A folder holding rev.xdmf / rev.h5 is kept unless --overwrite is given; it is locked\n"
      "(OUT/.lock) while the run lasts.");
  args.option("--rev", "rev.h5[,rev2.h5,...]", "REV state file(s), comma-separated (required)");
  args.option("--out", "folder", "output folder", "rev-paraview");
  args.option("--strain", "x", "run the biaxial path of the first REV to this axial strain");
  args.option("--every", "x", "axial strain between frames of the run", "0.005");
  args.option("--inertial-number", "I", "loading rate of the run", "1e-3");
  args.flag("--overwrite", "replace the rev.xdmf / rev.h5 of an earlier run in --out");
  args.logging_options();
  args.parse(argc, argv);
  femdem::cli::Progress progress("rev-paraview", args.log_level());
  try {
    const std::string out = args.get("--out");
    const std::vector<std::string> results = {"rev.xdmf", "rev.h5"};
    const bool created =
        femdem::cli::check_output_folder(out, results, args.has_flag("--overwrite"));
    const femdem::cli::OutputLock lock = femdem::cli::lock_folder(out, created);
    femdem::cli::check_output_folder(out, results, args.has_flag("--overwrite"));
    std::vector<std::string> files;
    std::stringstream list(args.required("--rev"));
    for (std::string item; std::getline(list, item, ',');)
      if (!item.empty()) files.push_back(item);
    if (files.empty()) args.usage_error("--rev needs at least one file");
    std::vector<Frame> frames;
    if (args.has("--strain")) {
      const double strain = args.number("--strain"), every = args.number("--every"),
                   rate = args.number("--inertial-number");
      if (!(strain > 0 && strain < 1)) args.usage_error("--strain must be in (0, 1)");
      if (!(every > 0)) args.usage_error("--every must be positive");
      if (!(rate > 0 && rate <= 0.1)) args.usage_error("--inertial-number must be in (0, 0.1]");
      femdem::dem::Rev rev(femdem::dem::load_rev(files[0]));
      femdem::dem::PathOptions options;
      options.rate = rate;
      options.final_strain = strain;
      options.output_every = every;
      progress.set_total(strain, "strain");
      femdem::dem::run_path(rev, femdem::dem::PathKind::kBiaxial, options,
                            [&](const femdem::dem::Rev& r) {
                              frames.push_back(make_frame(r.state()));
                              progress.set_done(frames.back().axial_strain);
                            });
    } else {
      for (const auto& file : files) frames.push_back(make_frame(femdem::dem::load_rev(file)));
      // ParaView needs increasing times; REV files from separate runs may restart the clock.
      bool increasing = true;
      for (std::size_t k = 1; k < frames.size(); ++k)
        increasing = increasing && frames[k].time > frames[k - 1].time;
      if (!increasing) {
        progress.warn("REV times do not increase along the list: frame k gets time k");
        for (std::size_t k = 0; k < frames.size(); ++k) frames[k].time = static_cast<double>(k);
      }
    }
    write_series(args.get("--out"), frames);
    progress.finish();
    std::printf("frames=%zu\ngrains=%zu\ncontacts_last=%zu\n", frames.size(),
                frames.back().radius.size(), frames.back().normal_force.size());
  } catch (const std::exception& e) {
    progress.finish();
    std::cerr << "rev-paraview: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
