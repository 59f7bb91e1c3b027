// Forward kinematics and model queries (no urdfdom here: see urdf_loader.cpp).
#include <algorithm>
#include <cmath>
#include <set>

#include <recede/assert.hpp>
#include <recede/config.hpp>
#include <recede/robot_model.hpp>

#include "pipeline/sections.hpp"

namespace recede {

std::vector<ConfiguredLink> read_links_without_collision(const ConfigNode& robot) {
  std::vector<ConfiguredLink> out;
  const ConfigNode* list = robot.find("allow_links_without_collision");
  if (list == nullptr) return out;
  if (!list->is_sequence())
    list->fail("expected a list of link names (links with visual but no collision geometry)");
  std::set<std::string> seen;
  for (const ConfigNode& e : list->elements()) {
    if (!e.is_scalar() || e.scalar().empty()) e.fail("expected a link name");
    if (!seen.insert(e.scalar()).second) e.fail("link '" + e.scalar() + "' is listed twice");
    out.push_back({e.scalar(), e.mark(), e.path()});
  }
  return out;
}

RobotLoadOptions read_robot_section(const ConfigNode& robot) {
  robot.require_keys_in(pipeline::keys_of(pipeline::robot_schema()), "'robot'");
  auto existing = [](const ConfigNode& n, const char* what) {
    const std::filesystem::path p = n.as_path();
    if (!std::filesystem::exists(p))
      n.fail(std::string(what) + " '" + p.string() + "' does not exist");
    return p;
  };
  RobotLoadOptions o;
  o.allow_links_without_collision = read_links_without_collision(robot);
  o.urdf = existing(robot.at("urdf"), "URDF file");
  if (const ConfigNode* l = robot.find("limits")) o.limits = existing(*l, "limits file");
  if (const ConfigNode* s = robot.find("srdf")) o.srdf = existing(*s, "SRDF file");
  if (const ConfigNode* pp = robot.find("package_paths")) {
    if (!pp->is_sequence()) pp->fail("expected a list of folders");
    for (const auto& e : pp->elements()) o.package_paths.push_back(e.as_path());
  }
  return o;
}

void RobotModel::index_links() {
  link_order_.clear();
  link_order_.reserve(links_.size());
  for (std::size_t i = 0; i < links_.size(); ++i)
    link_order_.emplace_back(links_[i].name, static_cast<int>(i));
  std::sort(link_order_.begin(), link_order_.end());
}

int RobotModel::link_index(std::string_view name) const {
  const auto it = std::lower_bound(
      link_order_.begin(), link_order_.end(), name,
      [](const std::pair<std::string, int>& e, std::string_view n) { return e.first < n; });
  return it != link_order_.end() && it->first == name ? it->second : -1;
}

int RobotModel::num_collision_bodies() const noexcept {
  std::size_t n = 0;
  for (const Link& l : links_) n += l.collision.size();
  return static_cast<int>(n);
}

bool RobotModel::collision_allowed(int a, int b) const {
  if (a > b) std::swap(a, b);
  return std::binary_search(acm_.begin(), acm_.end(), std::make_pair(a, b));
}

void RobotModel::set_limits(JointLimits limits) {
  if (limits.dof() != dof())
    throw std::invalid_argument("limits for " + std::to_string(limits.dof()) +
                                " joints, robot has " + std::to_string(dof()));
  limits_ = std::move(limits);
}

namespace {
// Rotation by angle about a unit axis (Rodrigues), with fast paths for the coordinate axes.
inline void axis_rotation(const Eigen::Vector3d& a, double angle, Eigen::Matrix3d& R) {
  const double c = std::cos(angle), s = std::sin(angle);
  if (a.x() == 0.0 && a.y() == 0.0) {
    const double sz = a.z() > 0 ? s : -s;
    R << c, -sz, 0, sz, c, 0, 0, 0, 1;
    return;
  }
  const double t = 1.0 - c;
  const double x = a.x(), y = a.y(), z = a.z();
  R << t * x * x + c, t * x * y - s * z, t * x * z + s * y,  //
      t * x * y + s * z, t * y * y + c, t * y * z - s * x,   //
      t * x * z - s * y, t * y * z + s * x, t * z * z + c;
}
}  // namespace

void RobotModel::forward_kinematics_prefix(const JointVector& q, int last_link,
                                           std::span<Pose> X_WL) const {
  RECEDE_ASSERT(q.size() == dof());
  RECEDE_ASSERT(static_cast<int>(X_WL.size()) >= last_link + 1);
  Eigen::Matrix3d R_J;
  for (int i = 0; i <= last_link; ++i) {
    const Link& link = links_[static_cast<std::size_t>(i)];
    Pose& X = X_WL[static_cast<std::size_t>(i)];
    if (link.parent < 0) {
      X = link.X_PJ;
      continue;
    }
    const Pose& X_WP = X_WL[static_cast<std::size_t>(link.parent)];
    // X_WJ = X_WP * X_PJ, then the joint motion.
    X.R.noalias() = X_WP.R * link.X_PJ.R;
    X.p.noalias() = X_WP.R * link.X_PJ.p;
    X.p += X_WP.p;
    if (link.dof_index < 0) continue;
    const double qi = q[link.dof_index];
    if (link.joint_type == JointType::kRevolute) {
      axis_rotation(link.axis, qi, R_J);
      const Eigen::Matrix3d R_WJ = X.R;
      X.R.noalias() = R_WJ * R_J;
    } else {
      X.p.noalias() += X.R * (link.axis * qi);
    }
  }
}

void RobotModel::forward_kinematics(const JointVector& q, std::span<Pose> X_WL) const {
  RECEDE_DEMAND(q.size() == dof(), "forward_kinematics: q has the wrong size");
  RECEDE_DEMAND(X_WL.size() == links_.size(), "forward_kinematics: output span has the wrong size");
  forward_kinematics_prefix(q, num_links() - 1, X_WL);
}

}  // namespace recede
