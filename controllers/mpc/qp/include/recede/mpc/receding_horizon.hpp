#pragma once
// The receding-horizon part shared by the MPC controllers: when a shrinking-horizon MPC re-solves,
// and the jerk its current plan commands at a control step (first-order hold between knots).
// Units: control steps (integers) and the controller's period dt [s].
#include <Eigen/Core>
#include <algorithm>
#include <climits>
#include <cmath>

namespace recede::mpc {

/// Re-solves every `stride` control steps up to `k_last`; the plan of the solve at `k_last`
/// covers the final m ≥ 1 horizons (m horizons of N knots span at least final_solve_below_s)
/// and is played out to `k_final`.
class SolveSchedule {
 public:
  SolveSchedule() = default;
  /// k_final: control steps to the goal; horizon: N knots; dt_s: control period.
  SolveSchedule(long k_final, int horizon, double dt_s, double final_solve_below_s,
                double recalc_period_s)
      : k_final_(k_final), stride_(std::max<long>(1, std::lround(recalc_period_s / dt_s))) {
    const double window_s = static_cast<double>(horizon) * dt_s;
    const double below = std::max(final_solve_below_s, window_s);
    long m = static_cast<long>(std::floor(below / window_s + 1e-9));
    m = std::max<long>(1, std::min(m, k_final / std::max(1, horizon)));
    k_last_ = k_final - horizon * m;
  }

  long k_final() const noexcept { return k_final_; }
  long k_last() const noexcept { return k_last_; }
  long stride() const noexcept { return stride_; }
  /// A re-solve is due at step k.
  bool due(long k) const noexcept { return k >= next_ && k <= k_last_; }
  /// After the solve at k: the next one at the next multiple of stride (k_last at the latest).
  void solved_at(long k) noexcept {
    next_ = k >= k_last_ ? LONG_MAX : std::min(k_last_, (k / stride_ + 1) * stride_);
  }
  /// Re-solve at k (e.g. from a re-synchronised state) when k is still in the re-solve phase.
  void request(long k) noexcept {
    if (k <= k_last_) next_ = k;
  }
  /// The steps an undisturbed run solves at: multiples of stride before k_last, and k_last.
  bool is_regular_solve_step(long k) const noexcept {
    return (k % stride_ == 0 && k < k_last_) || k == k_last_;
  }

 private:
  long k_final_ = 0, k_last_ = 0, stride_ = 1, next_ = 0;
};

/// A plan: jerk knots u (joints × (N + 1)) [rad/s³] over control steps [k0, k0 + span].
struct JerkPlan {
  Eigen::MatrixXd u;
  long k0 = 0;
  long span = 1;  ///< control steps covered by the N intervals

  /// The jerk at control step k, linear between knots (exact integer arithmetic for the knot
  /// position); the last knot's value from the end of the plan on.
  template <class Vector>
  void jerk_at(long k, Vector& out) const {
    const auto horizon = static_cast<int>(u.cols()) - 1;
    const auto n = static_cast<int>(u.rows());
    const double x = static_cast<double>((k - k0) * horizon) / static_cast<double>(span);
    if (x >= horizon) {
      for (int j = 0; j < n; ++j) out[j] = u(j, horizon);
      return;
    }
    const int i = std::clamp(static_cast<int>(std::floor(x)), 0, horizon - 1);
    const double f = std::clamp(x - i, 0.0, 1.0);
    for (int j = 0; j < n; ++j) out[j] = u(j, i) + f * (u(j, i + 1) - u(j, i));
  }
};

}  // namespace recede::mpc
