#pragma once
// Counterexample-guided refinement of convex regions (the IRIS-ZO cut applied where the motion
// runs). A configuration c found in collision on a motion that a region r is supposed to keep
// free is cut out of r: from each candidate free point f of r (the nearest free knots of the
// motion, the chain's waypoints in r, r's seed; then probes c +- rho e_i) bisect f -> c to the
// collision boundary x*, and add the face n^T q <= n^T x* - margin_rad with n = (x* - f)/|x* - f|
// (never past half of f's distance, so f stays inside). Of the candidate faces the one that keeps
// the most "must keep" points, then the most chain neighbours still intersected, then the most
// "keep" points, then the deepest seed is taken. r stays convex (one more half-space); c and
// everything behind the face through x* leave r. All configurations in rad.
#include <chrono>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "recede/regions/iris.hpp"
#include "recede/regions/polytope.hpp"
#include "recede/regions/region_graph.hpp"

namespace recede {
class CollisionChecker;
}

namespace recede::regions {

enum class RefineStatus {
  kCollisionFree,  ///< the checked motion is collision-free (possibly after cuts)
  kNoChain,        ///< the cuts disconnected the start from the goal (or start/goal in no region)
  kCannotCut,      ///< a collision that no face can separate (no free point of the region found)
  kCutLimit,       ///< max_cuts reached with the motion still colliding
  kTimeLimit,      ///< time_limit_s reached with the motion still colliding
};
const char* to_string(RefineStatus s) noexcept;

struct RefineOptions {
  double resolution_rad = 0.005;      ///< motion check step (max-norm) [rad]
  double margin_rad = 0.02;           ///< faces through x* moved this far toward f [rad]
  double bisection_tol_rad = 5e-4;    ///< bracket of the boundary search (max-norm) [rad]
  double interior_margin_rad = 0.01;  ///< region graph: intersection points keep this inside
  int max_cuts = 60;                  ///< cap on added faces (all stages of one refinement)
  double time_limit_s = 60.0;         ///< cap on the wall time of one refinement [s]
  int max_candidates = 6;             ///< given free points tried per cut
  double probe_radius_rad = 0.1;      ///< and the probes c +- this along every axis (0: none)
  /// Repair: when a cut loses the start-goal chain, grow a new region (grow_region with `grow`,
  /// inside [lower, upper]) at the last free configuration before the collision on the segment
  /// that was cut, and look for a chain again (at most max_regrow regions per refinement).
  int max_regrow = 0;
  GrowOptions grow;
  Eigen::VectorXd lower, upper;
  std::uint64_t regrow_seed = 1;
};

/// Counters of one refinement (all stages), for the run's report.
struct RefineStats {
  int cuts = 0;        ///< faces added
  int iterations = 0;  ///< check / cut rounds
  int regrown = 0;     ///< regions grown by the repair
  long checks = 0;     ///< collision checks spent
  double time_s = 0.0;
  RefineStatus status = RefineStatus::kCollisionFree;
  std::string message;  ///< the last collision found / why it stopped
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double elapsed_s() const;
};

/// First configuration in collision on the straight segment a -> b checked every
/// resolution_rad (max-norm) from a; false when the segment is free. Counts checks; `last_free`
/// (optional) gets the last free check before the hit (left unchanged when a itself collides).
bool first_collision(CollisionChecker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                     double resolution_rad, Eigen::VectorXd& hit, long* checks = nullptr,
                     Eigen::VectorXd* last_free = nullptr);

/// Cuts `c` (in collision) out of `region` (see the file comment). `candidates`: free-point
/// candidates (checked here; those outside the region are skipped); `must_keep` / `keep`: points
/// the new face should keep inside. The region's seed is moved to the chosen free point when the
/// face cuts it off. False (region unchanged) when no candidate yields a face. `neighbours`
/// (the region's chain neighbours): a face after which the region still intersects more of them
/// (with interior_margin_rad) ranks right after must_keep.
bool cut_region(CollisionChecker& checker, Polytope& region, const Eigen::VectorXd& c,
                const std::vector<Eigen::VectorXd>& candidates,
                const std::vector<Eigen::VectorXd>& must_keep,
                const std::vector<Eigen::VectorXd>& keep, const RefineOptions& options,
                long* checks = nullptr, const std::vector<const Polytope*>& neighbours = {});

/// Chain-level refinement: repeat { graph, shortest chain, check every chain segment (waypoint to
/// waypoint, in its region); cut the colliding region } until every segment is free, the chain is
/// lost, or a cap. `chain` is the last chain found; `stats` accumulates (shared caps).
RefineStatus refine_chain(CollisionChecker& checker, RegionSet& set, const Eigen::VectorXd& start,
                          const Eigen::VectorXd& goal, const RefineOptions& options,
                          RegionChain& chain, RefineStats& stats);
/// The same on a graph of `set` the caller keeps (updated here after every cut).
RefineStatus refine_chain(CollisionChecker& checker, RegionSet& set, RegionGraph& graph,
                          const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                          const RefineOptions& options, RegionChain& chain, RefineStats& stats);

/// Fraction of `samples` hit-and-run samples (from the region's seed) in collision: an estimate
/// of the region's collision fraction (uniform measure).
double estimate_collision_fraction(CollisionChecker& checker, const Polytope& region, int samples,
                                   std::uint64_t seed, long* checks = nullptr);

}  // namespace recede::regions
