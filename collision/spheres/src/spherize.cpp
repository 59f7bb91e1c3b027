// Spherizer: surface elements, k-centre style fits along the principal axis, greedy budget;
// or an excess-bounded greedy set cover over interior-grid and surface candidate centres.
#include "recede/collision/spherize.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include <recede/collision/mesh.hpp>
#include <recede/error.hpp>
#include <recede/robot_model.hpp>

namespace recede::collision {
namespace {

using Vec = Eigen::Vector3d;

// Throws std::length_error when `more` elements would take `out` beyond the per-link limit.
void need_room(const std::vector<SurfaceElement>& out, double more, const SpherizeOptions& o) {
  if (static_cast<double>(out.size()) + more > static_cast<double>(o.max_elements_per_link))
    throw std::length_error("more than " + std::to_string(o.max_elements_per_link) +
                            " surface elements");
}

// Longest-edge bisection until every edge is <= o.element_size_m (sub-triangles stay in the same
// plane, so the parent's margin still bounds the true surface).
void add_triangle(const Vec& a, const Vec& b, const Vec& c, double margin, const SpherizeOptions& o,
                  std::vector<SurfaceElement>& out, int depth = 0) {
  const double ab = (a - b).norm(), bc = (b - c).norm(), ca = (c - a).norm();
  if (std::max({ab, bc, ca}) <= o.element_size_m || depth >= 24) {
    need_room(out, 1.0, o);
    out.push_back({{a, b, c}, margin});
    return;
  }
  if (ab >= bc && ab >= ca) {
    const Vec m = 0.5 * (a + b);
    add_triangle(a, m, c, margin, o, out, depth + 1);
    add_triangle(m, b, c, margin, o, out, depth + 1);
  } else if (bc >= ca) {
    const Vec m = 0.5 * (b + c);
    add_triangle(a, b, m, margin, o, out, depth + 1);
    add_triangle(a, m, c, margin, o, out, depth + 1);
  } else {
    const Vec m = 0.5 * (c + a);
    add_triangle(a, b, m, margin, o, out, depth + 1);
    add_triangle(m, b, c, margin, o, out, depth + 1);
  }
}

double circumradius(const Vec& a, const Vec& b, const Vec& c) {
  const double area2 = (b - a).cross(c - a).norm();  // twice the area
  const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();
  if (area2 <= 1e-300) return 0.5 * std::max({la, lb, lc});
  return la * lb * lc / (2.0 * area2);
}

// Cylinder side (and caps) tessellated with n inscribed rim points: the true surface lies within
// the sagitta R (1 - cos(pi/n)) of the flat pieces (radial / perpendicular projection).
void cylinder_elements(const Pose& X, double R, double L, bool caps, const SpherizeOptions& o,
                       std::vector<SurfaceElement>& out) {
  const double ratio = std::clamp(1.0 - o.chord_tolerance_m / R, -1.0, 1.0);
  const double steps = std::max(8.0, std::ceil(M_PI / std::acos(ratio)));
  need_room(out, 4.0 * steps, o);
  const int n = static_cast<int>(steps);
  const double sagitta = R * (1.0 - std::cos(M_PI / n));
  const double hz = 0.5 * L;
  auto rim = [&](int i, double z) {
    const double t = 2.0 * M_PI * i / n;
    return X * Vec(R * std::cos(t), R * std::sin(t), z);
  };
  for (int i = 0; i < n; ++i) {
    const Vec a0 = rim(i, -hz), b0 = rim(i + 1, -hz), a1 = rim(i, hz), b1 = rim(i + 1, hz);
    add_triangle(a0, b0, b1, sagitta, o, out);
    add_triangle(a0, b1, a1, sagitta, o, out);
    if (caps) {
      add_triangle(X * Vec(0, 0, -hz), b0, a0, sagitta, o, out);
      add_triangle(X * Vec(0, 0, hz), a1, b1, sagitta, o, out);
    }
  }
}

// Sphere as a cube-sphere: flat triangles with vertices on the sphere; each spherical patch is
// the radial projection of its triangle, within R - sqrt(R^2 - rho^2) of it (rho circumradius).
void sphere_elements(const Vec& centre, double R, const SpherizeOptions& o,
                     std::vector<SurfaceElement>& out) {
  const double edge = std::min(o.element_size_m, std::sqrt(2.0 * R * o.chord_tolerance_m) * 1.5);
  const double steps = std::max(2.0, std::ceil(R * M_PI / 2.0 / edge));
  need_room(out, 12.0 * steps * steps, o);
  const int m = static_cast<int>(steps);
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;
    const double sign = face % 2 == 0 ? 1.0 : -1.0;
    auto point = [&](int i, int j) {
      Vec p;
      const double u = -1.0 + 2.0 * i / m, v = -1.0 + 2.0 * j / m;
      p[axis] = sign;
      p[(axis + 1) % 3] = u;
      p[(axis + 2) % 3] = v;
      return Vec(centre + R * p.normalized());
    };
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        const Vec a = point(i, j), b = point(i + 1, j), c = point(i + 1, j + 1),
                  d = point(i, j + 1);
        for (const auto& t : {std::array<Vec, 3>{a, b, c}, std::array<Vec, 3>{a, c, d}}) {
          const double rho = std::min(circumradius(t[0], t[1], t[2]), R);
          out.push_back({t, R - std::sqrt(std::max(R * R - rho * rho, 0.0)) + 1e-12});
        }
      }
  }
}

void box_elements(const Pose& X, const Vec& size, const SpherizeOptions& o,
                  std::vector<SurfaceElement>& out) {
  const Vec h = 0.5 * size;
  auto corner = [&](int i) {
    return X * Vec(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  };
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    add_triangle(corner(f[0]), corner(f[1]), corner(f[2]), 0.0, o, out);
    add_triangle(corner(f[0]), corner(f[2]), corner(f[3]), 0.0, o, out);
  }
}

// ----------------------------------------------------------------------------- fitting
struct Fit {
  std::vector<Sphere> spheres;
  double objective = std::numeric_limits<double>::infinity();  // excess volume estimate [m^3]
};

struct Overapprox {
  double max_m = 0.0;
  double excess_m3 = 0.0;  // integral over the union's boundary of the distance to the surface
};

// One link's spheres and its report row (both fit methods).
void append_link(SpherizeResult& r, const std::string& link, const std::vector<Sphere>& spheres,
                 int elements, const Overapprox& ov, double target_excess_m) {
  LinkReport rep;
  rep.link = link;
  rep.spheres = static_cast<int>(spheres.size());
  rep.elements = elements;
  rep.target_excess_m = target_excess_m;
  for (const auto& s : spheres) rep.max_radius_m = std::max(rep.max_radius_m, s.radius_m);
  rep.max_overapprox_m = ov.max_m;
  rep.excess_volume_m3 = ov.excess_m3;
  LinkSphereSet set;
  set.link = link;
  set.spheres = spheres;
  r.model.links.push_back(std::move(set));
  r.report.push_back(rep);
}

double requirement(const SurfaceElement& e, const Vec& c) {
  return std::sqrt(std::max({(e.v[0] - c).squaredNorm(), (e.v[1] - c).squaredNorm(),
                             (e.v[2] - c).squaredNorm()})) +
         e.margin_m;
}

// Approximate minimum enclosing ball centre (Badoiu-Clarkson) of the given points.
Vec enclosing_centre(const std::vector<const Vec*>& pts, int iterations) {
  Vec c = Vec::Zero();
  for (const Vec* p : pts) c += *p;
  c /= static_cast<double>(pts.size());
  for (int t = 1; t <= iterations; ++t) {
    double best = -1.0;
    const Vec* far = pts.front();
    for (const Vec* p : pts) {
      const double d = (*p - c).squaredNorm();
      if (d > best) best = d, far = p;
    }
    c += (*far - c) / (t + 1.0);
  }
  return c;
}

// Radii from an exact assignment of every element (coverage by construction), then two pruning
// passes: an element goes to the sphere that already covers it with the most room, radii shrink.
std::vector<Sphere> finalize(const std::vector<SurfaceElement>& E,
                             const std::vector<Vec>& centres) {
  const std::size_t k = centres.size();
  std::vector<double> r(k, 0.0);
  std::vector<std::size_t> owner(E.size());
  for (std::size_t i = 0; i < E.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < k; ++j) {
      const double q = requirement(E[i], centres[j]);
      if (q < best) best = q, owner[i] = j;
    }
    r[owner[i]] = std::max(r[owner[i]], best);
  }
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<double> nr(k, 0.0);
    for (std::size_t i = 0; i < E.size(); ++i) {
      // Among the spheres that cover it now, the one where it lies deepest: every sphere can
      // shrink where its neighbours already cover its rim.
      std::size_t best_j = owner[i];
      double best_q = requirement(E[i], centres[owner[i]]);
      double best_room = r[best_j] - best_q;
      for (std::size_t j = 0; j < k; ++j) {
        const double q = requirement(E[i], centres[j]);
        if (q <= r[j] && r[j] - q > best_room) best_room = r[j] - q, best_j = j, best_q = q;
      }
      owner[i] = best_j;
      nr[best_j] = std::max(nr[best_j], best_q);
    }
    r = nr;
  }
  std::vector<Sphere> out;
  for (std::size_t j = 0; j < k; ++j)
    if (r[j] > 0.0) out.push_back({centres[j], r[j]});
  return out;
}

std::vector<Vec> fibonacci_directions(int n) {
  std::vector<Vec> d;
  const double g = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(std::max(0.0, 1.0 - z * z));
    d.emplace_back(r * std::cos(g * i), r * std::sin(g * i), z);
  }
  return d;
}

// Over the union's boundary samples: the max distance to the nearest surface sample, and that
// distance integrated over the boundary (area per sample 4 pi r^2 / directions): a proxy of the
// excess volume the spheres add.
Overapprox overapprox(const std::vector<Sphere>& S, const std::vector<Vec>& surface,
                      int directions) {
  const auto dirs = fibonacci_directions(directions);
  Overapprox out;
  for (std::size_t j = 0; j < S.size(); ++j) {
    const double area = 4.0 * M_PI * S[j].radius_m * S[j].radius_m / directions;
    for (const Vec& d : dirs) {
      const Vec x = S[j].center_L + S[j].radius_m * d;
      bool inside = false;
      for (std::size_t o = 0; o < S.size() && !inside; ++o)
        inside = o != j && (x - S[o].center_L).norm() < S[o].radius_m - 1e-9;
      if (inside) continue;
      double best = std::numeric_limits<double>::infinity();
      for (const Vec& p : surface) best = std::min(best, (x - p).squaredNorm());
      out.max_m = std::max(out.max_m, std::sqrt(best));
      out.excess_m3 += std::sqrt(best) * area;
    }
  }
  return out;
}

std::vector<Vec> subsample_vertices(const std::vector<SurfaceElement>& E, std::size_t max_points) {
  std::vector<Vec> pts;
  const std::size_t total = 3 * E.size();
  const std::size_t stride = std::max<std::size_t>(1, total / max_points);
  for (std::size_t i = 0; i < total; i += stride) pts.push_back(E[i / 3].v[i % 3]);
  return pts;
}

class LinkFitter {
 public:
  LinkFitter(std::vector<SurfaceElement> elements, const SpherizeOptions& o)
      : E_(std::move(elements)), o_(o) {
    const std::size_t stride = std::max<std::size_t>(1, E_.size() / 1500);
    for (std::size_t i = 0; i < E_.size(); i += stride) sub_.push_back(&E_[i]);
    eval_ = subsample_vertices(E_, 2500);
    // Principal axis of the element centroids (power iteration on the covariance).
    mean_.setZero();
    for (const auto* e : sub_) mean_ += centroid(*e);
    mean_ /= static_cast<double>(sub_.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto* e : sub_) {
      const Vec d = centroid(*e) - mean_;
      C += d * d.transpose();
    }
    axis_ = Vec(1, 0.7, 0.3).normalized();
    for (int i = 0; i < 100; ++i) {
      const Vec n = C * axis_;
      if (n.norm() < 1e-300) break;
      axis_ = n.normalized();
    }
  }

  const std::vector<SurfaceElement>& elements() const { return E_; }

  Fit fit(int k) const {
    Fit best;
    for (int init = 0; init < 2; ++init) {
      std::vector<Vec> c = init == 0 ? axis_init(k) : farthest_init(k);
      lloyd(c);
      Fit f;
      f.spheres = finalize(E_, c);
      f.objective = overapprox(f.spheres, eval_, 64).excess_m3;
      if (f.objective < best.objective) best = std::move(f);
    }
    return best;
  }

  Overapprox report_overapprox(const std::vector<Sphere>& S) const {
    return overapprox(S, subsample_vertices(E_, 20000), 200);
  }

 private:
  static Vec centroid(const SurfaceElement& e) { return (e.v[0] + e.v[1] + e.v[2]) / 3.0; }

  std::vector<Vec> axis_init(int k) const {
    std::vector<std::pair<double, const SurfaceElement*>> t;
    for (const auto* e : sub_) t.emplace_back(axis_.dot(centroid(*e) - mean_), e);
    std::sort(t.begin(), t.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Vec> c;
    for (int j = 0; j < k; ++j) {
      const std::size_t b = t.size() * static_cast<std::size_t>(j) / static_cast<std::size_t>(k);
      const std::size_t e =
          t.size() * static_cast<std::size_t>(j + 1) / static_cast<std::size_t>(k);
      Vec m = Vec::Zero();
      for (std::size_t i = b; i < e; ++i) m += centroid(*t[i].second);
      c.push_back(e > b ? Vec(m / static_cast<double>(e - b)) : mean_);
    }
    return c;
  }

  std::vector<Vec> farthest_init(int k) const {
    std::vector<Vec> c;
    std::vector<double> d(sub_.size(), std::numeric_limits<double>::infinity());
    Vec next = mean_;
    double far = -1.0;
    for (const auto* e : sub_)
      if ((centroid(*e) - mean_).squaredNorm() > far)
        far = (centroid(*e) - mean_).squaredNorm(), next = centroid(*e);
    for (int j = 0; j < k; ++j) {
      c.push_back(next);
      far = -1.0;
      for (std::size_t i = 0; i < sub_.size(); ++i) {
        d[i] = std::min(d[i], (centroid(*sub_[i]) - c.back()).squaredNorm());
        if (d[i] > far) far = d[i], next = centroid(*sub_[i]);
      }
    }
    return c;
  }

  void lloyd(std::vector<Vec>& c) const {
    const std::size_t k = c.size();
    std::vector<std::vector<const Vec*>> members(k);
    for (int it = 0; it < o_.iterations; ++it) {
      for (auto& m : members) m.clear();
      for (const auto* e : sub_) {
        std::size_t best_j = 0;
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; j < k; ++j) {
          const double q = requirement(*e, c[j]);
          if (q < best) best = q, best_j = j;
        }
        for (const Vec& v : e->v) members[best_j].push_back(&v);
      }
      for (std::size_t j = 0; j < k; ++j)
        if (!members[j].empty()) c[j] = enclosing_centre(members[j], 120);
    }
  }

  std::vector<SurfaceElement> E_;
  SpherizeOptions o_;
  std::vector<const SurfaceElement*> sub_;
  std::vector<Vec> eval_;
  Vec mean_, axis_;
};

// ----------------------------------------------------------------------------- cover
// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
Vec closest_on_triangle(const Vec& p, const Vec& a, const Vec& b, const Vec& c) {
  const Vec ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + d1 / (d1 - d3) * ab;
  const Vec cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) {  // degenerate: the nearest vertex (an upper bound on the distance)
    const double da = ap.squaredNorm(), db = bp.squaredNorm(), dc = cp.squaredNorm();
    return da <= db && da <= dc ? a : (db <= dc ? b : c);
  }
  return a + ab * (vb / sum) + ac * (vc / sum);
}

// Does the ray o + t d (t > 0) cross triangle abc (Moller-Trumbore)?
bool ray_crosses(const Vec& o, const Vec& d, const SurfaceElement& e) {
  const Vec e1 = e.v[1] - e.v[0], e2 = e.v[2] - e.v[0];
  const Vec p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-18) return false;
  const double inv = 1.0 / det;
  const Vec s = o - e.v[0];
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vec q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  return e2.dot(q) * inv > 0.0;
}

// Signed solid angle of triangle e seen from p (Van Oosterom-Strackee) [sr].
double solid_angle(const Vec& p, const SurfaceElement& e) {
  const Vec a = e.v[0] - p, b = e.v[1] - p, c = e.v[2] - p;
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double num = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(num, den);
}

// Centre of the minimum enclosing ball of a triangle's vertices: the circumcentre of an acute
// triangle, the midpoint of the longest edge otherwise.
Vec enclosing_ball_centre(const SurfaceElement& e) {
  const Vec &a = e.v[0], &b = e.v[1], &c = e.v[2];
  const Vec ab = b - a, ac = c - a, bc = c - b;
  if (ab.dot(ac) <= 0.0) return 0.5 * (b + c);
  if ((-ab).dot(bc) <= 0.0) return 0.5 * (a + c);
  if ((-ac).dot(-bc) <= 0.0) return 0.5 * (a + b);
  const Vec n = ab.cross(ac);
  const double n2 = n.squaredNorm();
  if (!(n2 > 1e-300)) return (a + b + c) / 3.0;
  return a + (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2.0 * n2);
}

// One closed piece of a link's surface, unsubdivided. winding: also require the generalised
// winding number (meshes: consistently oriented, maybe with cracks or holes); the primitives'
// tessellations are watertight but not consistently oriented, so parity alone decides there.
struct CoarseSurface {
  std::vector<SurfaceElement> tris;
  bool winding = false;
};

struct Candidate {
  Vec c;
  double d = 0.0;         // interior: distance to the surface of the geometry it lies in [m]
  double own = 0.0;       // surface: the covering radius of its own element [m]
  bool interior = false;  // interior: radius d + E; surface: max(E, own)
};

class LinkCover {
 public:
  // fine: the link's surface elements (what must be covered). coarse: per collision geometry,
  // the same surface unsubdivided (mesh triangles as loaded), for the inside test and the
  // distance d (the union of the pieces is the same surface, so d is the same). Parity and
  // winding are per geometry, so overlapping closed geometries do not cancel.
  LinkCover(std::vector<SurfaceElement> fine, const std::vector<CoarseSurface>& coarse,
            const SpherizeOptions& o)
      : E_(std::move(fine)) {
    Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto& e : E_) {
      area_.push_back(0.5 * (e.v[1] - e.v[0]).cross(e.v[2] - e.v[0]).norm() + 1e-12);
      const Vec m = (e.v[0] + e.v[1] + e.v[2]) / 3.0;
      centroid_.push_back(m);
      for (const Vec& v : e.v) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    }
    // Element centroids hashed into cells (the covering query visits the cells of a ball's box).
    lo_ = lo;
    cell_ = std::max(0.01, (hi - lo).maxCoeff() / 60.0);
    cells_n_ = ((hi - lo) / cell_).array().floor().cast<int>() + 1;
    cells_.assign(static_cast<std::size_t>(cells_n_.prod()), {});
    for (std::size_t i = 0; i < E_.size(); ++i)
      cells_[cell_index(cell_of(centroid_[i]))].push_back(static_cast<int>(i));
    // Surface candidates: every element's enclosing-ball centre.
    for (const auto& e : E_) {
      Candidate k;
      k.c = enclosing_ball_centre(e);
      k.own = requirement(e, k.c);
      cand_.push_back(k);
    }
    // Interior candidates: a regular grid over the bounding box, kept where a majority of three
    // parity rays AND the generalised winding number (|w| > 1/2, robust to holes and cracks in
    // open meshes such as the reference link6) say inside some geometry.
    const Vec ext = hi - lo;
    double h = std::min(o.grid_m, ext.minCoeff() / 6.0);
    if (!(h > 1e-4)) h = std::max(o.grid_m, 1e-4);
    while ((ext / h).array().ceil().prod() > 2e5) h *= 1.1;
    const Eigen::Vector3i n = (ext / h).array().ceil().cast<int>().max(1);
    const Vec start = lo + 0.5 * (ext - h * (n.cast<double>() - Vec::Ones()));
    const std::array<Vec, 3> rays = {Vec(0.5773, 0.2113, 0.7887).normalized(),
                                     Vec(-0.6180, 0.7071, -0.3437).normalized(),
                                     Vec(0.1919, -0.8765, 0.4413).normalized()};
    for (int i = 0; i < n.x(); ++i)
      for (int j = 0; j < n.y(); ++j)
        for (int l = 0; l < n.z(); ++l) {
          const Vec p = start + h * Vec(i, j, l);
          double d = -1.0;
          for (const auto& piece : coarse) {
            const auto& tris = piece.tris;
            int votes = 0;
            for (const Vec& r : rays) {
              int crossings = 0;
              for (const auto& t : tris) crossings += ray_crosses(p, r, t);
              votes += crossings % 2;
            }
            if (votes < 2) continue;
            if (piece.winding) {
              double w = 0.0;
              for (const auto& t : tris) w += solid_angle(p, t);
              if (std::abs(w) < 2.0 * M_PI) continue;  // |w / 4 pi| < 1/2
            }
            double best = std::numeric_limits<double>::infinity();
            for (const auto& t : tris)
              best = std::min(best, (p - closest_on_triangle(p, t.v[0], t.v[1], t.v[2])).norm());
            d = std::max(d, best);
          }
          if (d < 0.0) continue;
          Candidate k;
          k.c = p;
          k.d = d;
          k.interior = true;
          cand_.push_back(k);
        }
  }

  const std::vector<SurfaceElement>& elements() const { return E_; }
  int interior_candidates() const {
    return static_cast<int>(
        std::count_if(cand_.begin(), cand_.end(), [](const Candidate& k) { return k.interior; }));
  }

  std::vector<Sphere> fit(double excess_m) const {
    const std::size_t ne = E_.size(), nc = cand_.size();
    std::vector<double> R(nc);
    std::vector<std::vector<int>> covers(nc);
    for (std::size_t j = 0; j < nc; ++j) {
      const Candidate& k = cand_[j];
      R[j] = k.interior ? k.d + excess_m : std::max(excess_m, k.own);
      const double r2 = R[j] * R[j];
      // requirement >= distance to the centroid (a convex combination of the vertices).
      const Eigen::Vector3i a = cell_of(k.c - Vec::Constant(R[j])),
                            b = cell_of(k.c + Vec::Constant(R[j]));
      for (int x = a.x(); x <= b.x(); ++x)
        for (int y = a.y(); y <= b.y(); ++y)
          for (int z = a.z(); z <= b.z(); ++z)
            for (int i : cells_[cell_index({x, y, z})])
              if ((centroid_[static_cast<std::size_t>(i)] - k.c).squaredNorm() <= r2 &&
                  requirement(E_[static_cast<std::size_t>(i)], k.c) <= R[j])
                covers[j].push_back(i);
    }
    // Greedy weighted set cover (lazy: a candidate's gain only decreases).
    std::vector<char> covered(ne, 0);
    std::size_t n_covered = 0;
    auto gain = [&](std::size_t j) {
      double g = 0.0;
      for (int i : covers[j])
        if (!covered[static_cast<std::size_t>(i)]) g += area_[static_cast<std::size_t>(i)];
      return g;
    };
    std::priority_queue<std::pair<double, std::size_t>> pq;
    for (std::size_t j = 0; j < nc; ++j)
      if (!covers[j].empty()) pq.emplace(gain(j), j);
    std::vector<std::size_t> sel;  // chosen candidates
    while (n_covered < ne && !pq.empty()) {
      const auto [g_old, j] = pq.top();
      pq.pop();
      const double g = gain(j);
      if (g <= 0.0) continue;
      if (!pq.empty() && g < pq.top().first) {
        pq.emplace(g, j);
        continue;
      }
      sel.push_back(j);
      for (int i : covers[j])
        if (!covered[static_cast<std::size_t>(i)])
          covered[static_cast<std::size_t>(i)] = 1, ++n_covered;
    }
    // Any element no candidate covers gets its own ball (kept as is).
    std::vector<Vec> centres;
    std::vector<double> radii;
    for (std::size_t i = 0; i < ne; ++i)
      if (!covered[i]) {
        centres.push_back(enclosing_ball_centre(E_[i]));
        radii.push_back(requirement(E_[i], centres.back()));
        covered[i] = 1;
      }
    std::vector<int> count(ne, 0);
    for (std::size_t j : sel)
      for (int i : covers[j]) ++count[static_cast<std::size_t>(i)];
    // Pruning: drop (latest first) a sphere whose elements all lie in another kept sphere.
    auto prune = [&] {
      for (std::size_t t = sel.size(); t-- > 0;) {
        const auto& l = covers[sel[t]];
        if (!std::all_of(l.begin(), l.end(),
                         [&](int i) { return count[static_cast<std::size_t>(i)] >= 2; }))
          continue;
        for (int i : l) --count[static_cast<std::size_t>(i)];
        sel.erase(sel.begin() + static_cast<std::ptrdiff_t>(t));
      }
    };
    prune();
    // Merging: two chosen spheres whose exclusive elements one other candidate covers are
    // replaced by it (repeated until no pair merges).
    for (auto& l : covers) std::sort(l.begin(), l.end());
    std::vector<std::vector<int>> inverse(ne);
    for (std::size_t j = 0; j < nc; ++j)
      for (int i : covers[j]) inverse[static_cast<std::size_t>(i)].push_back(static_cast<int>(j));
    auto has = [&](std::size_t j, int i) {
      return std::binary_search(covers[j].begin(), covers[j].end(), i);
    };
    for (bool merged = true; merged;) {
      merged = false;
      for (std::size_t p = 0; p < sel.size() && !merged; ++p)
        for (std::size_t q = p + 1; q < sel.size() && !merged; ++q) {
          const std::size_t jp = sel[p], jq = sel[q];
          if ((cand_[jp].c - cand_[jq].c).norm() > 2.0 * (R[jp] + R[jq])) continue;
          std::vector<int> U;
          for (int i : covers[jp])
            if (count[static_cast<std::size_t>(i)] - 1 - has(jq, i) == 0) U.push_back(i);
          for (int i : covers[jq])
            if (count[static_cast<std::size_t>(i)] - 1 - has(jp, i) == 0) U.push_back(i);
          if (U.empty()) continue;
          const int i0 = *std::min_element(U.begin(), U.end(), [&](int x, int y) {
            return inverse[static_cast<std::size_t>(x)].size() <
                   inverse[static_cast<std::size_t>(y)].size();
          });
          for (int c : inverse[static_cast<std::size_t>(i0)]) {
            const auto jc = static_cast<std::size_t>(c);
            if (jc == jp || jc == jq) continue;
            if (!std::all_of(U.begin(), U.end(), [&](int i) { return has(jc, i); })) continue;
            for (int i : covers[jp]) --count[static_cast<std::size_t>(i)];
            for (int i : covers[jq]) --count[static_cast<std::size_t>(i)];
            for (int i : covers[jc]) ++count[static_cast<std::size_t>(i)];
            sel.erase(sel.begin() + static_cast<std::ptrdiff_t>(q));
            sel[p] = jc;
            merged = true;
            break;
          }
        }
      if (merged) prune();
    }
    for (std::size_t j : sel) {
      centres.push_back(cand_[j].c);
      radii.push_back(R[j]);
    }
    const std::size_t k = centres.size();
    std::vector<char> keep(k, 1);
    // Shrink: each element goes to the kept sphere (covering it at the current radii) where it
    // lies deepest; radii become the max need of their elements. Coverage holds at every pass
    // (an element's sphere never shrinks below its need).
    std::vector<double> r(k, 0.0);
    for (std::size_t j = 0; j < k; ++j) r[j] = keep[j] ? radii[j] : -1.0;
    for (int pass = 0; pass < 3; ++pass) {
      std::vector<double> nr(k, -1.0);
      for (std::size_t i = 0; i < ne; ++i) {
        std::size_t best_j = k;
        double best_room = -std::numeric_limits<double>::infinity(), best_q = 0.0;
        for (std::size_t j = 0; j < k; ++j) {
          if (r[j] < 0.0) continue;
          const double q = requirement(E_[i], centres[j]);
          if (q <= r[j] && r[j] - q > best_room) best_room = r[j] - q, best_j = j, best_q = q;
        }
        if (best_j == k)  // cannot happen (the cover holds); stay safe: grow the nearest
          throw std::logic_error("spherize cover: element lost its sphere");
        nr[best_j] = std::max(nr[best_j], best_q);
      }
      r = nr;
    }
    std::vector<Sphere> out;
    for (std::size_t j = 0; j < k; ++j)
      if (r[j] >= 0.0) out.push_back({centres[j], std::max(r[j], 1e-9)});
    return out;
  }

 private:
  Eigen::Vector3i cell_of(const Vec& p) const {
    const Eigen::Vector3i c = ((p - lo_) / cell_).array().floor().cast<int>();
    return c.cwiseMax(0).cwiseMin(cells_n_ - Eigen::Vector3i::Ones());
  }
  std::size_t cell_index(const Eigen::Vector3i& c) const {
    return static_cast<std::size_t>((c.x() * cells_n_.y() + c.y()) * cells_n_.z() + c.z());
  }

  std::vector<SurfaceElement> E_;
  Vec lo_;
  double cell_ = 0.01;
  Eigen::Vector3i cells_n_;
  std::vector<std::vector<int>> cells_;
  std::vector<double> area_;
  std::vector<Vec> centroid_;
  std::vector<Candidate> cand_;
};
}  // namespace

std::vector<SurfaceElement> surface_elements(const Link& link, const SpherizeOptions& o) {
  std::vector<SurfaceElement> out;
  for (const CollisionGeometry& g : link.collision) {
    const Shape& s = g.shape;
    switch (s.type) {
      case ShapeType::kBox:
        box_elements(g.X_LG, s.size, o, out);
        break;
      case ShapeType::kCylinder:
        cylinder_elements(g.X_LG, s.radius, s.length, true, o, out);
        break;
      case ShapeType::kSphere:
        sphere_elements(g.X_LG.p, s.radius, o, out);
        break;
      case ShapeType::kCapsule:
        cylinder_elements(g.X_LG, s.radius, s.length, false, o, out);
        sphere_elements(g.X_LG * Vec(0, 0, 0.5 * s.length), s.radius, o, out);
        sphere_elements(g.X_LG * Vec(0, 0, -0.5 * s.length), s.radius, o, out);
        break;
      case ShapeType::kMesh: {
        const TriangleMesh m = load_mesh(s.file, s.scale);
        std::vector<Vec> v;
        v.reserve(m.vertices.size());
        for (const auto& p : m.vertices) v.push_back(g.X_LG * p);
        for (const auto& t : m.triangles)
          add_triangle(v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])],
                       v[static_cast<std::size_t>(t[2])], 0.0, o, out);
        break;
      }
      case ShapeType::kOctree:
        throw ConfigError("link '" + link.name + "': octree robot geometry cannot be spherized",
                          {s.file, 0, 0});
    }
  }
  return out;
}

namespace {

/// Every option within the range the fit can work with; ConfigError naming the option otherwise.
void check_options(const RobotModel& robot, const SpherizeOptions& o) {
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("spherize: " + what, {robot.urdf_path().string(), 0, 0});
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  need(o.total_spheres >= 1, "total_spheres must be >= 1");
  need(positive(o.element_size_m), "element_size_m must be positive and finite [m]");
  need(positive(o.chord_tolerance_m), "chord_tolerance_m must be positive and finite [m]");
  need(o.iterations >= 1, "iterations must be >= 1");
  need(positive(o.max_excess_m), "max_excess_m must be positive and finite [m]");
  need(positive(o.grid_m), "grid_m must be positive and finite [m]");
  need(std::isfinite(o.excess_growth) && o.excess_growth > 1.0,
       "excess_growth must be finite and > 1");
  need(o.max_elements_per_link >= 1, "max_elements_per_link must be >= 1");
}

/// surface_elements, with too fine an element size as a ConfigError naming the link.
std::vector<SurfaceElement> link_elements(const RobotModel& robot, const Link& l,
                                          const SpherizeOptions& o) {
  try {
    return surface_elements(l, o);
  } catch (const std::length_error& e) {
    throw ConfigError("spherize: link '" + l.name + "' has " + e.what() + " at element size " +
                          std::to_string(o.element_size_m) + " m; use a larger element size",
                      {robot.urdf_path().string(), l.urdf_line, 0});
  }
}

SpherizeResult spherize_cover(const RobotModel& robot, const SpherizeOptions& o) {
  std::vector<int> link_ids;
  std::vector<LinkCover> covers;
  std::vector<LinkFitter> reporters;  // the report function (same as kKCentre)
  for (int i = 0; i < robot.num_links(); ++i) {
    const Link& l = robot.links()[static_cast<std::size_t>(i)];
    if (l.collision.empty()) continue;
    std::vector<SurfaceElement> fine = link_elements(robot, l, o);
    if (fine.empty()) continue;
    SpherizeOptions unsplit = o;
    unsplit.element_size_m = 1e3;
    std::vector<CoarseSurface> coarse;
    for (const CollisionGeometry& g : l.collision) {
      // A capsule's own elements are an open tube + two spheres: test inside per closed piece.
      std::vector<CollisionGeometry> pieces = {g};
      if (g.shape.type == ShapeType::kCapsule) {
        pieces.assign(3, g);
        pieces[0].shape.type = ShapeType::kCylinder;
        for (int e = 1; e <= 2; ++e) {
          pieces[static_cast<std::size_t>(e)].shape.type = ShapeType::kSphere;
          pieces[static_cast<std::size_t>(e)].X_LG.p =
              g.X_LG * Vec(0, 0, (e == 1 ? 0.5 : -0.5) * g.shape.length);
        }
      }
      for (const auto& piece : pieces) {
        Link one = l;
        one.collision = {piece};
        coarse.push_back(
            {link_elements(robot, one, unsplit), piece.shape.type == ShapeType::kMesh});
      }
    }
    link_ids.push_back(i);
    covers.emplace_back(fine, coarse, o);
    reporters.emplace_back(std::move(fine), o);
  }
  const int n = static_cast<int>(covers.size());
  if (o.total_spheres < n)
    throw ConfigError("sphere budget " + std::to_string(o.total_spheres) + " is smaller than the " +
                          std::to_string(n) + " links with collision geometry",
                      {robot.urdf_path().string(), 0, 0});
  if (!(o.max_excess_m > 0.0) || !(o.excess_growth > 1.0))
    throw ConfigError("spherize cover: max_excess_m must be > 0 and excess_growth > 1",
                      {robot.urdf_path().string(), 0, 0});
  auto fit_all = [&](double e, std::vector<std::vector<Sphere>>& out) {
    out.clear();
    int total = 0;
    for (const auto& c : covers) {
      out.push_back(c.fit(e));
      total += static_cast<int>(out.back().size());
    }
    return total;
  };
  double E = o.max_excess_m;
  std::vector<std::vector<Sphere>> fits;
  int total = fit_all(E, fits);
  if (total > o.total_spheres) {
    // Raise E by excess_growth until the cover fits, then bisect (geometric) 4 times between
    // the last E that did not fit and the first that did.
    double lo = E;
    for (int step = 0; total > o.total_spheres; ++step) {
      if (step >= 40) {
        std::string msg = "spherize cover: " + std::to_string(total) + " spheres at max excess " +
                          std::to_string(E) + " m exceed the budget " +
                          std::to_string(o.total_spheres) + " (per link:";
        for (int i = 0; i < n; ++i)
          msg +=
              " " +
              robot.links()[static_cast<std::size_t>(link_ids[static_cast<std::size_t>(i)])].name +
              " " + std::to_string(fits[static_cast<std::size_t>(i)].size());
        throw ConfigError(msg + ")", {robot.urdf_path().string(), 0, 0});
      }
      lo = E;
      E *= o.excess_growth;
      total = fit_all(E, fits);
    }
    std::vector<std::vector<Sphere>> trial;
    for (int b = 0; b < 4; ++b) {
      const double mid = std::sqrt(lo * E);
      if (fit_all(mid, trial) <= o.total_spheres) {
        E = mid;
        fits = trial;
      } else {
        lo = mid;
      }
    }
  }
  SpherizeResult r;
  for (int i = 0; i < n; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const Link& l = robot.links()[static_cast<std::size_t>(link_ids[si])];
    append_link(r, l.name, fits[si], static_cast<int>(covers[si].elements().size()),
                reporters[si].report_overapprox(fits[si]), E);
  }
  return r;
}

SpherizeResult spherize_kcentre(const RobotModel& robot, const SpherizeOptions& o) {
  std::vector<int> link_ids;
  std::vector<LinkFitter> fitters;
  for (int i = 0; i < robot.num_links(); ++i) {
    const Link& l = robot.links()[static_cast<std::size_t>(i)];
    if (l.collision.empty()) continue;
    auto E = link_elements(robot, l, o);
    if (E.empty()) continue;
    link_ids.push_back(i);
    fitters.emplace_back(std::move(E), o);
  }
  const int n = static_cast<int>(fitters.size());
  if (o.total_spheres < n)
    throw ConfigError("sphere budget " + std::to_string(o.total_spheres) + " is smaller than the " +
                          std::to_string(n) + " links with collision geometry",
                      {robot.urdf_path().string(), 0, 0});
  // The budget by size: proportional to each link's surface area (largest remainder), at least
  // one sphere per link. A fit may use fewer spheres than it was given (empty clusters).
  std::vector<double> area(static_cast<std::size_t>(n), 0.0);
  double total_area = 0.0;
  for (int i = 0; i < n; ++i) {
    for (const auto& e : fitters[static_cast<std::size_t>(i)].elements())
      area[static_cast<std::size_t>(i)] += 0.5 * (e.v[1] - e.v[0]).cross(e.v[2] - e.v[0]).norm();
    total_area += area[static_cast<std::size_t>(i)];
  }
  std::vector<int> count(static_cast<std::size_t>(n), 1);
  const int spare = o.total_spheres - n;
  std::vector<std::pair<double, int>> remainder;
  int given = 0;
  for (int i = 0; i < n; ++i) {
    const double share = spare * area[static_cast<std::size_t>(i)] / std::max(total_area, 1e-300);
    count[static_cast<std::size_t>(i)] += static_cast<int>(share);
    given += static_cast<int>(share);
    remainder.emplace_back(share - std::floor(share), i);
  }
  std::sort(remainder.rbegin(), remainder.rend());
  for (int j = 0; j < spare - given; ++j)
    ++count[static_cast<std::size_t>(remainder[static_cast<std::size_t>(j)].second)];
  std::vector<Fit> now;
  if (!o.greedy) {
    for (int i = 0; i < n; ++i)
      now.push_back(fitters[static_cast<std::size_t>(i)].fit(count[static_cast<std::size_t>(i)]));
  } else {
    // Greedy on the summed excess volume: every link starts with one sphere; the next goes to the
    // link where a fit with one more requested sphere removes the most excess (within budget).
    std::vector<int> request(static_cast<std::size_t>(n), 1);
    std::vector<Fit> next;
    for (const auto& f : fitters) {
      now.push_back(f.fit(1));
      next.push_back(f.fit(2));
    }
    auto used = [&] {
      int u = 0;
      for (const auto& f : now) u += static_cast<int>(f.spheres.size());
      return u;
    };
    for (int attempt = 0; attempt < 4 * o.total_spheres && used() < o.total_spheres; ++attempt) {
      const int room = o.total_spheres - used();
      int pick = 0;
      double gain = -std::numeric_limits<double>::infinity();
      for (int i = 0; i < n; ++i) {
        const auto si = static_cast<std::size_t>(i);
        const int extra =
            static_cast<int>(next[si].spheres.size()) - static_cast<int>(now[si].spheres.size());
        const double g = extra <= room ? now[si].objective - next[si].objective : -1e300;
        if (g > gain) gain = g, pick = i;
      }
      const auto sp = static_cast<std::size_t>(pick);
      const int extra =
          static_cast<int>(next[sp].spheres.size()) - static_cast<int>(now[sp].spheres.size());
      if (extra <= room && next[sp].objective < now[sp].objective) now[sp] = next[sp];
      ++request[sp];
      next[sp] = fitters[sp].fit(request[sp] + 1);
    }
  }
  SpherizeResult r;
  for (int i = 0; i < n; ++i) {
    const auto si = static_cast<std::size_t>(i);
    const Link& l = robot.links()[static_cast<std::size_t>(link_ids[si])];
    append_link(r, l.name, now[si].spheres, static_cast<int>(fitters[si].elements().size()),
                fitters[si].report_overapprox(now[si].spheres), 0.0);
  }
  return r;
}

}  // namespace

SpherizeResult spherize(const RobotModel& robot, const SpherizeOptions& o) {
  check_options(robot, o);
  if (robot.num_collision_bodies() == 0)
    throw ConfigError("robot '" + robot.name() + "' has no collision geometry to spherize",
                      {robot.urdf_path().string(), 0, 0});
  return o.method == SpherizeMethod::kCover ? spherize_cover(robot, o) : spherize_kcentre(robot, o);
}

}  // namespace recede::collision
