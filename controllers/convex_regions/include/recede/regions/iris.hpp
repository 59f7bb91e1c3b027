#pragma once
// Region growth from collision checks only (IRIS-ZO style, Werner et al. 2024) and the coverage
// loop that seeds new regions where free samples are left uncovered. All configurations in rad.
//
// grow_region: ellipsoid E = {d + L y : |y| <= 1} centred at the seed d (initially a ball of
// initial_radius_rad). Each outer iteration starts from the joint-limit box P and repeats:
// sample M points (hit-and-run, approximately uniform) in P; if none collides, P is certified
// (below); else, nearest colliding samples first in E's metric, bisect the segment d -> x to the
// collision boundary x*, add the face tangent to the scaled E at x* (normal (L L^T)^-1 (x* - d)),
// moved margin_rad toward the seed, drop the samples it cuts off. Then E is replaced by the
// sample-covariance ellipsoid of the certified P, centred at the seed and scaled to touch P's
// nearest face (inscribed), and the next outer iteration regrows P from the box.
// Stop rule: M = ceil(ln(1/delta) / epsilon) samples without a collision. If the collision
// fraction of P (uniform measure) were >= epsilon, M independent uniform samples would all be
// free with probability (1 - epsilon)^M <= exp(-epsilon M) <= delta; so the certificate is
// "fraction < epsilon with confidence 1 - delta" (up to hit-and-run's approximate uniformity).
#include <chrono>
#include <cstdint>
#include <functional>
#include <random>
#include <string>

#include <Eigen/Core>

#include "recede/regions/polytope.hpp"

namespace recede {
class CollisionChecker;
}

namespace recede::regions {

struct GrowOptions {
  double epsilon = 0.02;             ///< admissible collision fraction of a region
  double delta = 0.05;               ///< 1 - confidence of the certificate
  double margin_rad = 0.01;          ///< faces moved this far toward the seed (c-space margin)
  double initial_radius_rad = 0.02;  ///< radius of the first (ball) ellipsoid
  int max_outer_iterations = 2;      ///< ellipsoid updates
  int max_rounds = 40;               ///< sample / cut rounds per outer iteration
  int max_faces_per_round = 8;
  int max_faces = 120;              ///< obstacle faces (the 2n limit faces come on top)
  double bisection_tol_rad = 2e-3;  ///< bracket of the boundary search (max-norm)
  int mixing_steps = 8;             ///< hit-and-run steps between kept samples
};

/// Samples needed for the certificate: ceil(ln(1/delta)/epsilon).
int certificate_samples(double epsilon, double delta);

struct GrowStats {
  bool certified = false;  ///< the last outer iteration ended with M free samples
  int collision_checks = 0;
  int rounds = 0;
};

/// Grows one region around `seed`. Throws recede::TaskError when the seed is outside the box or
/// in collision, std::invalid_argument on inconsistent sizes. Deterministic for a given rng state.
Polytope grow_region(CollisionChecker& checker, const Eigen::VectorXd& lower,
                     const Eigen::VectorXd& upper, const Eigen::VectorXd& seed,
                     const GrowOptions& options, std::mt19937_64& rng, GrowStats* stats = nullptr);

/// Approximately uniform samples in a bounded polytope by hit-and-run from an interior point.
void hit_and_run(const Polytope& p, const Eigen::VectorXd& interior, int count, int mixing_steps,
                 std::mt19937_64& rng, std::vector<Eigen::VectorXd>& out);

struct CoverageOptions {
  GrowOptions grow;
  double target_coverage = 0.9;  ///< stop when this fraction of free samples is covered
  int coverage_samples = 400;    ///< free samples per coverage estimate
  double time_budget_s = 30.0;   ///< stop growing new regions after this long
  int max_regions = 40;
  int seeds_per_round = 4;  ///< regions grown from one estimate's uncovered samples
  /// With >= 2 initial seeds (start, goal): all but one of each round's seeds are the uncovered
  /// free samples that best bridge the first seed's graph component and the second's (smallest
  /// sum of face violations to the nearest region of each); the last one is random (coverage).
  bool guide_to_connect = true;
  double interior_margin_rad = 0.01;  ///< for the region graph used by the guidance
};

struct CoverageResult {
  RegionSet set;
  double coverage = 0.0;  ///< covered fraction of a fresh batch of free samples
  int coverage_samples = 0;
  double time_s = 0.0;
  long collision_checks = 0;
  int uncertified = 0;  ///< regions whose growth hit a round/face cap before the certificate
  std::string stop_reason;
};

/// Regions around `initial_seeds` (each must be free; a seed already covered is skipped), then
/// coverage rounds until the target, the time budget, max_regions, or `done(set)` returns true.
CoverageResult cover(CollisionChecker& checker, const Eigen::VectorXd& lower,
                     const Eigen::VectorXd& upper,
                     const std::vector<Eigen::VectorXd>& initial_seeds,
                     const CoverageOptions& options, std::mt19937_64& rng,
                     const std::function<bool(const RegionSet&)>& done = {});

/// Fraction of `count` uniform free samples (rejection in the box) inside some region.
double estimate_coverage(CollisionChecker& checker, const Eigen::VectorXd& lower,
                         const Eigen::VectorXd& upper, const RegionSet& set, int count,
                         std::mt19937_64& rng, long* checks = nullptr);

}  // namespace recede::regions
