#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <recede/config.hpp>
#include <recede/joint_limits.hpp>

namespace recede {

JointLimits::JointLimits(JointVector lower, JointVector upper, JointVector velocity,
                         JointVector acceleration, JointVector jerk, JointVector effort)
    : lower_(std::move(lower)),
      upper_(std::move(upper)),
      velocity_(std::move(velocity)),
      acceleration_(std::move(acceleration)),
      jerk_(std::move(jerk)),
      effort_(std::move(effort)) {
  const auto n = lower_.size();
  if (upper_.size() != n || velocity_.size() != n || acceleration_.size() != n || jerk_.size() != n)
    throw std::invalid_argument("joint limits: every limit vector needs one entry per joint");
  if (effort_.size() == 0)
    effort_ = JointVector::Constant(n, std::numeric_limits<double>::infinity());
  if (effort_.size() != n)
    throw std::invalid_argument("joint limits: effort needs one entry per joint");
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(lower_[i]) || !std::isfinite(upper_[i]) || !(lower_[i] < upper_[i]))
      throw std::invalid_argument("joint limits: joint " + std::to_string(i) +
                                  " needs finite lower < upper");
    for (const JointVector* v : {&velocity_, &acceleration_, &jerk_})
      if (!std::isfinite((*v)[i]) || !((*v)[i] > 0))
        throw std::invalid_argument(
            "joint limits: joint " + std::to_string(i) +
            " velocity/acceleration/jerk limits must be positive and finite");
    if (!(effort_[i] > 0)) throw std::invalid_argument("joint limits: effort must be positive");
  }
}

JointLimits JointLimits::from_config(const ConfigNode& node,
                                     const std::vector<std::string>& joints) {
  const ConfigNode& table = node.at("joints");
  if (!table.is_map()) table.fail("expected a map from joint name to limits");
  const int n = static_cast<int>(joints.size());
  if (static_cast<int>(table.size()) != n) {
    std::string names;
    for (const auto& j : joints) names += (names.empty() ? "" : ", ") + j;
    table.fail("the limits list " + std::to_string(table.size()) + " joints but the robot has " +
               std::to_string(n) + " actuated joints (" + names + ")");
  }
  JointVector lo(n), up(n), v(n), a(n), j(n), e(n);
  for (int i = 0; i < n; ++i) {
    const ConfigNode* entry = table.find(joints[static_cast<std::size_t>(i)]);
    if (entry == nullptr)
      table.fail("no limits for joint '" + joints[static_cast<std::size_t>(i)] + "'");
    entry->require_keys_in(
        {"lower", "upper", "velocity", "acceleration", "jerk", "torque", "torque_rate"},
        "joint limits");
    lo[i] = entry->at("lower").as_double();
    up[i] = entry->at("upper").as_double();
    v[i] = entry->at("velocity").as_double();
    a[i] = entry->at("acceleration").as_double();
    j[i] = entry->at("jerk").as_double();
    e[i] = entry->has("torque") ? entry->at("torque").as_double()
                                : std::numeric_limits<double>::infinity();
    if (!(lo[i] < up[i])) entry->fail("lower must be below upper");
    for (const char* k : {"velocity", "acceleration", "jerk"})
      if (!(entry->at(k).as_double() > 0))
        entry->at(k).fail(std::string(k) + " limit must be positive");
  }
  return JointLimits(lo, up, v, a, j, e);
}

bool JointLimits::contains(const JointVector& q, double tol_rad) const {
  if (q.size() != lower_.size()) return false;
  for (Eigen::Index i = 0; i < q.size(); ++i)
    if (!(q[i] >= lower_[i] - tol_rad && q[i] <= upper_[i] + tol_rad)) return false;
  return true;
}

double JointLimits::worst_violation(const JointState& x) const {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < lower_.size(); ++i) {
    const double range = upper_[i] - lower_[i];
    worst = std::max({worst, (x.q[i] - upper_[i]) / range, (lower_[i] - x.q[i]) / range,
                      (std::abs(x.qd[i]) - velocity_[i]) / velocity_[i],
                      (std::abs(x.qdd[i]) - acceleration_[i]) / acceleration_[i]});
  }
  return worst;
}

}  // namespace recede
