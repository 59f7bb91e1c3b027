// Obstacle preparation: a mesh's surface as boxes (orientation groups, Sutherland-Hodgman
// clipping, subdivision, merging) and the scene's obstacles as the model's primitive arrays.
#include "obstacle_geometry.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include <recede/collision/mesh.hpp>

#include "src/octree_boxes.hpp"

namespace recede::collision {

using detail::Vec;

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

namespace detail {

void add_scene_obstacles(SpheresModel& m, const Scene& scene, const SpheresOptions& options) {
  int oi = 0;
  for (const Obstacle& o : scene.obstacles()) {
    m.obstacle_names.push_back(o.name);
    const Shape& s = o.shape;
    const Vec a = o.X_WO.R.col(2);
    switch (s.type) {
      case ShapeType::kSphere:
        push(m.d.sph, {o.X_WO.p.x(), o.X_WO.p.y(), o.X_WO.p.z(), s.radius});
        push(m.f.sph, {o.X_WO.p.x(), o.X_WO.p.y(), o.X_WO.p.z(), s.radius});
        m.sph_obs.push_back(oi);
        break;
      case ShapeType::kBox:
        m.add_box(o.X_WO, 0.5 * s.size, oi);
        break;
      case ShapeType::kCylinder:
      case ShapeType::kCapsule: {
        auto& dst_d = s.type == ShapeType::kCylinder ? m.d.cyl : m.d.cap;
        auto& dst_f = s.type == ShapeType::kCylinder ? m.f.cyl : m.f.cap;
        const std::initializer_list<double> v = {o.X_WO.p.x(), o.X_WO.p.y(),  o.X_WO.p.z(),
                                                 a.x(),        a.y(),         a.z(),
                                                 s.radius,     0.5 * s.length};
        push(dst_d, v);
        push(dst_f, v);
        (s.type == ShapeType::kCylinder ? m.cyl_obs : m.cap_obs).push_back(oi);
        break;
      }
      case ShapeType::kMesh: {  // boxes hugging the surface (mesh_surface_boxes), own frame
        const TriangleMesh mesh = load_mesh(s.file, s.scale);
        for (const auto& b : mesh_surface_boxes(mesh.vertices, mesh.triangles, options.mesh_voxel_m,
                                                options.mesh_slab_m)) {
          Pose X = o.X_WO;
          X.p = o.X_WO * Vec(0.5 * (b[0] + b[3]), 0.5 * (b[1] + b[4]), 0.5 * (b[2] + b[5]));
          m.add_box(X, Vec(0.5 * (b[3] - b[0]), 0.5 * (b[4] - b[1]), 0.5 * (b[5] - b[2])), oi);
        }
        break;
      }
      case ShapeType::kOctree:
        for (const OctreeLeaf& leaf : load_octree_leaves(s.file)) {
          Pose X = o.X_WO;
          X.p = o.X_WO * Vec(leaf.center[0], leaf.center[1], leaf.center[2]);
          m.add_box(X, Vec::Constant(0.5 * leaf.size_m), oi);
        }
        break;
    }
    ++oi;
  }
}

}  // namespace detail
}  // namespace recede::collision
