#include "spheres_backend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include <recede/assert.hpp>
#include <recede/collision/mesh.hpp>
#include <recede/error.hpp>

#include "src/octree_boxes.hpp"
#include "src/sphere_kernel.hpp"

namespace recede::collision {

namespace {
using Vec = Eigen::Vector3d;

template <class T>
struct Arrays {
  std::vector<T> X_PJ, perm_sign, axis, sphere, sph, box, cyl, cap;  // sphere: link frames
  // Kernel copies in OWNER frames (sphere above stays in link frames for distance()).
  std::vector<T> ksphere, kbound, gbound, gaabb;
  std::vector<T> kcluster;  // 4 per cluster: bound of its spheres (owner frame), -1: no test
  std::vector<T> bvh_box;   // 6 per BVH node (kernel::ModelData::bvh_box)
};
}  // namespace

namespace {
enum class Isa { kPortable, kAvx2, kAvx512 };
// motion_valid: checks with fewer samples run 8-lane blocks only (see there).
constexpr long kWideMinSamples = 17;
// The float kernel of an ISA (data: the model's, or a copy with inflated radii).
void check_batch(Isa isa, const kernel::ModelData<float>& data, const double* const* qs, int count,
                 bool* out) {
  switch (isa) {
    case Isa::kAvx512:
      return kernel::check_batch_avx512(data, qs, count, out);
    case Isa::kAvx2:
      return kernel::check_batch_avx2(data, qs, count, out);
    case Isa::kPortable:
      break;
  }
  kernel::check_batch_generic(data, qs, count, out);
}
// One block of exactly lanes(isa) configurations with the any-lane exit (see kernel::).
unsigned check_block_any(Isa isa, const kernel::ModelData<float>& data, const double* const* qs,
                         unsigned* sure) {
  switch (isa) {
    case Isa::kAvx512:
      return kernel::check_block_any_avx512(data, qs, sure);
    case Isa::kAvx2:
      return kernel::check_block_any_avx2(data, qs, sure);
    case Isa::kPortable:
      break;
  }
  return kernel::check_block_any_generic(data, qs, sure);
}
}  // namespace

struct SpheresChecker::Model {
  RobotModel robot;
  int dof = 0;
  // Shared integer data.
  std::vector<int> dof_index, kind, sphere_begin, self_begin, self_pairs;
  std::vector<int> cluster_begin, cluster_sphere;  // see kernel::ModelData
  std::vector<int> owner, fk_parent, perm;         // see kernel::ModelData
  std::vector<int> group_begin, group, near_begin, near;
  std::vector<int> bvh_begin, bvh_node;  // see kernel::ModelData
  std::vector<int> pair_table, table_dof, table_offset;
  std::vector<double> table_grid;
  std::vector<std::uint8_t> table_cells;
  std::vector<int> sphere_link;                         // link of each global sphere
  std::vector<std::string> sphere_names;                // "link/k"
  std::vector<std::string> obstacle_names;              // scene order
  std::vector<int> sph_obs, box_obs, cyl_obs, cap_obs;  // primitive -> scene obstacle
  Arrays<double> d;
  Arrays<float> f;
  kernel::ModelData<double> md;
  kernel::ModelData<float> mf;
  Isa isa = Isa::kPortable;
  int lanes = kernel::kLanes;  // configurations per float block (kWideLanes with kAvx512)
  bool batched_motion = true;
  bool certify = true;        // interval certificates in motion_valid (no prismatic joint)
  std::vector<double> lever;  // per link: see the constructor (0 for non-moving links)
  // Per self pair: the moving frames whose joints change the pair's distance (bit f).
  std::vector<std::uint64_t> pair_frames;

  explicit Model(const RobotModel& r) : robot(r) {}

  void add_box(const Pose& X, const Eigen::Vector3d& half, int obstacle) {
    const auto& R = X.R;
    const std::initializer_list<double> v = {X.p.x(), X.p.y(), X.p.z(),  R(0, 0),  R(1, 0),
                                             R(2, 0), R(0, 1), R(1, 1),  R(2, 1),  R(0, 2),
                                             R(1, 2), R(2, 2), half.x(), half.y(), half.z()};
    for (double x : v) d.box.push_back(x), f.box.push_back(static_cast<float>(x));
    box_obs.push_back(obstacle);
  }

  template <class T>
  kernel::ModelData<T> view(const Arrays<T>& a, int num_links) const {
    kernel::ModelData<T> m;
    m.num_links = num_links;
    m.dof = dof;
    m.dof_index = dof_index.data();
    m.kind = kind.data();
    m.owner = owner.data();
    m.fk_parent = fk_parent.data();
    m.X_PJ = a.X_PJ.data();
    m.perm = perm.data();
    m.perm_sign = a.perm_sign.data();
    m.axis = a.axis.data();
    m.sphere_begin = sphere_begin.data();
    m.sphere = a.ksphere.data();
    m.bound = a.kbound.data();
    m.cluster_begin = cluster_begin.data();
    m.cluster_sphere = cluster_sphere.data();
    m.cluster_bound = a.kcluster.data();
    m.group_begin = group_begin.data();
    m.group = group.data();
    m.gbound = a.gbound.data();
    m.gaabb = a.gaabb.data();
    m.near_begin = near_begin.data();
    m.near = near.data();
    m.bvh_begin = bvh_begin.data();
    m.bvh_node = bvh_node.data();
    m.bvh_box = a.bvh_box.data();
    m.pair_table = pair_table.data();
    m.num_tables = static_cast<int>(table_offset.size());
    m.table_dof = table_dof.data();
    m.table_grid = table_grid.data();
    m.table_offset = table_offset.data();
    m.table_cells = table_cells.data();
    m.self_begin = self_begin.data();
    m.self_pairs = self_pairs.data();
    m.num_sph = static_cast<int>(sph_obs.size());
    m.sph = a.sph.data();
    m.num_box = static_cast<int>(box_obs.size());
    m.box = a.box.data();
    m.num_cyl = static_cast<int>(cyl_obs.size());
    m.cyl = a.cyl.data();
    m.num_cap = static_cast<int>(cap_obs.size());
    m.cap = a.cap.data();
    return m;
  }
};

namespace {

template <class T>
void push(std::vector<T>& v, std::initializer_list<double> xs) {
  for (double x : xs) v.push_back(static_cast<T>(x));
}

}  // namespace

// ------------------------------------------------------------------ mesh obstacles as boxes
namespace {
struct Aabb {
  Vec lo, hi;
};
using Polygon = std::vector<Vec>;

// Sutherland-Hodgman against one axis plane: keeps x[axis] <= c (below) or >= c. Intersection
// points get x[axis] = c exactly and stay inside their edge's bounds (no rounding outwards).
Polygon clip(const Polygon& p, int axis, double c, bool below) {
  Polygon out;
  const std::size_t n = p.size();
  auto inside = [&](const Vec& v) { return below ? v[axis] <= c : v[axis] >= c; };
  for (std::size_t i = 0; i < n; ++i) {
    const Vec& a = p[i];
    const Vec& b = p[(i + 1) % n];
    const bool ia = inside(a), ib = inside(b);
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double t = (c - a[axis]) / (b[axis] - a[axis]);
      Vec x = a + t * (b - a);
      for (int k = 0; k < 3; ++k)
        x[k] = std::clamp(x[k], std::min(a[k], b[k]), std::max(a[k], b[k]));
      x[axis] = c;
      out.push_back(x);
    }
  }
  return out;
}

Aabb bounds(const std::vector<Polygon>& polys) {
  Aabb b{Vec::Constant(std::numeric_limits<double>::infinity()),
         Vec::Constant(-std::numeric_limits<double>::infinity())};
  for (const Polygon& p : polys)
    for (const Vec& v : p) b.lo = b.lo.cwiseMin(v), b.hi = b.hi.cwiseMax(v);
  return b;
}

// Splits the pieces at x[axis] = c (those crossing it clipped into both halves).
void split(const std::vector<Polygon>& polys, int axis, double c, std::vector<Polygon>& lo,
           std::vector<Polygon>& hi) {
  for (const Polygon& p : polys) {
    double pmin = std::numeric_limits<double>::infinity(), pmax = -pmin;
    for (const Vec& v : p) pmin = std::min(pmin, v[axis]), pmax = std::max(pmax, v[axis]);
    if (pmax <= c) lo.push_back(p);
    if (pmin >= c) hi.push_back(p);
    if (pmin < c && pmax > c) {
      lo.push_back(clip(p, axis, c, true));
      hi.push_back(clip(p, axis, c, false));
    }
  }
}

// The surface pieces of one orientation group (normals within a few degrees; k = the normals'
// dominant axis), refined. A cell is the AABB of its pieces; it is a leaf when at most voxel_m
// long. Thicker than voxel_m along k: split along k (separates parallel faces, cuts slanted ones
// into slabs); thicker than slab_m: split along its longest other axis. At most slab_m thick: a
// leaf when the pieces' area projected along k covers >= kMeshFill of the cell's face (an
// axis-aligned rectangle: 0 thick, fully covered), else split along its longest other axis. Splits
// go through the piece vertex coordinate nearest the middle of the cell (a cut along existing edges
// keeps rectangles whole), the middle if none is in the middle half.
constexpr double kMeshFill = 0.9;
void subdivide(const std::vector<Polygon>& polys, int k, double voxel_m, double slab_m, int depth,
               std::vector<Aabb>& out) {
  if (polys.empty()) return;
  const Aabb b = bounds(polys);
  const Vec e = b.hi - b.lo;
  const int u = (k + 1) % 3, v = (k + 2) % 3;
  if (e.maxCoeff() <= voxel_m || depth >= 48) {
    out.push_back(b);
    return;
  }
  int axis = k;
  if (e[k] <= slab_m) {
    double area = 0;  // projected along k
    for (const Polygon& p : polys) {
      Vec a = Vec::Zero();
      for (std::size_t i = 0; i < p.size(); ++i) a += p[i].cross(p[(i + 1) % p.size()]);
      area += 0.5 * std::abs(a[k]);
    }
    if (area >= kMeshFill * e[u] * e[v]) {
      out.push_back(b);
      return;
    }
    axis = e[u] >= e[v] ? u : v;
  } else if (e[k] <= voxel_m) {  // a slanted piece at most voxel_m thick: cut it in-plane
    axis = e[u] >= e[v] ? u : v;
  }
  const double mid = 0.5 * (b.lo[axis] + b.hi[axis]);
  double c = mid, best = 0.25 * e[axis];
  for (const Polygon& p : polys)
    for (const Vec& x : p)
      if (std::abs(x[axis] - mid) < best) best = std::abs(x[axis] - mid), c = x[axis];
  std::vector<Polygon> lo, hi;
  split(polys, axis, c, lo, hi);
  subdivide(lo, k, voxel_m, slab_m, depth + 1, out);
  subdivide(hi, k, voxel_m, slab_m, depth + 1, out);
}

// Merges two boxes when their union is a box (the same extent on two axes, within 1e-5 m, and
// touching or overlapping on the third); sweeps along x, y, z until nothing changes. (The sort
// is exact, the test within kTol: b may precede a on the axis, so both overlap ends are tested.)
void merge_boxes(std::vector<Aabb>& boxes) {
  constexpr double kTol = 1e-5;  // (the union's AABB contains both: conservative anyway)
  for (bool changed = true; changed;) {
    changed = false;
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      std::sort(boxes.begin(), boxes.end(), [&](const Aabb& a, const Aabb& b) {
        return std::tie(a.lo[u], a.hi[u], a.lo[v], a.hi[v], a.lo[axis]) <
               std::tie(b.lo[u], b.hi[u], b.lo[v], b.hi[v], b.lo[axis]);
      });
      std::vector<Aabb> out;
      for (const Aabb& b : boxes) {
        if (!out.empty()) {
          Aabb& a = out.back();
          const bool same =
              std::abs(a.lo[u] - b.lo[u]) <= kTol && std::abs(a.hi[u] - b.hi[u]) <= kTol &&
              std::abs(a.lo[v] - b.lo[v]) <= kTol && std::abs(a.hi[v] - b.hi[v]) <= kTol;
          if (same && b.lo[axis] <= a.hi[axis] + kTol && a.lo[axis] <= b.hi[axis] + kTol) {
            a.lo = a.lo.cwiseMin(b.lo), a.hi = a.hi.cwiseMax(b.hi);  // the union's AABB
            changed = true;
            continue;
          }
        }
        out.push_back(b);
      }
      boxes.swap(out);
    }
  }
}
}  // namespace

std::vector<std::array<double, 6>> mesh_surface_boxes(
    const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<int, 3>>& triangles,
    double voxel_m, double slab_m) {
  if (!(voxel_m > 0) || !(slab_m >= 0))
    throw std::invalid_argument("mesh_surface_boxes: voxel_m must be > 0 and slab_m >= 0");
  // Triangles grouped by orientation (dominant normal axis and sign, the other two normal
  // components to 0.05), each group refined on its own: no cell mixes walls of different
  // orientations (so a thin slice across an open box is never a leaf).
  std::map<std::array<long long, 4>, std::vector<Polygon>> groups;
  for (const auto& t : triangles) {
    const Vec& a = vertices[static_cast<std::size_t>(t[0])];
    const Vec& b = vertices[static_cast<std::size_t>(t[1])];
    const Vec& c = vertices[static_cast<std::size_t>(t[2])];
    Vec n = (b - a).cross(c - a);
    std::array<long long, 4> key{0, 0, 0, 0};
    if (n.norm() > 0) {
      n.normalize();
      int k = 0;
      n.cwiseAbs().maxCoeff(&k);
      key = {k, n[k] > 0 ? 1 : -1, std::llround(n[(k + 1) % 3] * 20),
             std::llround(n[(k + 2) % 3] * 20)};
    }
    groups[key].push_back({a, b, c});
  }
  std::vector<Aabb> boxes;
  for (const auto& [key, polys] : groups)
    subdivide(polys, static_cast<int>(key[0]), voxel_m, slab_m, 0, boxes);
  merge_boxes(boxes);
  std::vector<std::array<double, 6>> out;
  out.reserve(boxes.size());
  for (const Aabb& b : boxes)
    out.push_back({b.lo.x() - kMeshBoxPad_m, b.lo.y() - kMeshBoxPad_m, b.lo.z() - kMeshBoxPad_m,
                   b.hi.x() + kMeshBoxPad_m, b.hi.y() + kMeshBoxPad_m, b.hi.z() + kMeshBoxPad_m});
  return out;
}

namespace {
double box_sd(const Vec& x, const double* b) {
  const Vec d = x - Vec(b[0], b[1], b[2]);
  const Vec q(std::abs(Vec(b[3], b[4], b[5]).dot(d)) - b[12],
              std::abs(Vec(b[6], b[7], b[8]).dot(d)) - b[13],
              std::abs(Vec(b[9], b[10], b[11]).dot(d)) - b[14]);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}
double cyl_sd(const Vec& x, const double* c) {
  const Vec d = x - Vec(c[0], c[1], c[2]), a(c[3], c[4], c[5]);
  const double t = a.dot(d);
  const double dr = (d - t * a).norm() - c[6], dz = std::abs(t) - c[7];
  return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
}
double cap_sd(const Vec& x, const double* c) {
  const Vec d = x - Vec(c[0], c[1], c[2]), a(c[3], c[4], c[5]);
  const double t = std::clamp(a.dot(d), -c[7], c[7]);
  return (d - t * a).norm() - c[6];
}
}  // namespace

namespace {
// Obstacle primitives by kind (0 box, 1 cylinder, 2 sphere, 3 capsule; kernel::ModelData::near).
constexpr int kStride[4] = {15, 8, 4, 8};
const std::vector<double>& prims(const Arrays<double>& d, int t) {
  return t == 0 ? d.box : t == 1 ? d.cyl : t == 2 ? d.sph : d.cap;
}
// A box (15 values) with u2 = +-e_z and u0, u1 horizontal, exactly (also after float rounding).
bool z_aligned(const double* b) {
  return b[5] == 0 && b[8] == 0 && b[9] == 0 && b[10] == 0 && std::abs(b[11]) == 1;
}
// Signed distance from x to primitive (kind t, data p) [m].
double prim_sd(int t, const double* p, const Vec& x) {
  if (t == 0) return box_sd(x, p);
  if (t == 1) return cyl_sd(x, p);
  if (t == 2) return (x - Vec(p[0], p[1], p[2])).norm() - p[3];
  return cap_sd(x, p);
}
// A centre for a small ball around spheres (c, r): the centroid, improved by Badoiu-Clarkson
// steps towards the farthest sphere surface. Any centre is valid (the caller takes the radius as
// the max of |x - c_k| + r_k); this one is a few per cent tighter than the centroid.
Vec ball_centre(const std::vector<Vec>& c, const std::vector<double>& r) {
  Vec x = Vec::Zero();
  for (const Vec& v : c) x += v;
  x /= static_cast<double>(std::max<std::size_t>(c.size(), 1));
  auto radius = [&](const Vec& y, std::size_t* far) {
    double best = -1;
    for (std::size_t k = 0; k < c.size(); ++k) {
      const double e = (c[k] - y).norm() + r[k];
      if (e > best) best = e, *far = k;
    }
    return best;
  };
  Vec best = x;
  std::size_t far = 0;
  double best_r = radius(x, &far);
  for (int it = 1; it < 2000 && c.size() > 1; ++it) {  // far: the farthest sphere from x
    const Vec d = c[far] - x;
    const double n = d.norm();
    const Vec target = n > 1e-12 ? Vec(c[far] + d / n * r[far]) : c[far];
    x += (target - x) / (it + 1.0);
    const double rx = radius(x, &far);
    if (rx < best_r) best_r = rx, best = x;
  }
  return best;
}

// A link's spheres split into runs of at most max_size for the kernel's middle level (a cluster
// bound gates its spheres): recursive halving at the median centre along the widest axis of the
// centres' box, so a run's spheres sit close together. Indices into spheres, in run order.
std::vector<std::vector<int>> cluster_runs(const std::vector<Sphere>& spheres, int max_size) {
  std::vector<std::vector<int>> out;
  std::vector<int> all(spheres.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  if (all.empty()) return out;
  auto split = [&](auto&& self, std::vector<int> idx) -> void {
    if (static_cast<int>(idx.size()) <= max_size) {
      out.push_back(std::move(idx));
      return;
    }
    Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int k : idx) {
      lo = lo.cwiseMin(spheres[static_cast<std::size_t>(k)].center_L);
      hi = hi.cwiseMax(spheres[static_cast<std::size_t>(k)].center_L);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    // Stable, so equal coordinates keep the model's order (deterministic runs).
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
      return spheres[static_cast<std::size_t>(a)].center_L[axis] <
             spheres[static_cast<std::size_t>(b)].center_L[axis];
    });
    const auto mid = idx.begin() + static_cast<std::ptrdiff_t>(idx.size() / 2);
    self(self, std::vector<int>(idx.begin(), mid));
    self(self, std::vector<int>(mid, idx.end()));
  };
  split(split, std::move(all));
  return out;
}

// World AABB of a primitive, lo/hi grown.
void prim_aabb(int t, const double* p, Vec& lo, Vec& hi) {
  const Vec c(p[0], p[1], p[2]);
  Vec e;
  if (t == 0) {
    e = Vec::Zero();
    for (int a = 0; a < 3; ++a)
      e += Vec(p[3 + 3 * a], p[4 + 3 * a], p[5 + 3 * a]).cwiseAbs() * p[12 + a];
  } else if (t == 2) {
    e = Vec::Constant(p[3]);
  } else {  // cylinder / capsule along a: |a_i| h + r bounds both
    e = Vec(p[3], p[4], p[5]).cwiseAbs() * p[7] + Vec::Constant(p[6]);
  }
  lo = lo.cwiseMin(c - e), hi = hi.cwiseMax(c + e);
}

// Near lists at least this long get a BVH (kernel::ModelData::bvh_begin): below it, the list's
// own gate tests are cheaper than a walk.
constexpr std::size_t kBvhMinObstacles = 16;
constexpr int kBvhLeafSize = 4;

// A BVH over items (their AABBs), leaves of at most kBvhLeafSize: median splits along the
// longest axis of the items' centres. Appends nodes in depth-first order (skip = the absolute
// index of the node after the subtree; leaves: item positions in `order`, offset by base).
struct BvhBuild {
  std::vector<Vec> lo, hi;  // per item
  std::vector<int> order;   // items in leaf order
  std::vector<int> node;    // 3 per node
  std::vector<double> box;  // 6 per node
  int base = 0;             // index of order[0] in the near array
  int first_node = 0;       // index of node[0] in the model's node array
  void build(std::vector<int>& items, std::size_t b, std::size_t e) {
    const std::size_t k = node.size() / 3;
    node.insert(node.end(), {0, 0, 0});
    Vec l = Vec::Constant(std::numeric_limits<double>::infinity()), h = -l;
    Vec cl = l, ch = h;
    for (std::size_t i = b; i < e; ++i) {
      const auto it = static_cast<std::size_t>(items[i]);
      l = l.cwiseMin(lo[it]), h = h.cwiseMax(hi[it]);
      const Vec c = 0.5 * (lo[it] + hi[it]);
      cl = cl.cwiseMin(c), ch = ch.cwiseMax(c);
    }
    const double pad = 1e-6 * (1.0 + std::max(l.cwiseAbs().maxCoeff(), h.cwiseAbs().maxCoeff()));
    box.insert(box.end(),
               {l.x() - pad, l.y() - pad, l.z() - pad, h.x() + pad, h.y() + pad, h.z() + pad});
    if (e - b <= static_cast<std::size_t>(kBvhLeafSize)) {
      node[3 * k + 1] = base + static_cast<int>(order.size());
      for (std::size_t i = b; i < e; ++i) order.push_back(items[i]);
      node[3 * k + 2] = base + static_cast<int>(order.size());
    } else {
      int axis = 0;
      (ch - cl).maxCoeff(&axis);
      const std::size_t mid = b + (e - b) / 2;
      std::nth_element(
          items.begin() + static_cast<std::ptrdiff_t>(b),
          items.begin() + static_cast<std::ptrdiff_t>(mid),
          items.begin() + static_cast<std::ptrdiff_t>(e), [&](int x, int y) {
            const auto ux = static_cast<std::size_t>(x);
            const auto uy = static_cast<std::size_t>(y);
            return lo[ux][axis] + hi[ux][axis] < lo[uy][axis] + hi[uy][axis] ||
                   (lo[ux][axis] + hi[ux][axis] == lo[uy][axis] + hi[uy][axis] && x < y);
          });
      build(items, b, mid);
      build(items, mid, e);
    }
    node[3 * k] = first_node + static_cast<int>(node.size() / 3);
  }
};
}  // namespace

// Self-pair tables (kernel::ModelData::pair_table). A pair (a, b) qualifies when b's frame
// hangs from a's frame through exactly two revolute joints with finite limits (Panda: link5 vs
// link7 / hand / fingers over q6, q7). Each cell of a grid over the two joints is classified
// from its centre with a Lipschitz bound: moving joint 1 by d moves a sphere centre of b by at
// most (|p_J2| + |c|) d, joint 2 by at most |c| d (distances to the axes), so every gap in the
// cell is within margin of the centre's. Free: every sphere pair's gap (float radii, the larger)
// exceeds the margin; hit: some gap (double radii) is below -margin; else maybe. The grid is
// classified as a quadtree: a block whose centre decides it with the block's margin is filled
// at once (the same argument over a larger box) and passes only its undecided pairs down, so
// only the cells near the free/hit boundary are classified one by one (the same result as one by
// one everywhere, for far fewer evaluations: the tables are a large part of a checker's
// construction).
void SpheresChecker::build_pair_tables(Model& m, const RobotModel& robot,
                                       const std::vector<Pose>& X_fold) {
  constexpr double kStep_rad = 0.015;
  const int np = static_cast<int>(m.self_pairs.size() / 2);
  m.pair_table.assign(static_cast<std::size_t>(np), -1);
  std::vector<std::pair<int, int>> keys;  // (a, frame of b)
  auto revolute = [&](int link) {
    const int k = m.kind[static_cast<std::size_t>(link)];
    const int dof = m.dof_index[static_cast<std::size_t>(link)];
    return (k == kernel::kRevoluteZ || k == kernel::kRevoluteAxis) && dof >= 0 &&
           std::isfinite(robot.limits().lower()[dof]) &&
           std::isfinite(robot.limits().upper()[dof]) &&
           robot.limits().upper()[dof] > robot.limits().lower()[dof];
  };
  for (int p = 0; p < np; ++p) {
    const int a = m.self_pairs[2 * static_cast<std::size_t>(p)];
    const int b = m.self_pairs[2 * static_cast<std::size_t>(p) + 1];
    const int fa = m.owner[static_cast<std::size_t>(a)], fb = m.owner[static_cast<std::size_t>(b)];
    if (fa < 0 || fb < 0) continue;
    const int j1 = m.fk_parent[static_cast<std::size_t>(fb)];
    if (j1 < 0 || m.fk_parent[static_cast<std::size_t>(j1)] != fa || !revolute(j1) || !revolute(fb))
      continue;
    auto it = std::find(keys.begin(), keys.end(), std::make_pair(a, fb));
    if (it == keys.end()) {
      if (static_cast<int>(keys.size()) >= kernel::kMaxTables) continue;
      keys.emplace_back(a, fb);
      it = keys.end() - 1;
    }
    m.pair_table[static_cast<std::size_t>(p)] = static_cast<int>(it - keys.begin());
  }
  for (std::size_t t = 0; t < keys.size(); ++t) {
    const auto [a, fb] = keys[t];
    const int j1 = m.fk_parent[static_cast<std::size_t>(fb)];
    const int d1 = m.dof_index[static_cast<std::size_t>(j1)];
    const int d2 = m.dof_index[static_cast<std::size_t>(fb)];
    const double lo1 = robot.limits().lower()[d1], hi1 = robot.limits().upper()[d1];
    const double lo2 = robot.limits().lower()[d2], hi2 = robot.limits().upper()[d2];
    const int n1 = std::clamp(static_cast<int>(std::ceil((hi1 - lo1) / kStep_rad)), 1, 1024);
    const int n2 = std::clamp(static_cast<int>(std::ceil((hi2 - lo2) / kStep_rad)), 1, 1024);
    const double s1 = (hi1 - lo1) / n1, s2 = (hi2 - lo2) / n2;
    const double h1 = 0.5 * s1 + 1e-6, h2 = 0.5 * s2 + 1e-6;  // + index rounding
    // Sphere pairs (ka of a, kb of a link b in frame fb) of this table.
    struct SP {
      Vec ca;
      int ib;         // index into cbs
      double hit2;    // surely overlapping when |ca - cb|^2 < hit2 (-1: never)
      double maybe2;  // possibly overlapping when |ca - cb|^2 <= maybe2
      double r_hit, r_free;
    };
    std::vector<SP> sp;
    std::vector<Vec> cbs;
    std::vector<double> lip_a, lip_b;  // per cb: its Lipschitz factors for joints 1 and 2
    const Pose& X2 = X_fold[static_cast<std::size_t>(fb)];
    for (int p = 0; p < static_cast<int>(m.pair_table.size()); ++p) {
      if (m.pair_table[static_cast<std::size_t>(p)] != static_cast<int>(t)) continue;
      const int b = m.self_pairs[2 * static_cast<std::size_t>(p) + 1];
      for (int kb = m.sphere_begin[static_cast<std::size_t>(b)];
           kb < m.sphere_begin[static_cast<std::size_t>(b) + 1]; ++kb) {
        const auto ub = 4 * static_cast<std::size_t>(kb);
        const Vec cb(m.d.ksphere[ub], m.d.ksphere[ub + 1], m.d.ksphere[ub + 2]);
        cbs.push_back(cb);
        lip_a.push_back(X2.p.norm() + cb.norm());
        lip_b.push_back(cb.norm());
        const double lip = (X2.p.norm() + cb.norm()) * h1 + cb.norm() * h2 + 1e-7;
        for (int ka = m.sphere_begin[static_cast<std::size_t>(a)];
             ka < m.sphere_begin[static_cast<std::size_t>(a) + 1]; ++ka) {
          const auto ua = 4 * static_cast<std::size_t>(ka);
          SP x;
          x.ca = Vec(m.d.ksphere[ua], m.d.ksphere[ua + 1], m.d.ksphere[ua + 2]);
          x.ib = static_cast<int>(cbs.size()) - 1;
          x.r_free = std::max(double(m.f.ksphere[ua + 3]), m.d.ksphere[ua + 3]) +
                     std::max(double(m.f.ksphere[ub + 3]), m.d.ksphere[ub + 3]);
          x.r_hit = m.d.ksphere[ua + 3] + m.d.ksphere[ub + 3];
          x.hit2 = x.r_hit - lip > 0 ? (x.r_hit - lip) * (x.r_hit - lip) : -1.0;
          x.maybe2 = (x.r_free + lip) * (x.r_free + lip);
          sp.push_back(x);
        }
      }
    }
    const Pose& X1 = X_fold[static_cast<std::size_t>(j1)];
    const Vec ax1 = robot.links()[static_cast<std::size_t>(j1)].axis;
    const Vec ax2 = robot.links()[static_cast<std::size_t>(fb)].axis;
    const auto offset = m.table_cells.size();
    m.table_offset.push_back(static_cast<int>(offset));
    m.table_cells.resize(offset + static_cast<std::size_t>(n1) * static_cast<std::size_t>(n2));
    std::uint8_t* cells = m.table_cells.data() + offset;
    std::vector<Vec> xb(cbs.size());
    // b's sphere centres in frame fa at (q1, q2): X1 Rot(ax1, q1) X2 Rot(ax2, q2).
    auto place = [&](double q1, double q2) {
      const Eigen::Matrix3d R1 = X1.R * Eigen::AngleAxisd(q1, ax1).toRotationMatrix();
      const Eigen::Matrix3d R = R1 * X2.R * Eigen::AngleAxisd(q2, ax2).toRotationMatrix();
      const Vec pfb = R1 * X2.p + X1.p;
      for (std::size_t k = 0; k < cbs.size(); ++k) xb[k] = R * cbs[k] + pfb;
    };
    // One cell, from its centre (the thresholds above), over the pairs `active`.
    auto cell_state = [&](int i1, int i2, const std::vector<int>& active) {
      place(lo1 + (i1 + 0.5) * s1, lo2 + (i2 + 0.5) * s2);
      std::uint8_t cell = kernel::kCellFree;
      for (const int i : active) {
        const SP& x = sp[static_cast<std::size_t>(i)];
        const double d2 = (x.ca - xb[static_cast<std::size_t>(x.ib)]).squaredNorm();
        if (d2 < x.hit2) return std::uint8_t{kernel::kCellHit};
        if (d2 <= x.maybe2) cell = kernel::kCellMaybe;
      }
      return cell;
    };
    // A block of cells [a1, b1) x [a2, b2), from its centre with the block's half widths in
    // the Lipschitz margin: every configuration in it free (kCellFree) or surely in collision
    // (kCellHit), else kCellMaybe, with the pairs still undecided over the block in `undecided`
    // (the others are free everywhere in it, so its sub-blocks test only these).
    auto block_state = [&](int a1, int b1, int a2, int b2, const std::vector<int>& active,
                           std::vector<int>& undecided) {
      const double H1 = 0.5 * (b1 - a1) * s1 + 1e-6, H2 = 0.5 * (b2 - a2) * s2 + 1e-6;
      place(lo1 + 0.5 * (a1 + b1) * s1, lo2 + 0.5 * (a2 + b2) * s2);
      undecided.clear();
      for (const int i : active) {
        const SP& x = sp[static_cast<std::size_t>(i)];
        const auto k = static_cast<std::size_t>(x.ib);
        const double lip = lip_a[k] * H1 + lip_b[k] * H2 + 1e-7;
        const double d = (x.ca - xb[k]).norm();
        if (d < x.r_hit - lip) return std::uint8_t{kernel::kCellHit};
        if (d <= x.r_free + lip) undecided.push_back(i);
      }
      return undecided.empty() ? std::uint8_t{kernel::kCellFree} : std::uint8_t{kernel::kCellMaybe};
    };
    auto fill = [&](int a1, int b1, int a2, int b2, std::uint8_t v) {
      for (int i1 = a1; i1 < b1; ++i1)
        std::fill(cells + static_cast<std::ptrdiff_t>(i1) * n2 + a2,
                  cells + static_cast<std::ptrdiff_t>(i1) * n2 + b2, v);
    };
    // Quadtree over the grid; single cells by cell_state (the per-cell classification).
    auto classify = [&](auto&& self, int a1, int b1, int a2, int b2,
                        const std::vector<int>& active) -> void {
      if (b1 - a1 <= 2 && b2 - a2 <= 2) {
        for (int i1 = a1; i1 < b1; ++i1)
          for (int i2 = a2; i2 < b2; ++i2)
            cells[static_cast<std::ptrdiff_t>(i1) * n2 + i2] = cell_state(i1, i2, active);
        return;
      }
      std::vector<int> undecided;
      const std::uint8_t v = block_state(a1, b1, a2, b2, active, undecided);
      if (v != kernel::kCellMaybe) return fill(a1, b1, a2, b2, v);
      const int m1 = b1 - a1 > 1 ? (a1 + b1) / 2 : b1, m2 = b2 - a2 > 1 ? (a2 + b2) / 2 : b2;
      self(self, a1, m1, a2, m2, undecided);
      if (m2 < b2) self(self, a1, m1, m2, b2, undecided);
      if (m1 < b1) {
        self(self, m1, b1, a2, m2, undecided);
        if (m2 < b2) self(self, m1, b1, m2, b2, undecided);
      }
    };
    std::vector<int> all(sp.size());
    for (std::size_t i = 0; i < sp.size(); ++i) all[i] = static_cast<int>(i);
    classify(classify, 0, n1, 0, n2, all);
    m.table_dof.push_back(d1);
    m.table_dof.push_back(d2);
    push(m.table_grid, {lo1, 1.0 / s1, lo2, 1.0 / s2, double(n1), double(n2)});
  }
}

SpheresChecker::SpheresChecker(const RobotModel& robot, const Scene& scene,
                               const SpheresOptions& options)
    : SpheresChecker(robot, scene, load_sphere_model(options.model), options) {}

SpheresChecker::SpheresChecker(const RobotModel& robot, const Scene& scene,
                               const SphereModel& spheres, const SpheresOptions& options) {
  check_sphere_model(spheres, robot);
  auto m = std::make_shared<Model>(robot);
  m->dof = robot.dof();
  const int L = robot.num_links();
  if (L > kernel::kMaxLinks)
    throw ConfigError("spheres backend: robot has " + std::to_string(L) + " links (max " +
                          std::to_string(kernel::kMaxLinks) + ")",
                      {robot.urdf_path().string(), 0, 0});
  if (!(options.padding_m >= 0.0)) throw ConfigError("padding_m must be >= 0", {});
  if (!(options.mesh_voxel_m >= kMinMeshVoxel_m && options.mesh_voxel_m <= 1.0))
    throw ConfigError(
        "mesh_voxel_m must be in [0.001, 1] m, got " + std::to_string(options.mesh_voxel_m), {});
  if (!(options.mesh_slab_m >= 0.0 && options.mesh_slab_m <= 0.1))
    throw ConfigError(
        "mesh_slab_m must be in [0, 0.1] m, got " + std::to_string(options.mesh_slab_m), {});
  std::vector<const LinkSphereSet*> per_link(static_cast<std::size_t>(L), nullptr);
  for (const auto& s : spheres.links)
    per_link[static_cast<std::size_t>(robot.link_index(s.link))] = &s;
  int last = -1;
  for (int i = 0; i < L; ++i) {
    const Link& link = robot.links()[static_cast<std::size_t>(i)];
    const auto* set = per_link[static_cast<std::size_t>(i)];
    if (set != nullptr && !set->spheres.empty()) last = i;
    if (!link.collision.empty() && (set == nullptr || set->spheres.empty()) &&
        !options.allow_missing_links)
      throw ConfigError("sphere model " + options.model.string() + " has no spheres for link '" +
                            link.name + "', which has collision geometry (set allow_missing_links)",
                        {options.model.string(), 0, 0}, "links." + link.name);
  }
  const int nl = last + 1;
  m->sphere_begin.push_back(0);
  m->cluster_begin.push_back(0);
  m->cluster_sphere.push_back(0);
  // Kernel frames: a link on a fixed joint is carried by its nearest moving ancestor (owner) or
  // by the world (-1); X_OL = its pose in the owner frame. A moving link's joint frame is given
  // relative to its parent's owner (X_PJ folded with the parent's X_OL).
  std::vector<Pose> X_OL(static_cast<std::size_t>(L));
  // Reach: the origin of moving frame f stays within reach[f] of the world point anchor[f] for
  // every configuration, inside or outside the limits (revolute joints keep the origin;
  // below a prismatic joint the reach is unbounded).
  std::vector<Vec> anchor(static_cast<std::size_t>(L), Vec::Zero());
  std::vector<double> reach(static_cast<std::size_t>(L), 0.0);
  std::vector<Pose> X_fold(static_cast<std::size_t>(L));  // moving links: from fk_parent's frame
  bool snapped = false;  // a rotation entry within 1e-9 of 0/+-1 was rounded (see kSnapSlack_m)
  for (int i = 0; i < L; ++i) {
    const Link& link = robot.links()[static_cast<std::size_t>(i)];
    m->dof_index.push_back(link.dof_index);
    int kind = kernel::kFixed;
    Vec axis = link.axis;
    if (link.parent >= 0 && link.dof_index >= 0) {
      if (link.joint_type == JointType::kPrismatic) {
        kind = kernel::kPrismatic;
      } else if (link.joint_type == JointType::kRevolute) {
        kind = kernel::kRevoluteAxis;
        if (std::abs(std::abs(axis.z()) - 1.0) < 1e-12 && std::abs(axis.x()) < 1e-12 &&
            std::abs(axis.y()) < 1e-12) {
          kind = kernel::kRevoluteZ;
          axis = Vec(0, 0, axis.z() > 0 ? 1.0 : -1.0);
        }
      }
    }
    m->kind.push_back(kind);
    Pose X;  // folded joint frame (moving links only)
    int fkp = -1;
    if (link.parent < 0) {
      m->owner.push_back(-1);
      X_OL[static_cast<std::size_t>(i)] = link.X_PJ;
    } else {
      const int par = link.parent;
      const int po = m->owner[static_cast<std::size_t>(par)];
      const Pose X_OJ = X_OL[static_cast<std::size_t>(par)] * link.X_PJ;
      if (kind == kernel::kFixed) {
        m->owner.push_back(po);
        X_OL[static_cast<std::size_t>(i)] = X_OJ;
      } else {
        m->owner.push_back(i);
        X_OL[static_cast<std::size_t>(i)] = Pose{};
        X = X_OJ;
        fkp = po;
        const auto f = static_cast<std::size_t>(i);
        if (po < 0) {
          anchor[f] = X.p;
        } else {
          anchor[f] = anchor[static_cast<std::size_t>(po)];
          reach[f] = reach[static_cast<std::size_t>(po)] + X.p.norm();
        }
        // A prismatic joint's stroke is bounded only by its limits, and queries outside the
        // limits must stay correct: no pruning below it.
        if (kind == kernel::kPrismatic) reach[f] = std::numeric_limits<double>::infinity();
      }
    }
    m->fk_parent.push_back(fkp);
    X_fold[static_cast<std::size_t>(i)] = X;
    // Signed permutation? Column b of R = sign_b e_{perm_b}.
    std::array<int, 3> perm = {-1, -1, -1};
    std::array<double, 3> sign = {1, 1, 1};
    if (kind != kernel::kFixed) {
      bool ok = true;
      for (int b = 0; b < 3 && ok; ++b) {
        int row = -1;
        for (int r = 0; r < 3; ++r) {
          const double v = X.R(r, b);
          if (std::abs(std::abs(v) - 1.0) <= 1e-9) {
            if (row >= 0) ok = false;
            row = r;
            sign[static_cast<std::size_t>(b)] = v > 0 ? 1.0 : -1.0;
          } else if (std::abs(v) > 1e-9) {
            ok = false;
          }
        }
        if (row < 0) ok = false;
        perm[static_cast<std::size_t>(b)] = row;
      }
      if (ok) {
        for (int b = 0; b < 3; ++b)
          for (int r = 0; r < 3; ++r) {
            const double exact =
                r == perm[static_cast<std::size_t>(b)] ? sign[static_cast<std::size_t>(b)] : 0.0;
            if (X.R(r, b) != exact) snapped = true;
          }
      } else {
        perm = {-1, -1, -1};
        sign = {1, 1, 1};
      }
    }
    for (int b = 0; b < 3; ++b) m->perm.push_back(perm[static_cast<std::size_t>(b)]);
    const auto& R = X.R;
    const auto& p = X.p;
    auto put_x = [&](auto& a) {
      push(a.X_PJ, {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2),
                    p.x(), p.y(), p.z()});
      push(a.perm_sign, {sign[0], sign[1], sign[2]});
      push(a.axis, {axis.x(), axis.y(), axis.z()});
    };
    put_x(m->d);
    put_x(m->f);
    const auto* set = per_link[static_cast<std::size_t>(i)];
    const Pose& T = X_OL[static_cast<std::size_t>(i)];
    int k = 0;
    Vec c = Vec::Zero();
    if (set != nullptr) {
      // Spheres in cluster order (cluster_runs), each cluster a contiguous run with its bound.
      const std::vector<std::vector<int>> runs = cluster_runs(
          set->spheres,
          std::max({options.cluster_spheres, 1,
                    static_cast<int>((set->spheres.size() + 31) / 32)}));  // <= 32 runs
      const bool gate = runs.size() > 1;  // a single cluster is the link bound itself
      for (const auto& run : runs) {
        std::vector<Vec> cs;
        std::vector<double> rs;
        for (int j : run) {
          const auto& s = set->spheres[static_cast<std::size_t>(j)];
          const double r = s.radius_m + options.padding_m;
          const Vec co = T * s.center_L;
          push(m->d.sphere, {s.center_L.x(), s.center_L.y(), s.center_L.z(), r});
          push(m->d.ksphere, {co.x(), co.y(), co.z(), r});
          push(m->f.ksphere, {co.x(), co.y(), co.z(), r + kFloatSlack_m});
          m->sphere_link.push_back(i);
          m->sphere_names.push_back(link.name + "/" + std::to_string(j));
          cs.push_back(s.center_L), rs.push_back(r);
          ++k;
        }
        const Vec cc = ball_centre(cs, rs);
        double cr = 0.0;
        for (std::size_t q = 0; q < cs.size(); ++q) cr = std::max(cr, (cs[q] - cc).norm() + rs[q]);
        const Vec co = T * cc;
        push(m->d.kcluster, {co.x(), co.y(), co.z(), gate ? cr * (1 + 1e-9) + 1e-12 : -1.0});
        push(m->f.kcluster,
             {co.x(), co.y(), co.z(), gate ? cr * (1 + 1e-6) + 2 * kFloatSlack_m : -1.0});
        m->cluster_sphere.push_back(static_cast<int>(m->sphere_link.size()));
      }
    }
    m->cluster_begin.push_back(static_cast<int>(m->cluster_sphere.size()) - 1);
    if (k > 0) {
      std::vector<Vec> cs;
      std::vector<double> rs;
      for (const auto& s : set->spheres) cs.push_back(s.center_L), rs.push_back(s.radius_m);
      c = ball_centre(cs, rs);
      double br = 0.0;
      for (const auto& s : set->spheres)
        br = std::max(br, (s.center_L - c).norm() + s.radius_m + options.padding_m);
      const Vec co = T * c;
      push(m->d.kbound, {co.x(), co.y(), co.z(), br * (1 + 1e-9) + 1e-12});
      push(m->f.kbound, {co.x(), co.y(), co.z(), br * (1 + 1e-6) + 2 * kFloatSlack_m});
    } else {
      push(m->d.kbound, {0, 0, 0, -1});
      push(m->f.kbound, {0, 0, 0, -1});
    }
    m->sphere_begin.push_back(static_cast<int>(m->sphere_link.size()));
  }
  // Rounding a joint rotation to a signed permutation moves a point by < 1e-9 * (lever arms),
  // far below this; the double kernel's radii absorb it (the float kernel has kFloatSlack_m).
  if (snapped)
    for (auto* v : {&m->d.ksphere, &m->d.kbound, &m->d.kcluster})
      for (std::size_t k = 3; k < v->size(); k += 4)
        if ((*v)[k] > 0) (*v)[k] += kSnapSlack_m;
  if (static_cast<int>(m->sphere_link.size()) > kernel::kMaxSpheres)
    throw ConfigError("sphere model has " + std::to_string(m->sphere_link.size()) +
                          " spheres (max " + std::to_string(kernel::kMaxSpheres) + ")",
                      {options.model.string(), 0, 0});
  // Self-collision pairs, grouped by the later link (checked as soon as it is posed).
  std::vector<std::pair<int, int>> extra;
  for (const auto& [a, b] : options.extra_allowed_pairs) {
    const int ia = robot.link_index(a), ib = robot.link_index(b);
    if (ia < 0 || ib < 0)
      throw ConfigError("extra_allowed_pairs: robot '" + robot.name() + "' has no link '" +
                            (ia < 0 ? a : b) + "'",
                        {options.model.string(), 0, 0});
    extra.emplace_back(std::min(ia, ib), std::max(ia, ib));
  }
  std::vector<std::pair<int, int>> static_pairs;
  m->self_begin.push_back(0);
  for (int b = 0; b < L; ++b) {
    for (int a = 0; a < b && options.self_collision; ++a) {
      const bool sa = m->sphere_begin[a + 1] > m->sphere_begin[a];
      const bool sb = m->sphere_begin[b + 1] > m->sphere_begin[b];
      if (sa && sb && !robot.collision_allowed(a, b) &&
          std::find(extra.begin(), extra.end(), std::make_pair(a, b)) == extra.end()) {
        if (m->owner[static_cast<std::size_t>(a)] < 0 &&
            m->owner[static_cast<std::size_t>(b)] < 0) {
          static_pairs.emplace_back(a, b);  // both world-fixed: decided once, below
          continue;
        }
        m->self_pairs.push_back(a);
        m->self_pairs.push_back(b);
      }
    }
    m->self_begin.push_back(static_cast<int>(m->self_pairs.size() / 2));
  }
  // Obstacles.
  int oi = 0;
  for (const Obstacle& o : scene.obstacles()) {
    m->obstacle_names.push_back(o.name);
    const Shape& s = o.shape;
    const Vec a = o.X_WO.R.col(2);
    switch (s.type) {
      case ShapeType::kSphere:
        push(m->d.sph, {o.X_WO.p.x(), o.X_WO.p.y(), o.X_WO.p.z(), s.radius});
        push(m->f.sph, {o.X_WO.p.x(), o.X_WO.p.y(), o.X_WO.p.z(), s.radius});
        m->sph_obs.push_back(oi);
        break;
      case ShapeType::kBox:
        m->add_box(o.X_WO, 0.5 * s.size, oi);
        break;
      case ShapeType::kCylinder:
      case ShapeType::kCapsule: {
        auto& dst_d = s.type == ShapeType::kCylinder ? m->d.cyl : m->d.cap;
        auto& dst_f = s.type == ShapeType::kCylinder ? m->f.cyl : m->f.cap;
        const std::initializer_list<double> v = {o.X_WO.p.x(), o.X_WO.p.y(),  o.X_WO.p.z(),
                                                 a.x(),        a.y(),         a.z(),
                                                 s.radius,     0.5 * s.length};
        push(dst_d, v);
        push(dst_f, v);
        (s.type == ShapeType::kCylinder ? m->cyl_obs : m->cap_obs).push_back(oi);
        break;
      }
      case ShapeType::kMesh: {  // boxes hugging the surface (mesh_surface_boxes), own frame
        const TriangleMesh mesh = load_mesh(s.file, s.scale);
        for (const auto& b : mesh_surface_boxes(mesh.vertices, mesh.triangles, options.mesh_voxel_m,
                                                options.mesh_slab_m)) {
          Pose X = o.X_WO;
          X.p = o.X_WO * Vec(0.5 * (b[0] + b[3]), 0.5 * (b[1] + b[4]), 0.5 * (b[2] + b[5]));
          m->add_box(X, Vec(0.5 * (b[3] - b[0]), 0.5 * (b[4] - b[1]), 0.5 * (b[5] - b[2])), oi);
        }
        break;
      }
      case ShapeType::kOctree:
        for (const OctreeLeaf& leaf : load_octree_leaves(s.file)) {
          Pose X = o.X_WO;
          X.p = o.X_WO * Vec(leaf.center[0], leaf.center[1], leaf.center[2]);
          m->add_box(X, Vec::Constant(0.5 * leaf.size_m), oi);
        }
        break;
    }
    ++oi;
  }
  // Groups (the links each moving frame carries), their bounds, reachable obstacles and AABBs.
  m->group_begin.assign(1, 0);
  m->near_begin.assign(1, 0);
  m->bvh_begin.assign(1, 0);
  std::vector<std::vector<int>> members(static_cast<std::size_t>(nl));
  for (int i = 0; i < nl; ++i)
    if (m->owner[static_cast<std::size_t>(i)] >= 0 &&
        m->sphere_begin[static_cast<std::size_t>(i) + 1] >
            m->sphere_begin[static_cast<std::size_t>(i)])
      members[static_cast<std::size_t>(m->owner[static_cast<std::size_t>(i)])].push_back(i);
  std::vector<int> last_of(static_cast<std::size_t>(nl),
                           -1);  // link i -> frame whose test runs at i
  for (int f = 0; f < nl; ++f)
    if (!members[static_cast<std::size_t>(f)].empty())
      last_of[static_cast<std::size_t>(members[static_cast<std::size_t>(f)].back())] = f;
  for (int i = 0; i < nl; ++i) {
    const auto fi = static_cast<std::size_t>(i);
    // Group bound of frame i (only when it carries several links), in frame i.
    const auto& mem = members[fi];
    auto gbound = [&](Arrays<double>* dd, Arrays<float>* ff) {
      const auto& ks = dd ? dd->ksphere : std::vector<double>();
      std::vector<double> kf;
      if (ff) kf.assign(ff->ksphere.begin(), ff->ksphere.end());
      const std::vector<double>& k = dd ? ks : kf;
      Vec c = Vec::Zero();
      double br = 0;
      {
        std::vector<Vec> cs;
        std::vector<double> rs;
        for (int l : mem)
          for (int q = m->sphere_begin[static_cast<std::size_t>(l)];
               q < m->sphere_begin[static_cast<std::size_t>(l) + 1]; ++q) {
            const auto u = 4 * static_cast<std::size_t>(q);
            cs.emplace_back(k[u], k[u + 1], k[u + 2]);
            rs.push_back(k[u + 3]);
          }
        c = ball_centre(cs, rs);
      }
      for (int l : mem)
        for (int q = m->sphere_begin[static_cast<std::size_t>(l)];
             q < m->sphere_begin[static_cast<std::size_t>(l) + 1]; ++q) {
          const auto u = 4 * static_cast<std::size_t>(q);
          br = std::max(br, (Vec(k[u], k[u + 1], k[u + 2]) - c).norm() + k[u + 3]);
        }
      if (mem.size() < 2)
        br = -1.0;  // singleton: the link bound is the group bound
      else
        br = dd ? br * (1 + 1e-9) + 1e-12 : br * (1 + 1e-6) + kFloatSlack_m;
      if (dd) push(dd->gbound, {c.x(), c.y(), c.z(), br});
      if (ff) push(ff->gbound, {c.x(), c.y(), c.z(), br});
    };
    gbound(&m->d, nullptr);
    gbound(nullptr, &m->f);
    // Scene test of a frame's group at the iteration of its last link.
    const int f = last_of[fi];
    Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    if (f >= 0) {
      const auto& g = members[static_cast<std::size_t>(f)];
      m->group.insert(m->group.end(), g.begin(), g.end());
      double extent = 0;  // max |c| + r over the group's spheres (float radii: the larger)
      for (int l : g)
        for (int q = m->sphere_begin[static_cast<std::size_t>(l)];
             q < m->sphere_begin[static_cast<std::size_t>(l) + 1]; ++q) {
          const auto u = 4 * static_cast<std::size_t>(q);
          extent = std::max(extent,
                            Vec(m->d.ksphere[u], m->d.ksphere[u + 1], m->d.ksphere[u + 2]).norm() +
                                std::max(m->d.ksphere[u + 3], double(m->f.ksphere[u + 3])));
        }
      // (+ kMaxInflation_m: motion_valid's interval certificates inflate the spheres)
      const double reach_m = reach[static_cast<std::size_t>(f)] + extent + kernel::kMaxInflation_m;
      for (int kt = 0; kt < kernel::kNearKinds; ++kt) {
        const int t = kt == 4 ? 0 : kt;  // kind 4: z-aligned boxes, from the box array
        const auto& v = prims(m->d, t);
        // Nearest to the anchor first: those the group reaches in more configurations, so a
        // colliding block tends to exit at the first obstacles (verdicts do not depend on it).
        std::vector<std::pair<double, int>> near_kind;
        for (std::size_t o = 0; o * kStride[t] < v.size(); ++o) {
          const double* p = &v[o * kStride[t]];
          if (t == 0 && z_aligned(p) != (kt == 4)) continue;
          const double sd = prim_sd(t, p, anchor[static_cast<std::size_t>(f)]);
          if (sd > reach_m * (1 + 1e-9) + 1e-6) continue;
          near_kind.emplace_back(sd, static_cast<int>(o));
          prim_aabb(t, p, lo, hi);
        }
        std::sort(near_kind.begin(), near_kind.end());
        if (options.obstacle_bvh && near_kind.size() >= kBvhMinObstacles) {  // see the kernel
          BvhBuild bvh;
          bvh.base = static_cast<int>(m->near.size());
          bvh.first_node = static_cast<int>(m->bvh_node.size() / 3);
          std::vector<int> items;
          for (const auto& [sd, o] : near_kind) {
            items.push_back(static_cast<int>(bvh.lo.size()));
            Vec l = Vec::Constant(std::numeric_limits<double>::infinity()), h = -l;
            prim_aabb(t, &v[static_cast<std::size_t>(o) * kStride[t]], l, h);
            bvh.lo.push_back(l);
            bvh.hi.push_back(h);
          }
          bvh.build(items, 0, items.size());
          for (const int it : bvh.order)
            m->near.push_back(near_kind[static_cast<std::size_t>(it)].second);
          m->bvh_node.insert(m->bvh_node.end(), bvh.node.begin(), bvh.node.end());
          for (const double x : bvh.box) {
            m->d.bvh_box.push_back(x);
            m->f.bvh_box.push_back(static_cast<float>(x));
          }
        } else {
          for (const auto& [sd, o] : near_kind) m->near.push_back(o);
        }
        m->near_begin.push_back(static_cast<int>(m->near.size()));
        m->bvh_begin.push_back(static_cast<int>(m->bvh_node.size() / 3));
      }
    } else {
      for (int t = 0; t < kernel::kNearKinds; ++t) {
        m->near_begin.push_back(static_cast<int>(m->near.size()));
        m->bvh_begin.push_back(static_cast<int>(m->bvh_node.size() / 3));
      }
    }
    m->group_begin.push_back(static_cast<int>(m->group.size()));
    if (!(lo.x() <= hi.x())) lo = hi = Vec::Constant(1e30);  // nothing reachable: never passes
    const double pad = 1e-6 * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()));
    push(m->d.gaabb,
         {lo.x() - pad, lo.y() - pad, lo.z() - pad, hi.x() + pad, hi.y() + pad, hi.z() + pad});
    push(m->f.gaabb,
         {lo.x() - pad, lo.y() - pad, lo.z() - pad, hi.x() + pad, hi.y() + pad, hi.z() + pad});
  }
  build_pair_tables(*m, robot, X_fold);
  // Lever arms: a sphere centre carried (directly or through later joints) by moving frame f is
  // at most lever[f] from f's origin, which lies on f's joint axis: the chain of joint offsets
  // from f to the sphere's frame plus |c| (double radii; configuration independent).
  m->lever.assign(static_cast<std::size_t>(nl), 0.0);
  for (int k = 0; k < static_cast<int>(m->sphere_link.size()); ++k) {
    const auto u = 4 * static_cast<std::size_t>(k);
    const double c =
        Vec(m->d.ksphere[u], m->d.ksphere[u + 1], m->d.ksphere[u + 2]).norm() * (1 + 1e-9);
    double chain = 0.0;
    for (int g = m->owner[static_cast<std::size_t>(m->sphere_link[static_cast<std::size_t>(k)])];
         g >= 0; g = m->fk_parent[static_cast<std::size_t>(g)]) {
      auto& l = m->lever[static_cast<std::size_t>(g)];
      l = std::max(l, chain + c);
      chain += X_fold[static_cast<std::size_t>(g)].p.norm() * (1 + 1e-9);
    }
  }
  // A joint above both links of a pair rotates their difference vector without changing its
  // length, so only the frames above one link but not the other move a pair apart or together.
  auto ancestors = [&](int link) {
    std::uint64_t bits = 0;
    for (int g = m->owner[static_cast<std::size_t>(link)]; g >= 0;
         g = m->fk_parent[static_cast<std::size_t>(g)])
      bits |= std::uint64_t{1} << g;
    return bits;
  };
  for (std::size_t p = 0; p < m->self_pairs.size(); p += 2)
    m->pair_frames.push_back(ancestors(m->self_pairs[p]) ^ ancestors(m->self_pairs[p + 1]));
  m->md = m->view(m->d, nl);
  m->mf = m->view(m->f, nl);
  m->mf.sure_margin_m = static_cast<float>(2 * kFloatSlack_m);
  // World-fixed spheres against the scene and against each other (static pairs), exactly in
  // double; the float flag uses the float radii (which include kFloatSlack_m).
  auto static_hit = [&](const auto& ksphere) {
    auto centre = [&](int k) {
      const auto u = 4 * static_cast<std::size_t>(k);
      return Vec(ksphere[u], ksphere[u + 1], ksphere[u + 2]);
    };
    auto radius = [&](int k) { return double(ksphere[4 * static_cast<std::size_t>(k) + 3]); };
    for (std::size_t k = 0; k < m->sphere_link.size(); ++k) {
      if (m->owner[static_cast<std::size_t>(m->sphere_link[k])] >= 0) continue;
      for (int t = 0; t < 4; ++t) {
        const auto& v = prims(m->d, t);
        for (std::size_t o = 0; o * kStride[t] < v.size(); ++o)
          if (prim_sd(t, &v[o * kStride[t]], centre(static_cast<int>(k))) <=
              radius(static_cast<int>(k)))
            return true;
      }
    }
    for (const auto& [a, b] : static_pairs)
      for (int ka = m->sphere_begin[static_cast<std::size_t>(a)];
           ka < m->sphere_begin[static_cast<std::size_t>(a) + 1]; ++ka)
        for (int kb = m->sphere_begin[static_cast<std::size_t>(b)];
             kb < m->sphere_begin[static_cast<std::size_t>(b) + 1]; ++kb)
          if ((centre(ka) - centre(kb)).norm() <= radius(ka) + radius(kb)) return true;
    return false;
  };
  m->md.static_hit = static_hit(m->d.ksphere);
  m->mf.static_hit = static_hit(m->f.ksphere);
  using Simd = SpheresOptions::Simd;
  if (options.simd != Simd::kPortable && kernel::avx2_available()) m->isa = Isa::kAvx2;
  if (options.simd == Simd::kAuto && kernel::avx512_available()) m->isa = Isa::kAvx512;
  m->lanes = m->isa == Isa::kAvx512 ? kernel::kWideLanes : kernel::kLanes;
  pair_inflate_.assign(m->pair_frames.size(), 0.0f);
  m->batched_motion = options.batched_motion;
  m->certify = options.interval_certificates &&
               std::find(m->kind.begin(), m->kind.end(), int(kernel::kPrismatic)) == m->kind.end();
  model_ = std::move(m);
}

SpheresChecker::SpheresChecker(std::shared_ptr<const Model> model)
    : model_(std::move(model)), pair_inflate_(model_->pair_frames.size()) {}
SpheresChecker::~SpheresChecker() = default;

bool SpheresChecker::in_collision(const JointVector& q) {
  count_check();
  RECEDE_DEMAND(q.size() == model_->dof, "spheres: q has the wrong size");
  return kernel::check_one(model_->md, q.data());
}

void SpheresChecker::in_collision_batch(const JointVector* qs, int count, bool* out) {
  constexpr int kChunk = 64;
  const double* ptr[kChunk];
  for (int base = 0; base < count; base += kChunk) {
    const int n = std::min(kChunk, count - base);
    for (int i = 0; i < n; ++i) {
      RECEDE_DEMAND(qs[base + i].size() == model_->dof, "spheres: q has the wrong size");
      ptr[i] = qs[base + i].data();
      count_check();
    }
    check_batch(model_->isa, model_->mf, ptr, n, out + base);
  }
}

namespace {
// Sample indices 0..n of a motion check in bisection order: both endpoints, then every odd
// multiple of top, top / 2, ..., 1 below n (top = the largest power of two below n), each once:
// the order of motion_valid_discrete, so coarse samples come first.
class BisectionOrder {
 public:
  explicit BisectionOrder(long n) : n_(n) {
    while (top_ * 2 < n_) top_ *= 2;
    step_ = top_;
    i_ = step_;
  }
  bool next(long& index) {
    if (phase_ < 2) {
      index = phase_++ == 0 ? 0 : n_;
      return true;
    }
    while (step_ >= 1) {
      if (i_ < n_) {
        index = i_;
        i_ += 2 * step_;
        return true;
      }
      step_ /= 2;
      i_ = step_;
    }
    return false;
  }

 private:
  long n_;
  long top_ = 1;
  long step_ = 1;
  long i_ = 1;
  int phase_ = 0;
};
}  // namespace

static_assert(SpheresChecker::kCertifyInflation_m * (1 + 1e-6) + 1e-7 <= kernel::kMaxInflation_m,
              "certificates inflate beyond the obstacle pruning margin");

bool SpheresChecker::motion_valid(const JointVector& q0, const JointVector& q1,
                                  double resolution_rad) {
  if (!(resolution_rad > 0.0))
    throw std::invalid_argument("motion_valid: resolution_rad must be > 0");
  const Model& m = *model_;
  RECEDE_DEMAND(q0.size() == m.dof && q1.size() == m.dof, "spheres: q has the wrong size");
  if (!m.batched_motion) return motion_valid_discrete(*this, q0, q1, resolution_rad);
  const double span = (q1 - q0).cwiseAbs().maxCoeff();
  if (!std::isfinite(span) || span / resolution_rad > 1e9)
    return motion_valid_discrete(*this, q0, q1, resolution_rad);
  const auto segments = static_cast<long>(std::ceil(span / resolution_rad));
  // Block width: 16 lanes (AVX-512) only for checks of at least kWideMinSamples samples, and
  // there not for the first exact block. An early-exiting 16-lane block costs more than an 8-lane
  // one, and blocked edges (most of the search's extensions in cluttered scenes; its direct
  // start-goal edge) are usually decided by their first block.
  const bool wide_blocks = m.lanes > kernel::kLanes && segments + 1 >= kWideMinSamples;
  const int W = wide_blocks ? m.lanes : kernel::kLanes;
  const Isa narrow = m.isa == Isa::kAvx512 ? Isa::kAvx2 : m.isa;
  const Isa isa = wide_blocks ? m.isa : narrow;
  bool first_block = true;
  auto block_width = [&] { return first_block ? kernel::kLanes : W; };
  const int dof = m.dof;
  // Sample i of the contract, exactly as motion_valid_discrete computes it (q1 - q0 once, in
  // local arrays the compiler knows do not alias the sample buffers: the same bits).
  double from[kMaxDof], delta[kMaxDof];
  for (int j = 0; j < dof; ++j) from[j] = q0[j], delta[j] = q1[j] - q0[j];
  const double segments_d = static_cast<double>(segments);
  auto sample = [&](long i, double* q) {
    if (i == 0) {
      for (int j = 0; j < dof; ++j) q[j] = q0[j];
    } else if (i >= segments) {
      for (int j = 0; j < dof; ++j) q[j] = q1[j];
    } else {  // q0 + (q1 - q0) * (i / segments)
      const double t = static_cast<double>(i) / segments_d;
      for (int j = 0; j < dof; ++j) q[j] = from[j] + delta[j] * t;
    }
  };
  double buf[kernel::kMaxLanes][kMaxDof];
  const double* lane[kernel::kMaxLanes];
  int count = 0;
  // One block of exact samples: the float kernel with the any-lane exit; a lane it finds in
  // collision by more than the float slack (sure bits) decides the block, else a flagged block is
  // decided in double, flagged lanes first (batch-only hits, within the float slack of contact,
  // are free there).
  auto block_hits = [&]() {
    const int width = block_width();
    for (int l = count; l < width; ++l) lane[l] = lane[count - 1];
    for (int l = 0; l < count; ++l) count_check();
    unsigned sure = 0;
    const unsigned bits = check_block_any(first_block ? narrow : isa, m.mf, lane, &sure);
    first_block = false;
    count = 0;
    if (bits == 0) return false;
    if (sure != 0) return true;  // beyond the float slack: check_one would say the same
    for (int pass = 0; pass < 2; ++pass)
      for (int l = 0; l < width; ++l)
        if ((((bits >> l) & 1u) != 0) == (pass == 0) && kernel::check_one(m.md, lane[l]))
          return true;
    return false;
  };
  auto add_sample = [&](long i) {  // true: a sample is in collision
    sample(i, buf[count]);
    lane[count] = buf[count];
    return ++count == block_width() && block_hits();
  };
  // Interval certificates: between samples c and i every sphere centre moves at most
  // |i - c| * D, D = sum_f lever_f |q1 - q0|_f / segments (lever_f bounds its distance from
  // joint f's axis). So centre sample c free with every radius inflated by h D certifies the
  // 2h + 1 samples around it (obstacle gaps shrink by <= h D, self-pair gaps by <= 2 h D); a
  // failed certificate only sends its samples to the exact check. Same verdict either way.
  long h = 0;
  double per_sample_m = 0.0;
  double frame_m[kernel::kMaxLinks];  // per frame: its share of per_sample_m
  if (m.certify && segments >= 16) {
    for (int f = 0; f < static_cast<int>(m.lever.size()); ++f) {
      frame_m[f] = 0.0;
      if (m.lever[static_cast<std::size_t>(f)] > 0)
        frame_m[f] = m.lever[static_cast<std::size_t>(f)] *
                     std::abs(q1[m.dof_index[static_cast<std::size_t>(f)]] -
                              q0[m.dof_index[static_cast<std::size_t>(f)]]) /
                     static_cast<double>(segments);
      per_sample_m += frame_m[f];
    }
    h = per_sample_m > 0 ? static_cast<long>(kCertifyInflation_m / per_sample_m) : segments;
    h = std::min({h, segments / 4, 256L});
  }
  // h = 1 (runs of 3 samples) pays already: at 0.005 rad a sample moves the spheres by ~1-2 cm,
  // and the free edges of a final re-check are certified a third at a time (the obstacle
  // pruning's spare is 2 cm).
  if (h >= 1) {
    kernel::ModelData<float> wide = m.mf;
    wide.inflate_m = static_cast<float>(static_cast<double>(h) * per_sample_m * (1 + 1e-6) + 1e-7);
    for (std::size_t p = 0; p < m.pair_frames.size(); ++p) {
      double rel = 0.0;
      for (std::uint64_t bits = m.pair_frames[p]; bits != 0; bits &= bits - 1)
        rel += frame_m[__builtin_ctzll(bits)];
      pair_inflate_[p] = static_cast<float>(static_cast<double>(h) * rel * (1 + 1e-6) + 1e-7);
    }
    wide.pair_inflate = pair_inflate_.data();
    const long w = 2 * h + 1;
    const long intervals = segments / w + 1;  // interval k: samples k w .. min(k w + 2h, n)
    double cbuf[kernel::kMaxLanes][kMaxDof];
    const double* clane[kernel::kMaxLanes];
    long ck[kernel::kMaxLanes];
    bool free_lane[kernel::kMaxLanes];
    int cn = 0;
    auto certify_block = [&]() {  // true: a sample is in collision
      for (int l = cn; l < W; ++l) clane[l] = clane[cn - 1];
      for (int l = 0; l < cn; ++l) count_check();
      bool hit_lane[kernel::kMaxLanes];
      check_batch(isa, wide, clane, W, hit_lane);
      for (int l = 0; l < cn; ++l) free_lane[l] = !hit_lane[l];
      const int n = cn;
      cn = 0;
      for (int l = 0; l < n; ++l) {
        if (free_lane[l]) continue;
        const long lo = ck[l] * w, hi = std::min(lo + 2 * h, segments);
        for (long i = lo; i <= hi; ++i)
          if (add_sample(i)) return true;
      }
      return false;
    };
    BisectionOrder order(intervals - 1);
    long k = 0;
    while (order.next(k)) {
      const long lo = k * w, hi = std::min(lo + 2 * h, segments);
      sample((lo + hi) / 2, cbuf[cn]);
      clane[cn] = cbuf[cn];
      ck[cn] = k;
      if (++cn == W && certify_block()) return false;
    }
    if (cn > 0 && certify_block()) return false;
    return count == 0 || !block_hits();
  }
  BisectionOrder order(segments <= 1 ? 1 : segments);
  long i = 0;
  while (order.next(i))
    if (add_sample(i)) return false;
  return count == 0 || !block_hits();
}

DistanceResult SpheresChecker::distance(const JointVector& q) {
  const Model& m = *model_;
  RECEDE_DEMAND(q.size() == m.dof, "spheres: q has the wrong size");
  std::vector<Pose> X(static_cast<std::size_t>(m.robot.num_links()));
  m.robot.forward_kinematics(q, X);
  const int S = static_cast<int>(m.sphere_link.size());
  std::vector<Vec> c(static_cast<std::size_t>(S));
  for (int k = 0; k < S; ++k) {
    const double* s = &m.d.sphere[4 * static_cast<std::size_t>(k)];
    c[static_cast<std::size_t>(k)] =
        X[static_cast<std::size_t>(m.sphere_link[static_cast<std::size_t>(k)])] *
        Vec(s[0], s[1], s[2]);
  }
  DistanceResult best;
  best.distance_m = std::numeric_limits<double>::infinity();
  auto consider = [&](double dist, int a, int b) {
    if (dist < best.distance_m) best = {dist, a, b};
  };
  for (int k = 0; k < S; ++k) {
    const Vec& x = c[static_cast<std::size_t>(k)];
    const double r = m.d.sphere[4 * static_cast<std::size_t>(k) + 3];
    for (std::size_t o = 0; o < m.sph_obs.size(); ++o) {
      const double* s = &m.d.sph[4 * o];
      consider((x - Vec(s[0], s[1], s[2])).norm() - s[3] - r, k, S + m.sph_obs[o]);
    }
    for (std::size_t o = 0; o < m.box_obs.size(); ++o)
      consider(box_sd(x, &m.d.box[15 * o]) - r, k, S + m.box_obs[o]);
    for (std::size_t o = 0; o < m.cyl_obs.size(); ++o)
      consider(cyl_sd(x, &m.d.cyl[8 * o]) - r, k, S + m.cyl_obs[o]);
    for (std::size_t o = 0; o < m.cap_obs.size(); ++o)
      consider(cap_sd(x, &m.d.cap[8 * o]) - r, k, S + m.cap_obs[o]);
  }
  for (std::size_t p = 0; p < m.self_pairs.size(); p += 2) {
    const int a = m.self_pairs[p], b = m.self_pairs[p + 1];
    for (int ka = m.sphere_begin[a]; ka < m.sphere_begin[a + 1]; ++ka)
      for (int kb = m.sphere_begin[b]; kb < m.sphere_begin[b + 1]; ++kb)
        consider((c[static_cast<std::size_t>(ka)] - c[static_cast<std::size_t>(kb)]).norm() -
                     m.d.sphere[4 * static_cast<std::size_t>(ka) + 3] -
                     m.d.sphere[4 * static_cast<std::size_t>(kb) + 3],
                 ka, kb);
  }
  if (!std::isfinite(best.distance_m)) best.distance_m = std::numeric_limits<double>::max();
  return best;
}

std::unique_ptr<CollisionChecker> SpheresChecker::clone() const {
  return std::unique_ptr<CollisionChecker>(new SpheresChecker(model_));
}

std::string SpheresChecker::body_name(int body) const {
  const int S = static_cast<int>(model_->sphere_link.size());
  if (body >= 0 && body < S) return model_->sphere_names[static_cast<std::size_t>(body)];
  if (body >= S && body < S + static_cast<int>(model_->obstacle_names.size()))
    return "obstacle:" + model_->obstacle_names[static_cast<std::size_t>(body - S)];
  return "<none>";
}

int SpheresChecker::num_spheres() const { return static_cast<int>(model_->sphere_link.size()); }
int SpheresChecker::num_self_pairs() const {
  return static_cast<int>(model_->self_pairs.size() / 2);
}
int SpheresChecker::num_obstacle_primitives() const {
  return static_cast<int>(model_->sph_obs.size() + model_->box_obs.size() + model_->cyl_obs.size() +
                          model_->cap_obs.size());
}
bool SpheresChecker::uses_avx2() const { return model_->isa != Isa::kPortable; }
int SpheresChecker::lanes() const { return model_->lanes; }

}  // namespace recede::collision
