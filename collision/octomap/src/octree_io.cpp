// The only OctoMap reading/writing code in recede. Loading validates the whole node stream
// before OctoMap sees it, then hands OctoMap a canonical header plus the validated bytes.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include <octomap/OcTree.h>

#include <recede/collision/ply.hpp>
#include <recede/error.hpp>
#include <recede/octomap/octree_io.hpp>

namespace recede::collision {

namespace fs = std::filesystem;

namespace {

constexpr const char* kBinaryHeader = "# Octomap OcTree binary file";
constexpr const char* kFullHeader = "# Octomap OcTree file";
constexpr unsigned kTreeDepth = 16;  // octomap::OcTree's fixed depth
constexpr double kMaxRayCells = 1e9;  // octree_from_point_cloud's work ceiling

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw ConfigError(what, {file.string(), 0, 0});
}

std::string read_all(const fs::path& file, const char* kind) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) fail(file, std::string(kind) + " file does not exist");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, std::string("cannot open ") + kind + " file");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

struct Header {
  bool binary = false;
  std::string id;
  long long size = -1;
  double res = 0.0;
  std::size_t data_offset = 0;
};

// Mirrors octomap::AbstractOcTree::readHeader (tokens id/size/res, '#' comments, "data" ends the
// header), but strict: unknown keys, missing fields and bad values are errors.
Header parse_header(const std::string& text, const fs::path& file) {
  Header h;
  const std::size_t eol = text.find('\n');
  const std::string first = text.substr(0, eol);
  if (first.rfind(kBinaryHeader, 0) == 0) {
    h.binary = true;
  } else if (first.rfind(kFullHeader, 0) == 0) {
    h.binary = false;
  } else {
    fail(file, "not an OctoMap file: the first line must be '" + std::string(kBinaryHeader) +
                   "' (.bt) or '" + kFullHeader + "' (.ot)");
  }
  if (eol == std::string::npos) fail(file, "OctoMap header ends after its first line");
  std::size_t pos = eol + 1;
  bool have_data = false;
  while (pos < text.size() && !have_data) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::istringstream line(text.substr(pos, end - pos));
    pos = end + 1;
    std::string key;
    if (!(line >> key) || key[0] == '#') continue;
    if (key == "data") {
      have_data = true;
    } else if (key == "id") {
      line >> h.id;
    } else if (key == "size") {
      if (!(line >> h.size) || h.size < 0) fail(file, "OctoMap header: 'size' is not a count");
    } else if (key == "res") {
      if (!(line >> h.res)) fail(file, "OctoMap header: 'res' is not a number");
    } else {
      fail(file, "OctoMap header: unknown key '" + key + "'");
    }
  }
  if (!have_data) fail(file, "OctoMap header has no 'data' line (truncated file?)");
  if (h.id != "OcTree")
    fail(file, "OctoMap tree type '" + h.id + "' is not supported (only 'OcTree')");
  if (h.size < 0) fail(file, "OctoMap header has no 'size'");
  if (!std::isfinite(h.res) || h.res < 1e-4 || h.res > 100.0)
    fail(file, "OctoMap resolution 'res' must be in [1e-4, 100] m");
  h.data_offset = std::min(pos, text.size());
  return h;
}

// Walks the node stream as OctoMap's reader would (pre-order, children 0..7) and returns the
// number of nodes and the bytes used; rejects streams that end early or nest deeper than the tree.
std::pair<long long, std::size_t> check_nodes(const std::string& text, std::size_t offset,
                                              bool binary, const fs::path& file) {
  struct Item {
    unsigned depth;
  };
  std::vector<Item> stack{{0}};
  std::size_t pos = offset;
  long long nodes = 1;  // the root
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    std::vector<Item> children;
    if (binary) {
      if (pos + 2 > text.size())
        fail(file, "OctoMap binary data ends early at byte " + std::to_string(pos));
      const auto b0 = static_cast<unsigned char>(text[pos]);
      const auto b1 = static_cast<unsigned char>(text[pos + 1]);
      pos += 2;
      for (unsigned i = 0; i < 8; ++i) {
        const unsigned byte = i < 4 ? b0 : b1;
        const unsigned lo = (byte >> ((i % 4) * 2)) & 1u, hi = (byte >> ((i % 4) * 2 + 1)) & 1u;
        if (lo == 0 && hi == 0) continue;  // unknown: no child
        ++nodes;
        if (lo == 1 && hi == 1) {  // inner child: its own two bytes follow
          if (it.depth + 1 >= kTreeDepth)
            fail(file, "OctoMap binary data nests deeper than the tree depth (corrupt)");
          children.push_back({it.depth + 1});
        }
      }
    } else {
      if (pos + 5 > text.size())
        fail(file, "OctoMap data ends early at byte " + std::to_string(pos));
      float value;
      std::memcpy(&value, text.data() + pos, sizeof value);
      if (!std::isfinite(value))
        fail(file, "OctoMap node at byte " + std::to_string(pos) + " has a non-finite log-odds");
      const auto mask = static_cast<unsigned char>(text[pos + 4]);
      pos += 5;
      if (mask != 0 && it.depth >= kTreeDepth)
        fail(file, "OctoMap data nests deeper than the tree depth (corrupt)");
      for (unsigned i = 0; i < 8; ++i)
        if ((mask >> i) & 1u) {
          ++nodes;
          children.push_back({it.depth + 1});
        }
    }
    for (auto c = children.rbegin(); c != children.rend(); ++c) stack.push_back(*c);
  }
  return {nodes, pos - offset};
}

}  // namespace

std::shared_ptr<octomap::OcTree> load_octree(const fs::path& file) {
  const std::string text = read_all(file, "octree");
  const Header h = parse_header(text, file);
  std::string data;
  long long nodes = 0;
  if (h.size > 0) {
    const auto [n, used] = check_nodes(text, h.data_offset, h.binary, file);
    if (n != h.size)
      fail(file, "OctoMap header says " + std::to_string(h.size) + " nodes but the data has " +
                     std::to_string(n) + " (corrupt or truncated)");
    nodes = n;
    data = text.substr(h.data_offset, used);
  }
  std::ostringstream canonical;
  canonical.precision(17);
  canonical << (h.binary ? kBinaryHeader : kFullHeader) << "\nid OcTree\nsize " << h.size
            << "\nres " << h.res << "\ndata\n";
  std::istringstream in(canonical.str() + data, std::ios::binary);
  std::shared_ptr<octomap::OcTree> tree;
  try {
    if (h.binary) {
      tree = std::make_shared<octomap::OcTree>(h.res);
      if (!tree->readBinary(in)) fail(file, "OctoMap rejected the binary data");
    } else {
      std::unique_ptr<octomap::AbstractOcTree> t(octomap::AbstractOcTree::read(in));
      auto* oc = dynamic_cast<octomap::OcTree*>(t.get());
      if (oc == nullptr) fail(file, "OctoMap could not read the tree");
      t.release();
      tree.reset(oc);
    }
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    fail(file, std::string("OctoMap failed to read the tree: ") + e.what());
  }
  if (static_cast<long long>(tree->size()) != nodes)
    fail(file, "OctoMap read " + std::to_string(tree->size()) + " nodes, expected " +
                   std::to_string(nodes));
  tree->updateInnerOccupancy();
  return tree;
}

void save_octree(const octomap::OcTree& tree, const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext != ".bt" && ext != ".ot")
    throw ConfigError("octree file must end in .bt or .ot", {file.string(), 0, 0});
  std::error_code ec;
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  fs::create_directories(dir, ec);
  // A fresh private file beside the target, renamed over it: a symlink at `file` is replaced,
  // not followed, and readers never see a half-written tree.
  std::string name = ".";  // appended piecewise: GCC 12 warns (-Wrestrict) on "." + string
  name += file.stem().string();
  name += ".XXXXXX";
  name += ext;
  std::string tmp = (dir / name).string();
  const int fd = mkstemps(tmp.data(), static_cast<int>(ext.size()));
  if (fd < 0) throw ConfigError("cannot write octree file", {file.string(), 0, 0});
  close(fd);
  std::ofstream out(tmp, std::ios::binary);
  const bool ok = out && (ext == ".bt" ? static_cast<bool>(tree.writeBinaryConst(out))
                                       : static_cast<bool>(tree.write(out)));
  out.close();
  if (!ok || !out) {
    fs::remove(tmp, ec);
    throw ConfigError("writing the octree failed", {file.string(), 0, 0});
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw ConfigError("cannot write octree file", {file.string(), 0, 0});
  }
}

fs::path make_private_dir(const std::string& prefix) {
  std::string tmpl = (fs::temp_directory_path() / (prefix + "XXXXXX")).string();
  if (mkdtemp(tmpl.data()) == nullptr)
    throw ConfigError("cannot create a private temporary folder", {tmpl, 0, 0});
  return tmpl;  // mode 0700
}

// ---------------------------------------------------------------------------------------------
// Point clouds.

namespace {

std::vector<Eigen::Vector3d> read_xyz(const std::string& text, const fs::path& file) {
  std::vector<Eigen::Vector3d> points;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream l(line);
    double x, y, z;
    if (!(l >> x >> y >> z))
      throw ConfigError("expected 'x y z' (three numbers)", {file.string(), line_no, 0});
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      throw ConfigError("point is not finite", {file.string(), line_no, 0});
    points.emplace_back(x, y, z);
  }
  return points;
}

}  // namespace

std::vector<Eigen::Vector3d> read_point_cloud(const fs::path& file) {
  const std::string text = read_all(file, "point cloud");
  const std::string ext = file.extension().string();
  std::vector<Eigen::Vector3d> points;
  if (ext == ".ply" || ext == ".PLY")
    points = read_ply(text, file).vertices;
  else if (ext == ".xyz" || ext == ".txt" || ext == ".XYZ")
    points = read_xyz(text, file);
  else
    fail(file, "unknown point cloud format '" + ext + "' (.ply, .xyz, .txt)");
  if (points.empty()) fail(file, "point cloud is empty");
  return points;
}

void insert_point_cloud(octomap::OcTree& tree, const std::vector<Eigen::Vector3d>& points,
                        const PointCloudOctreeOptions& options) {
  const double resolution_m = tree.getResolution();  // the tree's, which options made
  if (points.empty()) throw std::invalid_argument("the point cloud is empty");
  if (!options.sensor_origin.allFinite())
    throw std::invalid_argument("sensor origin is not finite");
  // OctoMap addresses 2^16 cells per axis centred on the origin.
  const double reach = resolution_m * 32767.0;
  octomap::Pointcloud cloud;
  cloud.reserve(points.size());
  double ray_cells = 0.0;  // the ray casting's work: cells traversed, summed over the rays
  for (const auto& p : points) {
    if (!p.allFinite()) throw std::invalid_argument("a point is not finite");
    if (p.cwiseAbs().maxCoeff() >= reach || options.sensor_origin.cwiseAbs().maxCoeff() >= reach)
      throw std::invalid_argument("a point lies outside the octree's range (+-" +
                                  std::to_string(reach) + " m at this resolution)");
    double length = (p - options.sensor_origin).norm();
    if (options.max_range_m > 0) length = std::min(length, options.max_range_m);
    ray_cells += length / resolution_m + 1.0;
    cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                    static_cast<float>(p.z()));
  }
  if (ray_cells > kMaxRayCells) {
    std::ostringstream os;
    os << "ray casting this cloud would traverse " << ray_cells << " cells (points x ray length / "
       << "resolution_m); the ceiling is " << kMaxRayCells
       << ": use a coarser resolution_m, a max_range_m, or fewer points";
    throw std::invalid_argument(os.str());
  }
  const octomap::point3d origin(static_cast<float>(options.sensor_origin.x()),
                                static_cast<float>(options.sensor_origin.y()),
                                static_cast<float>(options.sensor_origin.z()));
  tree.insertPointCloud(cloud, origin, options.max_range_m > 0 ? options.max_range_m : -1.0,
                        /*lazy_eval=*/false, /*discretize=*/true);
  tree.updateInnerOccupancy();
}

std::shared_ptr<octomap::OcTree> octree_from_point_cloud(const std::vector<Eigen::Vector3d>& points,
                                                         const PointCloudOctreeOptions& options) {
  if (!(options.resolution_m > 0) || !std::isfinite(options.resolution_m))
    throw std::invalid_argument("resolution_m must be > 0");
  auto tree = std::make_shared<octomap::OcTree>(options.resolution_m);
  insert_point_cloud(*tree, points, options);
  return tree;
}

std::vector<OctreeLeaf> occupied_leaves(const octomap::OcTree& tree, double occupancy_threshold) {
  const double threshold_log_odds = octomap::logodds(occupancy_threshold);
  std::vector<OctreeLeaf> out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (static_cast<double>(it->getLogOdds()) < threshold_log_odds) continue;
    const octomap::point3d c = it.getCoordinate();
    out.push_back({Eigen::Vector3d(c.x(), c.y(), c.z()), it.getSize(), it->getOccupancy()});
  }
  return out;
}

}  // namespace recede::collision
