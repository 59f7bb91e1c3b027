#include "test_support.hpp"

#include <algorithm>

namespace recede::mpc::testing {

namespace {
constexpr double kQMin[kPandaDof] = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
constexpr double kQMax[kPandaDof] = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
constexpr double kQdMax[kPandaDof] = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
constexpr double kQddMax[kPandaDof] = {15, 7.5, 10, 12.5, 15, 20, 20};
constexpr double kJerkMax[kPandaDof] = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
}  // namespace

JerkQpProblem panda_problem(const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal,
                            double t_f_s, int horizon, double r_weight) {
  const int n = kPandaDof;
  JerkQpProblem p;
  p.n_joints = n;
  p.horizon = horizon;
  p.h_s = t_f_s / horizon;
  p.x0 = Eigen::VectorXd::Zero(3 * n);
  p.x_goal = Eigen::VectorXd::Zero(3 * n);
  p.x0.head(n) = q_start;
  p.x_goal.head(n) = q_goal;
  p.q_min = Eigen::Map<const Eigen::VectorXd>(kQMin, n);
  p.q_max = Eigen::Map<const Eigen::VectorXd>(kQMax, n);
  p.qd_max = Eigen::Map<const Eigen::VectorXd>(kQdMax, n);
  p.qdd_max = Eigen::Map<const Eigen::VectorXd>(kQddMax, n);
  p.jerk_max = Eigen::Map<const Eigen::VectorXd>(kJerkMax, n);
  p.q_weight = Eigen::MatrixXd::Zero(3, 3 * n);
  for (int j = 0; j < n; ++j) p.q_weight.block(0, 3 * j, 3, 3).setIdentity();
  p.r_weight = Eigen::VectorXd::Constant(n, r_weight);
  p.u0 = Eigen::VectorXd::Zero(n);
  return p;
}

JerkQpProblem random_panda_problem(std::mt19937_64& rng, double t_f_s, int horizon) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Eigen::VectorXd qs(kPandaDof), qg(kPandaDof);
  for (int j = 0; j < kPandaDof; ++j) {
    const double margin = 0.05;
    const double lo = kQMin[j] + margin, hi = kQMax[j] - margin;
    const double dmax = std::min({hi - lo, 0.45 * kQdMax[j] * t_f_s, 0.15 * kQddMax[j] * t_f_s * t_f_s});
    qs(j) = lo + (hi - lo) * uni(rng);
    const double glo = std::max(lo, qs(j) - dmax), ghi = std::min(hi, qs(j) + dmax);
    qg(j) = glo + (ghi - glo) * uni(rng);
  }
  return panda_problem(qs, qg, t_f_s, horizon);
}

JerkQpProblem random_panda_problem_unrestricted(std::mt19937_64& rng, double t_f_s, int horizon) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Eigen::VectorXd qs(kPandaDof), qg(kPandaDof);
  for (int j = 0; j < kPandaDof; ++j) {
    qs(j) = kQMin[j] + (kQMax[j] - kQMin[j]) * uni(rng);
    qg(j) = kQMin[j] + (kQMax[j] - kQMin[j]) * uni(rng);
  }
  return panda_problem(qs, qg, t_f_s, horizon);
}

}  // namespace recede::mpc::testing
