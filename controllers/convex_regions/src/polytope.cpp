#include "recede/regions/polytope.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>

#include <recede/config.hpp>
#include <recede/error.hpp>

namespace recede::regions {

bool Polytope::contains(const Eigen::VectorXd& q, double tol_rad) const {
  if (q.size() != a.cols()) return false;
  for (int i = 0; i < a.rows(); ++i)
    if (a.row(i).dot(q) > b(i) + tol_rad) return false;
  return true;
}

double Polytope::depth(const Eigen::VectorXd& q) const {
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < a.rows(); ++i) d = std::min(d, b(i) - a.row(i).dot(q));
  return d;
}

void Polytope::add_face(const Eigen::VectorXd& a_row, double b_value) {
  const double norm = a_row.norm();
  if (!(norm > 0) || !std::isfinite(norm) || !std::isfinite(b_value))
    throw std::invalid_argument("Polytope::add_face: zero or non-finite face");
  const int f = faces();
  const int n = a_row.size();
  if (f == 0) a.resize(0, n);
  a.conservativeResize(f + 1, n);
  b.conservativeResize(f + 1);
  a.row(f) = a_row.transpose() / norm;
  b(f) = b_value / norm;
}

Polytope box_polytope(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                      std::string name) {
  Polytope p;
  p.name = std::move(name);
  const int n = static_cast<int>(lower.size());
  p.a = Eigen::MatrixXd::Zero(2 * n, n);
  p.b.resize(2 * n);
  for (int j = 0; j < n; ++j) {
    p.a(2 * j, j) = 1.0;
    p.b(2 * j) = upper(j);
    p.a(2 * j + 1, j) = -1.0;
    p.b(2 * j + 1) = -lower(j);
  }
  p.seed = 0.5 * (lower + upper);
  return p;
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string row(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v(i));
  return s + "]";
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

void save_regions(const std::filesystem::path& file, const RegionSet& set) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::ofstream os(file);
  if (!os) throw std::runtime_error("cannot write the region file '" + file.string() + "'");
  os << "# convex regions {q | a q <= b} of joint space [rad]; rows of a are unit-norm\n";
  os << "schema: 1\n";
  os << "scene: " << quoted(set.scene) << "\n";
  os << "margin_rad: " << num(set.margin_rad) << "\n";
  os << "joint_names: [";
  for (std::size_t i = 0; i < set.joint_names.size(); ++i)
    os << (i ? ", " : "") << quoted(set.joint_names[i]);
  os << "]\n";
  os << "regions:\n";
  for (const Polytope& p : set.regions) {
    os << "  - name: " << quoted(p.name) << "\n";
    os << "    seed: " << row(p.seed) << "\n";
    os << "    collision_fraction_bound: " << num(p.collision_fraction_bound) << "\n";
    os << "    confidence: " << num(p.confidence) << "\n";
    os << "    samples_checked: " << p.samples_checked << "\n";
    os << "    a:\n";
    for (int i = 0; i < p.faces(); ++i) os << "      - " << row(p.a.row(i).transpose()) << "\n";
    os << "    b: " << row(p.b) << "\n";
  }
  if (!os) throw std::runtime_error("cannot write the region file '" + file.string() + "'");
}

namespace {

Eigen::VectorXd read_vector(const ConfigNode& n, int expected, const std::string& what) {
  if (!n.is_sequence()) n.fail(what + " must be a list of numbers");
  const std::vector<double> v = n.as_double_vector();
  if (expected >= 0 && static_cast<int>(v.size()) != expected)
    n.fail(what + " has " + std::to_string(v.size()) + " values, expected " +
           std::to_string(expected));
  Eigen::VectorXd out(static_cast<int>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out(static_cast<int>(i)) = v[i];
  return out;
}

}  // namespace

RegionSet load_regions(const std::filesystem::path& file, int expected_dof) {
  if (!std::filesystem::exists(file))
    throw ConfigError("region file '" + file.string() + "' does not exist", SourceMark{file, 0, 0});
  const ConfigNode root = load_yaml_file(file);
  if (!root.is_map()) root.fail("a region file must be a map with 'regions'");
  root.require_keys_in({"schema", "scene", "margin_rad", "joint_names", "regions"},
                       "the region file");
  RegionSet set;
  if (const ConfigNode* s = root.find("schema"))
    if (s->as_int() != 1) s->fail("unsupported region file schema " + s->scalar());
  if (const ConfigNode* s = root.find("scene"); s != nullptr && !s->is_null())
    set.scene = s->scalar();
  if (const ConfigNode* s = root.find("margin_rad")) set.margin_rad = s->as_double();
  if (const ConfigNode* s = root.find("joint_names"); s != nullptr && !s->is_null())
    set.joint_names = s->as_string_vector();
  const ConfigNode* regions = root.find("regions");
  if (regions == nullptr || regions->is_null() || !regions->is_sequence() || regions->size() == 0)
    (regions != nullptr ? *regions : root)
        .fail("the region file '" + file.string() + "' has no regions");
  int dim = expected_dof > 0 ? expected_dof : -1;
  if (!set.joint_names.empty()) {
    const int jn = static_cast<int>(set.joint_names.size());
    if (dim > 0 && jn != dim)
      root.at("joint_names")
          .fail("the regions are for " + std::to_string(jn) + " joints but the robot has " +
                std::to_string(dim));
    dim = jn;
  }
  std::set<std::string> names;
  for (const ConfigNode& r : regions->elements()) {
    if (!r.is_map()) r.fail("a region must be a map with name, seed, a and b");
    r.require_keys_in(
        {"name", "seed", "a", "b", "collision_fraction_bound", "confidence", "samples_checked"},
        "a region");
    Polytope p;
    p.name = r.at("name").scalar();
    if (!names.insert(p.name).second) r.at("name").fail("duplicate region name '" + p.name + "'");
    const ConfigNode& a = r.at("a");
    if (!a.is_sequence() || a.size() == 0) a.fail("region '" + p.name + "' has no faces");
    const ConfigNode& seed = r.at("seed");
    p.seed = read_vector(seed, dim, "seed of region '" + p.name + "'");
    if (dim < 0) dim = static_cast<int>(p.seed.size());
    if (expected_dof > 0 && dim != expected_dof)
      seed.fail("region '" + p.name + "' has dimension " + std::to_string(dim) +
                " but the robot has " + std::to_string(expected_dof) + " joints");
    p.a.resize(static_cast<int>(a.size()), dim);
    int i = 0;
    for (const ConfigNode& e : a.elements()) {
      const Eigen::VectorXd v = read_vector(e, dim, "a face of region '" + p.name + "'");
      if (!(v.norm() > 0)) e.fail("a face of region '" + p.name + "' is zero");
      p.a.row(i++) = v.transpose() / v.norm();
    }
    const ConfigNode& b = r.at("b");
    Eigen::VectorXd bv = read_vector(b, p.faces(), "b of region '" + p.name + "'");
    // rows were normalised on reading: scale b the same way (files from save_regions are unit)
    i = 0;
    for (const ConfigNode& e : a.elements()) {
      const Eigen::VectorXd v = read_vector(e, dim, "a face");
      bv(i) /= v.norm();
      ++i;
    }
    p.b = bv;
    if (const ConfigNode* x = r.find("collision_fraction_bound"))
      p.collision_fraction_bound = x->as_double();
    if (const ConfigNode* x = r.find("confidence")) p.confidence = x->as_double();
    if (const ConfigNode* x = r.find("samples_checked"))
      p.samples_checked = static_cast<int>(x->as_int());
    if (!p.contains(p.seed, 1e-6)) seed.fail("the seed of region '" + p.name + "' is outside it");
    set.regions.push_back(std::move(p));
  }
  return set;
}

}  // namespace recede::regions
