// GJK (distance, Ericson's closest-feature sub-algorithm) and EPA on fixed-size buffers.
#include "convex.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace recede::collision::convex {

Convex Convex::sphere(double radius_m) { return {Core::kPoint, Eigen::Vector3d::Zero(), radius_m}; }
Convex Convex::capsule(double radius_m, double length_m) {
  return {Core::kSegment, Eigen::Vector3d(0, 0, 0.5 * length_m), radius_m};
}
Convex Convex::box(const Eigen::Vector3d& size_m) { return {Core::kBox, 0.5 * size_m, 0.0}; }
Convex Convex::cylinder(double radius_m, double length_m) {
  return {Core::kCylinder, Eigen::Vector3d(radius_m, 0, 0.5 * length_m), 0.0};
}

namespace {

using V = Eigen::Vector3d;

constexpr double kTiny = 1e-12;    // [m] |v| below this: the cores overlap
constexpr double kRelTol = 1e-12;  // GJK: (|v|^2 - v.w) <= kRelTol |v|^2 -> converged
constexpr double kEpaTol = 1e-7;   // [m] EPA: support gain below this -> converged
constexpr int kGjkIterations = 96;
constexpr int kEpaVerts = 128;
constexpr int kEpaFaces = 512;
constexpr double kVisible = 1e-10;  // [m] EPA: a face sees w when w is this far above it

double sgn(double x) { return x >= 0 ? 1.0 : -1.0; }

V core_support(const Convex& s, const V& d) {
  switch (s.core) {
    case Convex::Core::kPoint:
      return V::Zero();
    case Convex::Core::kSegment:
      return {0, 0, sgn(d.z()) * s.half.z()};
    case Convex::Core::kBox:
      return {sgn(d.x()) * s.half.x(), sgn(d.y()) * s.half.y(), sgn(d.z()) * s.half.z()};
    case Convex::Core::kCylinder: {
      const double rxy = std::hypot(d.x(), d.y());
      V out(0, 0, sgn(d.z()) * s.half.z());
      if (rxy > kTiny) {
        out.x() = s.half.x() * d.x() / rxy;
        out.y() = s.half.x() * d.y() / rxy;
      }
      return out;
    }
  }
  return V::Zero();
}

bool flat_core(const Convex& s) {
  return s.core == Convex::Core::kPoint || s.core == Convex::Core::kSegment;
}

/// Support of the Minkowski difference of the cores, core(a) - core(b), in world direction d.
struct Difference {
  const Placed& a;
  const Placed& b;
  V operator()(const V& d) const {
    const V sa = a.R * core_support(*a.shape, a.R.transpose() * d) + a.p;
    const V sb = b.R * core_support(*b.shape, -(b.R.transpose() * d)) + b.p;
    return sa - sb;
  }
};

struct Simplex {
  std::array<V, 4> p;
  int n = 0;
};

// --- closest point of a simplex's hull to the origin; keeps only the supporting feature ---

V closest_segment(Simplex& s) {
  const V a = s.p[0], b = s.p[1];
  const V ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? -a.dot(ab) / len2 : 0.0;
  if (t <= 0) {
    s.n = 1;
    return a;
  }
  if (t >= 1) {
    s.p[0] = b;
    s.n = 1;
    return b;
  }
  return a + t * ab;
}

V closest_triangle(Simplex& s) {
  const V a = s.p[0], b = s.p[1], c = s.p[2];
  const V ab = b - a, ac = c - a;
  const double d1 = -ab.dot(a), d2 = -ac.dot(a);
  if (d1 <= 0 && d2 <= 0) {
    s.n = 1;
    return a;
  }
  const double d3 = -ab.dot(b), d4 = -ac.dot(b);
  if (d3 >= 0 && d4 <= d3) {
    s.p[0] = b;
    s.n = 1;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    s.n = 2;  // a, b
    return a + (d1 / (d1 - d3)) * ab;
  }
  const double d5 = -ab.dot(c), d6 = -ac.dot(c);
  if (d6 >= 0 && d5 <= d6) {
    s.p[0] = c;
    s.n = 1;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    s.p[1] = c;
    s.n = 2;  // a, c
    return a + (d2 / (d2 - d6)) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    s.p[0] = b;
    s.p[1] = c;
    s.n = 2;  // b, c
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double sum = va + vb + vc;
  if (!(std::abs(sum) > kTiny * kTiny)) {  // degenerate (collinear): best edge
    Simplex e1{{a, b}, 2}, e2{{a, c}, 2}, e3{{b, c}, 2};
    const V v1 = closest_segment(e1), v2 = closest_segment(e2), v3 = closest_segment(e3);
    const double n1 = v1.squaredNorm(), n2 = v2.squaredNorm(), n3 = v3.squaredNorm();
    if (n1 <= n2 && n1 <= n3) {
      s = e1;
      return v1;
    }
    if (n2 <= n3) {
      s = e2;
      return v2;
    }
    s = e3;
    return v3;
  }
  return a + (vb / sum) * ab + (vc / sum) * ac;
}

/// Returns the closest point; sets `inside` when the origin is inside the tetrahedron.
V closest_tetrahedron(Simplex& s, bool& inside) {
  const std::array<std::array<int, 4>, 4> faces = {
      {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}}};
  // A flat tetrahedron has no inside: its face-side tests are noise, so test every face.
  const double volume = (s.p[1] - s.p[0]).dot((s.p[2] - s.p[0]).cross(s.p[3] - s.p[0]));
  const double scale =
      (s.p[1] - s.p[0]).norm() + (s.p[2] - s.p[0]).norm() + (s.p[3] - s.p[0]).norm();
  const bool flat = !(std::abs(volume) > 1e-12 * scale * scale * scale);
  inside = !flat;
  double best = std::numeric_limits<double>::infinity();
  V best_v = V::Zero();
  Simplex best_s = s;
  for (const auto& f : faces) {
    const V a = s.p[f[0]], b = s.p[f[1]], c = s.p[f[2]], d = s.p[f[3]];
    const V n = (b - a).cross(c - a);
    const double side_origin = -n.dot(a), side_d = n.dot(d - a);
    if (!flat && side_origin * side_d > 0) continue;  // origin on the inner side of this face
    inside = false;
    Simplex t{{a, b, c}, 3};
    const V v = closest_triangle(t);
    if (v.squaredNorm() < best) {
      best = v.squaredNorm();
      best_v = v;
      best_s = t;
    }
  }
  if (!inside) s = best_s;
  return best_v;
}

struct GjkResult {
  double distance = 0.0;  ///< core distance (a lower bound when `separated_early`)
  bool overlap = false;
  Simplex simplex;
};

/// GJK on the cores. Stops early once the distance is known to exceed `above` or to be at most
/// `below` (pass +inf / -1 to compute it exactly).
GjkResult gjk(const Difference& M, double above, double below) {
  GjkResult r;
  Simplex& s = r.simplex;
  V v = (M.a.p - M.b.p);
  if (v.squaredNorm() < kTiny * kTiny) v = V::UnitX();
  s.p[0] = M(-v);
  s.n = 1;
  v = s.p[0];
  double prev = std::numeric_limits<double>::infinity();
  for (int it = 0; it < kGjkIterations; ++it) {
    const double vv = v.squaredNorm();
    if (vv <= kTiny * kTiny) {
      r.overlap = true;
      return r;
    }
    if (vv <= below * below && below >= 0) {
      r.distance = std::sqrt(vv);
      return r;
    }
    const V w = M(-v);
    const double vw = v.dot(w);  // every point x of the difference has x.v >= vw
    if (vw > 0 && vw * vw > above * above * vv) {
      r.distance = vw / std::sqrt(vv);
      return r;
    }
    if (vv - vw <= kRelTol * vv) break;
    bool repeated = false;
    for (int i = 0; i < s.n; ++i)
      repeated = repeated || (s.p[i] - w).squaredNorm() <= kTiny * kTiny;
    if (repeated) break;
    s.p[s.n++] = w;
    bool inside = false;
    switch (s.n) {
      case 2:
        v = closest_segment(s);
        break;
      case 3:
        v = closest_triangle(s);
        break;
      default:
        v = closest_tetrahedron(s, inside);
        break;
    }
    if (inside) {
      r.overlap = true;
      return r;
    }
    const double nv = v.squaredNorm();
    if (!(nv < prev)) break;  // no progress (numerical floor)
    prev = nv;
  }
  r.distance = v.norm();
  return r;
}

/// Unit vector orthogonal to u (u != 0).
V orthogonal(const V& u) {
  int axis = 0;  // the coordinate axis least aligned with u
  u.cwiseAbs().minCoeff(&axis);
  return u.cross(V::Unit(axis)).normalized();
}

struct Face {
  std::array<int, 3> v;
  V n;
  double dist;
  bool alive;
};

/// Penetration depth of the cores (the origin is inside their difference). Fixed-size buffers;
/// on overflow it returns the best bound found so far (a lower bound on the depth).
double epa(const Difference& M, Simplex s) {
  std::array<V, kEpaVerts> P;
  P.fill(V::Zero());  // (quiets -Wmaybe-uninitialized; negligible next to EPA's iterations)
  int np = 0;
  for (int i = 0; i < s.n; ++i) P[np++] = s.p[i];
  if (np == 1) return 0.0;  // the origin is a support point: on the boundary
  if (np == 2) {            // grow the segment to a triangle
    const V u = P[1] - P[0];
    if (u.squaredNorm() < kTiny * kTiny) return 0.0;
    const V e1 = orthogonal(u), e2 = u.normalized().cross(e1);
    double best = 0.0;
    V best_p = V::Zero();
    for (const V& d : {e1, V(-e1), e2, V(-e2)}) {
      const V p = M(d);
      const double off = (p - P[0]).cross(u).norm() / u.norm();
      if (off > best) best = off, best_p = p;
    }
    if (best < 1e-9) return 0.0;  // the difference is a segment
    P[np++] = best_p;
  }
  {  // grow the triangle to a tetrahedron
    V n = (P[1] - P[0]).cross(P[2] - P[0]);
    if (n.squaredNorm() < kTiny * kTiny) return 0.0;
    n.normalize();
    if (np == 3) {
      const V p1 = M(n), p2 = M(-n);
      const double o1 = std::abs(n.dot(p1 - P[0])), o2 = std::abs(n.dot(p2 - P[0]));
      if (std::max(o1, o2) < 1e-9) return 0.0;  // the difference is flat
      P[np++] = o1 >= o2 ? p1 : p2;
    }
  }
  std::array<Face, kEpaFaces> F;
  int nf = 0;
  auto make_face = [&](int a, int b, int c) {
    Face f{
        {a, b, c}, (P[b] - P[a]).cross(P[c] - P[a]), std::numeric_limits<double>::infinity(), true};
    const double len = f.n.norm();
    if (len > kTiny * kTiny) {
      f.n /= len;
      f.dist = f.n.dot(P[a]);
    } else {
      f.n.setZero();
    }
    F[nf++] = f;
  };
  const std::array<std::array<int, 4>, 4> tet = {
      {{0, 1, 2, 3}, {0, 3, 1, 2}, {0, 2, 3, 1}, {1, 3, 2, 0}}};
  for (const auto& t : tet) {
    int a = t[0], b = t[1], c = t[2];
    if ((P[b] - P[a]).cross(P[c] - P[a]).dot(P[t[3]] - P[a]) > 0) std::swap(b, c);
    make_face(a, b, c);
  }
  std::array<std::array<int, 2>, kEpaFaces> edges;
  double best = 0.0;
  for (int it = 0; it < 4 * kEpaVerts; ++it) {
    int fi = -1;
    for (int i = 0; i < nf; ++i)
      if (F[i].alive && (fi < 0 || F[i].dist < F[fi].dist)) fi = i;
    if (fi < 0) return best;
    const Face f = F[fi];
    best = std::max(0.0, f.dist);
    const V w = M(f.n);
    if (f.n.dot(w) - f.dist <= kEpaTol || np == kEpaVerts) return best;
    const int iw = np;
    P[np++] = w;
    // Remove the faces w sees, flooding from the closest one over shared edges, so the removed
    // set is connected and its boundary (the horizon) a closed loop even where nearly coplanar
    // faces (cylinder caps, box sides) make the visibility test ambiguous.
    int ne = 0;
    std::array<int, kEpaFaces> stack;
    int ns = 0;
    F[fi].alive = false;
    stack[ns++] = fi;
    while (ns > 0) {
      const Face& d = F[stack[--ns]];
      for (int e = 0; e < 3; ++e) {
        const int a = d.v[e], b = d.v[(e + 1) % 3];
        int nb = -1;  // the live face across edge a-b (it holds b-a)
        for (int i = 0; i < nf && nb < 0; ++i) {
          if (!F[i].alive) continue;
          for (int k = 0; k < 3; ++k)
            if (F[i].v[k] == b && F[i].v[(k + 1) % 3] == a) nb = i;
        }
        if (nb >= 0 && F[nb].n.dot(w - P[F[nb].v[0]]) > kVisible) {
          F[nb].alive = false;
          stack[ns++] = nb;
        } else if (nb >= 0) {
          edges[ne++] = {a, b};  // at most one per removed-face edge: bounded by the stack
          if (ne == kEpaFaces) return best;
        }
        // nb < 0: the face across was removed already in this flood; not a horizon edge
      }
    }
    // Compact the face list before adding the new faces.
    int k = 0;
    for (int i = 0; i < nf; ++i)
      if (F[i].alive) F[k++] = F[i];
    nf = k;
    if (nf + ne > kEpaFaces) return best;
    for (int e = 0; e < ne; ++e) make_face(edges[e][0], edges[e][1], iw);
  }
  return best;
}

}  // namespace

bool intersect(const Placed& a, const Placed& b, double extra_m) {
  const double threshold = a.shape->margin_m + b.shape->margin_m + extra_m;
  const GjkResult r = gjk(Difference{a, b}, threshold, threshold);
  return r.overlap || r.distance <= threshold;
}

double signed_distance(const Placed& a, const Placed& b) {
  const double margin = a.shape->margin_m + b.shape->margin_m;
  const Difference M{a, b};
  const GjkResult r = gjk(M, std::numeric_limits<double>::infinity(), -1.0);
  if (!r.overlap) return r.distance - margin;
  if (flat_core(*a.shape) && flat_core(*b.shape)) return -margin;
  return -(epa(M, r.simplex) + margin);
}

}  // namespace recede::collision::convex
