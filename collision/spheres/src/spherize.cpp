// Spherizer: surface elements, k-centre style fits along the principal axis, greedy budget.
#include "recede/collision/spherize.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Geometry>

#include <recede/collision/mesh.hpp>
#include <recede/error.hpp>
#include <recede/robot_model.hpp>

namespace recede::collision {
namespace {

using Vec = Eigen::Vector3d;

// Longest-edge bisection until every edge is <= h (sub-triangles stay in the same plane, so
// the parent's margin still bounds the true surface).
void add_triangle(const Vec& a, const Vec& b, const Vec& c, double margin, double h,
                  std::vector<SurfaceElement>& out, int depth = 0) {
  const double ab = (a - b).norm(), bc = (b - c).norm(), ca = (c - a).norm();
  if (std::max({ab, bc, ca}) <= h || depth >= 24) {
    out.push_back({{a, b, c}, margin});
    return;
  }
  if (ab >= bc && ab >= ca) {
    const Vec m = 0.5 * (a + b);
    add_triangle(a, m, c, margin, h, out, depth + 1);
    add_triangle(m, b, c, margin, h, out, depth + 1);
  } else if (bc >= ca) {
    const Vec m = 0.5 * (b + c);
    add_triangle(a, b, m, margin, h, out, depth + 1);
    add_triangle(a, m, c, margin, h, out, depth + 1);
  } else {
    const Vec m = 0.5 * (c + a);
    add_triangle(a, b, m, margin, h, out, depth + 1);
    add_triangle(m, b, c, margin, h, out, depth + 1);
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
  const int n = std::max(8, static_cast<int>(std::ceil(M_PI / std::acos(ratio))));
  const double sagitta = R * (1.0 - std::cos(M_PI / n));
  const double hz = 0.5 * L;
  auto rim = [&](int i, double z) {
    const double t = 2.0 * M_PI * i / n;
    return X * Vec(R * std::cos(t), R * std::sin(t), z);
  };
  for (int i = 0; i < n; ++i) {
    const Vec a0 = rim(i, -hz), b0 = rim(i + 1, -hz), a1 = rim(i, hz), b1 = rim(i + 1, hz);
    add_triangle(a0, b0, b1, sagitta, o.element_size_m, out);
    add_triangle(a0, b1, a1, sagitta, o.element_size_m, out);
    if (caps) {
      add_triangle(X * Vec(0, 0, -hz), b0, a0, sagitta, o.element_size_m, out);
      add_triangle(X * Vec(0, 0, hz), a1, b1, sagitta, o.element_size_m, out);
    }
  }
}

// Sphere as a cube-sphere: flat triangles with vertices on the sphere; each spherical patch is
// the radial projection of its triangle, within R - sqrt(R^2 - rho^2) of it (rho circumradius).
void sphere_elements(const Vec& centre, double R, const SpherizeOptions& o,
                     std::vector<SurfaceElement>& out) {
  const double edge = std::min(o.element_size_m, std::sqrt(2.0 * R * o.chord_tolerance_m) * 1.5);
  const int m = std::max(2, static_cast<int>(std::ceil(R * M_PI / 2.0 / edge)));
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
    add_triangle(corner(f[0]), corner(f[1]), corner(f[2]), 0.0, o.element_size_m, out);
    add_triangle(corner(f[0]), corner(f[2]), corner(f[3]), 0.0, o.element_size_m, out);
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
                       v[static_cast<std::size_t>(t[2])], 0.0, o.element_size_m, out);
        break;
      }
      case ShapeType::kOctree:
        throw ConfigError("link '" + link.name + "': octree robot geometry cannot be spherized",
                          {s.file, 0, 0});
    }
  }
  return out;
}

SpherizeResult spherize(const RobotModel& robot, const SpherizeOptions& o) {
  std::vector<int> link_ids;
  std::vector<LinkFitter> fitters;
  for (int i = 0; i < robot.num_links(); ++i) {
    const Link& l = robot.links()[static_cast<std::size_t>(i)];
    if (l.collision.empty()) continue;
    auto E = surface_elements(l, o);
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
    LinkSphereSet set;
    set.link = l.name;
    set.spheres = now[si].spheres;
    LinkReport rep;
    rep.link = l.name;
    rep.spheres = static_cast<int>(set.spheres.size());
    rep.elements = static_cast<int>(fitters[si].elements().size());
    for (const auto& s : set.spheres) rep.max_radius_m = std::max(rep.max_radius_m, s.radius_m);
    const Overapprox ov = fitters[si].report_overapprox(set.spheres);
    rep.max_overapprox_m = ov.max_m;
    rep.excess_volume_m3 = ov.excess_m3;
    r.model.links.push_back(std::move(set));
    r.report.push_back(rep);
  }
  return r;
}

}  // namespace recede::collision
