#pragma once
// controller: mpc.convex_regions — the jerk-model MPC of mpc.point_to_point (FOH triple
// integrator per joint, u_0 fixed to the applied jerk, x_N = goal, limits at every knot,
// shrinking horizon h = (T_F - t)/N, last re-solve on the control grid then exact play-out) with,
// in addition, region constraints: every constrained point q(t_k + j h / S), j = 1..S, of the
// interval after knot k lies in the region assigned to knot k+1, tightened by
// delta = (h/S)^2 / 8 * |qdd_max|_2 (the largest distance of the jerk-model motion from the
// polyline through the constrained points). Knots are assigned to the segments of the region
// chain (RegionGraph::shortest_chain) by the time share of each remaining segment (its
// synchronised rest-to-rest duration), re-decided at every re-solve from the current segment;
// the assignment advances by at most one region per knot, and a knot where it changes is
// constrained to both regions (it lies in their intersection). Solved (coupled rows) with the
// sparse interior-point solver (qp_solver ipm, the default) or AdmmQpSolver. T_F = time_factor x
// the chain's stop-and-go duration, multiplied by 1.25 until the closed loop (simulated on the
// exact kinematic model in start()) solves every QP, keeps the limits and reaches the goal.
// Thread model: one controller per thread; step() allocates (both solvers).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <recede/collision.hpp>
#include <recede/controller.hpp>
#include <recede/plugin.hpp>
#include <recede/regions/polytope.hpp>

namespace recede::regions {

struct ConvexMpcOptions {
  int horizon = 20;
  double recalc_period_s = 0.02;
  double final_solve_below_s = 0.05;
  double final_time_s = 0.0;  ///< 0: time_factor x stop-and-go duration of the chain
  double time_factor = 1.5;
  int max_time_attempts = 5;  ///< T_F x 1.25 per failed closed-loop check
  bool check_closed_loop = true;
  int substeps = 4;                ///< constrained points per knot interval (S)
  double region_margin_rad = 0.0;  ///< extra tightening of every region face
  /// Credit the regions' growth margin (RegionSet::margin_rad) against the between-points
  /// deviation bound: the motion then stays within margin_rad of the certified polytope, i.e.
  /// inside the polytope through the collision boundary points found by the bisection.
  bool use_region_margin = true;
  /// The closed-loop check accepts samples at most this far outside the chain's regions [rad]
  /// (ADMM meets the region rows to its tolerance only).
  double region_tolerance_rad = 1e-3;
  double interior_margin_rad = 0.01;  ///< intersection points keep this inside both regions
  std::vector<double> q_weight = {1.0, 1.0, 1.0};  ///< per joint: q, qd, qdd (3 values)
  double r_weight = 1e-6;
  double limit_margin_rel = 1e-2;
  double position_margin_rad = 1e-4;
  /// "ipm" (interior point, recede/mpc/ipm_qp.hpp) or "admm" (recede/mpc/admm_qp.hpp).
  std::string qp_solver = "ipm";
  double admm_eps = 1e-5;
  int admm_max_iter = 4000;
  bool admm_polish = true;
  double terminal_tolerance = 5e-4;
  /// The QP's goal is moved this far inside the position limits when it lies on one [rad].
  double goal_limit_margin_rad = 1e-5;
  /// Counterexample-guided refinement (needs set_collision_check): the chain's segments, the
  /// first QP's planned motion and the simulated closed loop are collision-checked every
  /// check_resolution_rad; a collision inside a chain region cuts that region
  /// (recede/regions/refine.hpp), the chain is re-derived and the checks re-run, up to
  /// refine_max_cuts faces / refine_time_limit_s. Off: a collision refuses the task.
  bool refine = true;
  int refine_max_cuts = 60;
  int refine_max_regrow = 8;  ///< regions grown when a cut loses the chain (refine.hpp)
  double refine_time_limit_s = 60.0;
  double check_resolution_rad = 0.005;
  int collision_fraction_samples = 200;  ///< per chain region, for the report
  /// Velocity / acceleration rows at the extremal points between knots (lazy, exact extrema of
  /// the FOH motion), so the limits hold between knots, not only at them.
  bool limits_between_knots = true;
};

class ConvexRegionMpc final : public Controller {
 public:
  ConvexRegionMpc(ConvexMpcOptions options, RegionSet regions, std::string name);
  ~ConvexRegionMpc() override;
  void start(const ControlTask& task) override;
  ControlStatus step(double t_s, const JointState& state, Command& out) noexcept override;
  /// Includes the chain, T_F, re-solve count and per-solve time median / p99 [s]
  /// ("solve_time_median_s=... solve_time_p99_s=...").
  std::string message() const override;
  std::optional<double> planned_duration_s() const override;

  const std::vector<int>& chain() const noexcept;
  /// Optional: the checks in start() collision-check the chain, the first plan and the closed
  /// loop every check_resolution_rad with this checker (refining the regions, see `refine`).
  void set_collision_check(PluginPtr<CollisionChecker> checker);
  /// The regions after refinement (start() cuts its own copy).
  const RegionSet& regions() const noexcept;
  /// Wall times of the live run's re-solves [s].
  const std::vector<double>& solve_times_s() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace recede::regions
