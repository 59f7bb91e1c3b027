#pragma once
// Private to the spheres backend: signed distances from a point to the obstacle primitives
// (packed as in the model's arrays) and their world AABBs. Inline: the queries' inner loops.
#include <algorithm>
#include <cmath>
#include <vector>

#include "spheres_model.hpp"

namespace recede::collision::detail {

inline double box_sd(const Vec& x, const double* b) {
  const Vec d = x - Vec(b[0], b[1], b[2]);
  const Vec q(std::abs(Vec(b[3], b[4], b[5]).dot(d)) - b[12],
              std::abs(Vec(b[6], b[7], b[8]).dot(d)) - b[13],
              std::abs(Vec(b[9], b[10], b[11]).dot(d)) - b[14]);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}
inline double cyl_sd(const Vec& x, const double* c) {
  const Vec d = x - Vec(c[0], c[1], c[2]), a(c[3], c[4], c[5]);
  const double t = a.dot(d);
  const double dr = (d - t * a).norm() - c[6], dz = std::abs(t) - c[7];
  return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
}
inline double cap_sd(const Vec& x, const double* c) {
  const Vec d = x - Vec(c[0], c[1], c[2]), a(c[3], c[4], c[5]);
  const double t = std::clamp(a.dot(d), -c[7], c[7]);
  return (d - t * a).norm() - c[6];
}

// Obstacle primitives by kind (0 box, 1 cylinder, 2 sphere, 3 capsule; kernel::ModelData::near).
inline constexpr int kStride[4] = {15, 8, 4, 8};
inline const std::vector<double>& prims(const Arrays<double>& d, int t) {
  return t == 0 ? d.box : t == 1 ? d.cyl : t == 2 ? d.sph : d.cap;
}
// A box (15 values) with u2 = +-e_z and u0, u1 horizontal, exactly (also after float rounding).
inline bool z_aligned(const double* b) {
  return b[5] == 0 && b[8] == 0 && b[9] == 0 && b[10] == 0 && std::abs(b[11]) == 1;
}
// Signed distance from x to primitive (kind t, data p) [m].
inline double prim_sd(int t, const double* p, const Vec& x) {
  if (t == 0) return box_sd(x, p);
  if (t == 1) return cyl_sd(x, p);
  if (t == 2) return (x - Vec(p[0], p[1], p[2])).norm() - p[3];
  return cap_sd(x, p);
}

// World AABB of a primitive, lo/hi grown.
inline void prim_aabb(int t, const double* p, Vec& lo, Vec& hi) {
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

}  // namespace recede::collision::detail
