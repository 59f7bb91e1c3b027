// recede's GJK/EPA narrow phase against closed forms and against FCL 0.7's own (libccd) answers
// on random primitive pairs.
#include "convex.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <fcl/fcl.h>
#include <gtest/gtest.h>

namespace recede::collision::convex {
namespace {

Placed at(const Convex& c, const Eigen::Vector3d& p,
          const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  return {&c, R, p};
}

TEST(Convex, SpheresClosedForm) {
  const Convex a = Convex::sphere(0.1), b = Convex::sphere(0.2);
  EXPECT_NEAR(signed_distance(at(a, {0, 0, 0}), at(b, {0.5, 0, 0})), 0.2, 1e-12);
  EXPECT_NEAR(signed_distance(at(a, {0, 0, 0}), at(b, {0.25, 0, 0})), -0.05, 1e-12);
  EXPECT_NEAR(signed_distance(at(a, {0, 0, 0}), at(b, {0, 0, 0})), -0.3, 1e-12);
  EXPECT_FALSE(intersect(at(a, {0, 0, 0}), at(b, {0.31, 0, 0})));
  EXPECT_TRUE(intersect(at(a, {0, 0, 0}), at(b, {0.29, 0, 0})));
  EXPECT_TRUE(intersect(at(a, {0, 0, 0}), at(b, {0.31, 0, 0}), 0.02));  // within extra margin
}

TEST(Convex, BoxesAndCapsulesClosedForm) {
  const Convex box = Convex::box({0.2, 0.4, 0.6});  // half extents 0.1, 0.2, 0.3
  const Convex s = Convex::sphere(0.05);
  // Sphere beyond a corner: distance to the corner point minus the radius.
  const Eigen::Vector3d c(0.4, 0.5, 0.7);
  EXPECT_NEAR(signed_distance(at(box, {0, 0, 0}), at(s, c)),
              (c - Eigen::Vector3d(0.1, 0.2, 0.3)).norm() - 0.05, 1e-9);
  // Sphere centre inside the box, nearest face x = +0.1 at 0.02: depth 0.02 + r.
  EXPECT_NEAR(signed_distance(at(box, {0, 0, 0}), at(s, {0.08, 0, 0})), -0.07, 1e-6);
  // Two parallel capsules 0.3 apart, radii 0.05 each.
  const Convex cap = Convex::capsule(0.05, 1.0);
  EXPECT_NEAR(signed_distance(at(cap, {0, 0, 0}), at(cap, {0.3, 0, 0.2})), 0.2, 1e-9);
  // Box-box face contact with 0.01 m overlap: depth 0.01.
  const Convex cube = Convex::box({0.2, 0.2, 0.2});
  EXPECT_NEAR(signed_distance(at(cube, {0, 0, 0}), at(cube, {0.19, 0, 0})), -0.01, 1e-6);
  EXPECT_NEAR(signed_distance(at(cube, {0, 0, 0}), at(cube, {0.25, 0.05, 0})), 0.05, 1e-9);
  // A cylinder standing on a box, 0.03 m gap.
  const Convex cyl = Convex::cylinder(0.05, 0.4);
  EXPECT_NEAR(signed_distance(at(cube, {0, 0, 0}), at(cyl, {0.05, 0.02, 0.1 + 0.2 + 0.03})), 0.03,
              1e-9);
  // Rotated 90 degrees about x: the cylinder lies along y, its side 0.03 above the cube.
  const Eigen::Matrix3d Rx =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(signed_distance(at(cube, {0, 0, 0}), at(cyl, {0, 0, 0.1 + 0.05 + 0.03}, Rx)), 0.03,
              1e-9);
}

std::shared_ptr<fcl::CollisionGeometryd> to_fcl(const Convex& c) {
  switch (c.core) {
    case Convex::Core::kPoint:
      return std::make_shared<fcl::Sphered>(c.margin_m);
    case Convex::Core::kSegment:
      return std::make_shared<fcl::Capsuled>(c.margin_m, 2 * c.half.z());
    case Convex::Core::kBox:
      return std::make_shared<fcl::Boxd>(2 * c.half);
    case Convex::Core::kCylinder:
      return std::make_shared<fcl::Cylinderd>(c.half.x(), 2 * c.half.z());
  }
  return nullptr;
}

// Closed forms for a sphere against each primitive (the primitive at the origin, axis z).
double sphere_vs(const Convex& o, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d h = o.half;
  switch (o.core) {
    case Convex::Core::kPoint:
      return c.norm() - r - o.margin_m;
    case Convex::Core::kSegment:
      return (c - Eigen::Vector3d(0, 0, std::clamp(c.z(), -h.z(), h.z()))).norm() - r - o.margin_m;
    case Convex::Core::kBox: {
      const Eigen::Vector3d q = c.cwiseAbs() - h;
      if ((q.array() <= 0).all()) return q.maxCoeff() - r;
      return q.cwiseMax(0.0).norm() - r;
    }
    case Convex::Core::kCylinder: {
      const double rho = std::hypot(c.x(), c.y()), z = std::abs(c.z());
      if (rho <= h.x() && z <= h.z()) return -std::min(h.x() - rho, h.z() - z) - r;
      return std::hypot(std::max(rho - h.x(), 0.0), std::max(z - h.z(), 0.0)) - r;
    }
  }
  return 0;
}

struct Random {
  std::mt19937 rng{7};
  std::uniform_real_distribution<double> u{-1.0, 1.0}, size{0.03, 0.4};
  Convex shape(int kind) {
    switch (kind) {
      case 0:
        return Convex::sphere(size(rng));
      case 1:
        return Convex::capsule(size(rng) * 0.5, size(rng) * 2);
      case 2:
        return Convex::box({size(rng), size(rng), size(rng)});
      default:
        return Convex::cylinder(size(rng) * 0.5, size(rng) * 2);
    }
  }
  Eigen::Matrix3d rotation() {
    return Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  }
  Eigen::Vector3d point(double scale) { return scale * Eigen::Vector3d(u(rng), u(rng), u(rng)); }
};

TEST(Convex, SphereAgainstEveryPrimitiveMatchesClosedForms) {
  Random r;
  for (int kind = 0; kind < 4; ++kind)
    for (int k = 0; k < 5000; ++k) {
      const Convex o = r.shape(kind);
      const double radius = r.size(r.rng);
      const Convex s = Convex::sphere(radius);
      const Eigen::Vector3d c = r.point(0.4);
      const Eigen::Matrix3d R = r.rotation();  // rotate the whole pair: same answer
      const Eigen::Vector3d t = r.point(1.0);
      const double ref = sphere_vs(o, c, radius);
      EXPECT_NEAR(signed_distance(at(o, t, R), at(s, R * c + t)), ref, 1e-6)
          << "kind " << kind << " case " << k;
      if (std::abs(ref) > 1e-9) EXPECT_EQ(intersect(at(s, R * c + t), at(o, t, R)), ref < 0);
    }
}

// Capsule pairs: distance between the axis segments by golden-section search over one segment's
// parameter (the distance to a segment is convex along the other), minus both radii.
TEST(Convex, CapsulePairsMatchSegmentDistance) {
  Random r;
  for (int k = 0; k < 3000; ++k) {
    const Convex a = r.shape(1), b = r.shape(1);
    const Placed pa = at(a, r.point(0.3), r.rotation()), pb = at(b, r.point(0.3), r.rotation());
    const Eigen::Vector3d a0 = pa.p - pa.R.col(2) * a.half.z(),
                          a1 = pa.p + pa.R.col(2) * a.half.z();
    const Eigen::Vector3d b0 = pb.p - pb.R.col(2) * b.half.z(),
                          b1 = pb.p + pb.R.col(2) * b.half.z();
    auto to_b = [&](double t) {
      const Eigen::Vector3d x = a0 + t * (a1 - a0), e = b1 - b0;
      const double u = std::clamp((x - b0).dot(e) / e.squaredNorm(), 0.0, 1.0);
      return (x - (b0 + u * e)).norm();
    };
    double lo = 0, hi = 1;
    const double g = (std::sqrt(5.0) - 1) / 2;
    for (int i = 0; i < 200; ++i) {
      const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
      (to_b(m1) < to_b(m2) ? hi : lo) = to_b(m1) < to_b(m2) ? m2 : m1;
    }
    const double core = std::min({to_b(lo), to_b(0.0), to_b(1.0)});
    const double ref = core - a.margin_m - b.margin_m;
    if (core < 1e-9) continue;  // crossing axes: depth is the radius sum, covered elsewhere
    EXPECT_NEAR(signed_distance(pa, pb), ref, 1e-7) << "case " << k;
  }
}

// An independent support function (world frame) of a placed primitive incl. its margin.
double support_value(const Placed& p, const Eigen::Vector3d& n) {
  const Eigen::Vector3d d = p.R.transpose() * n;
  const Eigen::Vector3d h = p.shape->half;
  double local = 0;
  switch (p.shape->core) {
    case Convex::Core::kPoint:
      local = 0;
      break;
    case Convex::Core::kSegment:
      local = h.z() * std::abs(d.z());
      break;
    case Convex::Core::kBox:
      local = h.cwiseProduct(d.cwiseAbs()).sum();
      break;
    case Convex::Core::kCylinder:
      local = h.x() * std::hypot(d.x(), d.y()) + h.z() * std::abs(d.z());
      break;
  }
  return n.dot(p.p) + local + p.shape->margin_m;
}

// Every primitive pair at random poses: by duality, signed distance = max over unit n of
// -(h_A(n) + h_B(-n)) (separated or not: the min over n of the Minkowski difference's support).
// Dense direction sampling gives a bound from one side only: gjk/epa must not beat it and must be
// within the sampling error of it.
TEST(Convex, EveryPairMatchesSupportFunctionDuality) {
  Random r;
  std::vector<Eigen::Vector3d> dirs;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {  // Fibonacci sphere
    const double z = 1 - 2 * (i + 0.5) / n, phi = i * M_PI * (3 - std::sqrt(5.0));
    dirs.emplace_back(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi),
                      z);
  }
  int separated = 0, overlapping = 0;
  for (int kind_a = 1; kind_a < 4; ++kind_a)
    for (int kind_b = kind_a; kind_b < 4; ++kind_b)
      for (int k = 0; k < 40; ++k) {
        const Convex a = r.shape(kind_a), b = r.shape(kind_b);
        const Placed pa = at(a, r.point(0.3), r.rotation()), pb = at(b, r.point(0.3), r.rotation());
        auto f = [&](const Eigen::Vector3d& d) {
          return -(support_value(pa, d) + support_value(pb, -d));
        };
        Eigen::Vector3d best_dir = dirs.front();
        for (const auto& d : dirs)
          if (f(d) > f(best_dir)) best_dir = d;
        // Local refinement of the best sample (random tangent steps, shrinking).
        double step = 0.02;
        for (int it = 0, fails = 0; it < 20000 && step > 1e-9; ++it) {
          const Eigen::Vector3d t = best_dir.cross(r.point(1.0));
          const Eigen::Vector3d cand = (best_dir + step * t.normalized()).normalized();
          if (f(cand) > f(best_dir)) {
            best_dir = cand;
            fails = 0;
          } else if (++fails > 40) {
            step *= 0.5;
            fails = 0;
          }
        }
        const double sampled = f(best_dir);
        const double got = signed_distance(pa, pb);
        (got > 0 ? separated : overlapping) += 1;
        EXPECT_GE(got, sampled - 1e-7) << kind_a << "/" << kind_b << " case " << k;
        EXPECT_NEAR(got, sampled, 3e-3) << kind_a << "/" << kind_b << " case " << k;
        EXPECT_EQ(intersect(pa, pb), got <= 0);
      }
  EXPECT_GT(separated, 40);
  EXPECT_GT(overlapping, 40);
}

// FCL 0.7's boolean answer (box-box: exact SAT; others: libccd) agrees away from contact. FCL's
// distances are looser (libccd tolerances: sphere-box up to ~1e-3 m, sphere-cylinder depths off
// by centimetres against the closed form), so only the boolean is compared.
TEST(Convex, BooleanAgreesWithFclAwayFromContact) {
  Random r;
  int hits = 0, misses = 0;
  for (int kind_a = 0; kind_a < 4; ++kind_a)
    for (int kind_b = 0; kind_b < 4; ++kind_b)
      for (int k = 0; k < 500; ++k) {
        const Convex a = r.shape(kind_a), b = r.shape(kind_b);
        const Placed pa = at(a, r.point(0.3), r.rotation()), pb = at(b, r.point(0.3), r.rotation());
        fcl::CollisionObjectd oa(to_fcl(a)), ob(to_fcl(b));
        oa.setTransform(pa.R, pa.p);
        ob.setTransform(pb.R, pb.p);
        fcl::CollisionRequestd req;
        fcl::CollisionResultd res;
        const bool hit_fcl = fcl::collide(&oa, &ob, req, res) > 0;
        const double d = signed_distance(pa, pb);
        if (std::abs(d) < 2e-3) continue;
        EXPECT_EQ(intersect(pa, pb), hit_fcl)
            << kind_a << "/" << kind_b << " case " << k << " d " << d;
        (hit_fcl ? hits : misses) += 1;
      }
  EXPECT_GT(hits, 1500);
  EXPECT_GT(misses, 1500);
}

}  // namespace
}  // namespace recede::collision::convex
