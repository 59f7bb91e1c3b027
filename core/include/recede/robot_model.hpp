#pragma once
// RobotModel: kinematic tree, joint limits and collision geometry of one robot, parsed from URDF.
// Immutable after construction and safe to share between threads. Frames: W = robot base (the
// URDF root link), L = a link frame.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <recede/error.hpp>
#include <recede/geometry.hpp>
#include <recede/joint_limits.hpp>
#include <recede/types.hpp>

namespace recede {

class ConfigNode;

/// Ceilings on what a URDF may contain; a larger model is refused (ConfigError naming the file
/// and the count) before it is parsed, so set-up stays bounded.
inline constexpr int kMaxLinks = 1000;
inline constexpr int kMaxJoints = 1000;
/// Largest URDF, SRDF, limits or mesh file read [bytes] (64 MiB).
inline constexpr std::uintmax_t kMaxModelFileBytes = std::uintmax_t{64} << 20;

/// Throws ConfigError naming `file` unless it is a regular file (not a folder, FIFO or device)
/// of at most kMaxModelFileBytes; `what` names it in the message ("URDF", "mesh", ...).
void check_model_file(const std::filesystem::path& file, std::string_view what);

/// A link named in a config, with where it was named (for errors).
struct ConfiguredLink {
  std::string name;
  SourceMark mark;
  std::string key_path;
};

/// robot.allow_links_without_collision: the links that may have visual geometry but no collision
/// geometry (a sequence of link names; absent = none). Wrong types and duplicates are
/// ConfigErrors; whether the names are links of the URDF is checked by RobotModel::load.
std::vector<ConfiguredLink> read_links_without_collision(const ConfigNode& robot);

struct CollisionGeometry {
  std::string name;
  Shape shape;
  Pose X_LG;  ///< pose of the geometry in its link frame
};

struct Inertial {
  double mass_kg = 0.0;
  Eigen::Vector3d com_L = Eigen::Vector3d::Zero();        ///< centre of mass in the link frame [m]
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  ///< about the CoM, link axes [kg m^2]
  bool present = false;
};

enum class JointType { kFixed, kRevolute, kPrismatic };

struct Link {
  std::string name;
  int parent = -1;     ///< parent link index; -1 for the root; parents precede children
  int dof_index = -1;  ///< index into q of the joint connecting it to the parent; -1 if fixed
  JointType joint_type = JointType::kFixed;
  std::string joint_name;
  Pose X_PJ;  ///< joint frame in the parent link frame (URDF <origin>)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< joint axis in the joint frame (unit)
  std::vector<CollisionGeometry> collision;
  Inertial inertial;
  int urdf_line = 0;
};

struct RobotLoadOptions {
  std::filesystem::path urdf;
  /// Per-joint velocity/acceleration/jerk limits (see configs/robots/panda/limits.yaml); when
  /// empty, every limit must come from the URDF and acceleration/jerk are unbounded errors.
  std::filesystem::path limits;
  std::filesystem::path srdf;  ///< optional: disabled collision pairs, named states
  /// Roots for package://NAME/... and relative mesh paths (also RECEDE_PACKAGE_PATH).
  std::vector<std::filesystem::path> package_paths;
  /// Model integrity: a link with <visual> but no <collision> is an error unless listed here;
  /// a robot without any collision geometry is an error unless every link is listed. Every name
  /// must be a link of the URDF without collision geometry.
  std::vector<ConfiguredLink> allow_links_without_collision;
};

/// The `robot` section of a config (`urdf`, `limits`, `srdf`, `package_paths`,
/// `allow_links_without_collision`) as load options, the one reader every command uses. Unknown
/// keys, wrong types and files that do not exist are ConfigErrors naming the key.
RobotLoadOptions read_robot_section(const ConfigNode& robot);

class RobotModel final {
 public:
  /// Parses the URDF (and the limits file, and the SRDF when given). Errors name the file, the
  /// line when known, and what is wrong (ConfigError). Model integrity (see
  /// RobotLoadOptions::allow_links_without_collision): every <collision> element must parse,
  /// links with <visual> need <collision>, and the robot needs some collision geometry.
  static RobotModel load(const RobotLoadOptions& options);
  /// As load(), for geometry-only tools: options.limits may be empty, the limits are then the
  /// URDF's (unbounded acceleration and jerk, as from_urdf_string).
  static RobotModel load_geometry(const RobotLoadOptions& options);
  /// From URDF text (tests, kinematics-only models); `origin` names it in errors. Collision
  /// elements must parse and links with <visual> need <collision>, but a robot without any
  /// collision geometry is accepted here (load() refuses it).
  static RobotModel from_urdf_string(const std::string& urdf, const std::string& origin,
                                     const JointLimits* limits = nullptr);

  RobotModel(const RobotModel&) = default;
  RobotModel& operator=(const RobotModel&) = default;
  RobotModel(RobotModel&&) = default;
  RobotModel& operator=(RobotModel&&) = default;

  const std::string& name() const noexcept { return name_; }
  int dof() const noexcept { return static_cast<int>(joint_names_.size()); }
  const std::vector<std::string>& joint_names() const noexcept { return joint_names_; }
  const std::vector<Link>& links() const noexcept { return links_; }
  int num_links() const noexcept { return static_cast<int>(links_.size()); }
  /// Collision geometries over all links (each a body the collision checkers place).
  int num_collision_bodies() const noexcept;
  /// -1 if there is no such link. O(log n).
  int link_index(std::string_view name) const;
  const JointLimits& limits() const noexcept { return limits_; }
  /// Pairs of link indices (a < b) whose collisions are ignored: adjacent links (parent-child,
  /// also across fixed joints) and SRDF disable_collisions.
  const std::vector<std::pair<int, int>>& allowed_collisions() const noexcept { return acm_; }
  bool collision_allowed(int a, int b) const;
  /// SRDF group_state values by name (only full-arm states). Every value is finite and within
  /// the URDF's position limits (else apply_srdf throws); the configured limits may be narrower.
  const std::vector<std::pair<std::string, JointVector>>& named_states() const noexcept {
    return named_states_;
  }
  /// SRDF groups: name -> link indices (from <chain>, <link> and <joint> entries).
  const std::vector<std::pair<std::string, std::vector<int>>>& groups() const noexcept {
    return groups_;
  }
  const std::filesystem::path& urdf_path() const noexcept { return urdf_path_; }

  /// Poses of every link in the base frame, X_WL[i] for links()[i]. Precondition: q.size() ==
  /// dof() and X_WL.size() == num_links(). No allocation.
  void forward_kinematics(const JointVector& q, std::span<Pose> X_WL) const;
  /// Same, only for links 0..last_link (parents precede children, so this is a prefix).
  void forward_kinematics_prefix(const JointVector& q, int last_link, std::span<Pose> X_WL) const;

  /// Adds SRDF information (disabled pairs, named states) from a file.
  void apply_srdf(const std::filesystem::path& srdf);
  void set_limits(JointLimits limits);

 private:
  RobotModel() = default;
  void index_links();
  std::string name_;
  std::vector<std::string> joint_names_;
  std::vector<Link> links_;
  std::vector<std::pair<std::string, int>> link_order_;  ///< (name, index) sorted by name
  JointLimits limits_;
  std::vector<std::pair<int, int>> acm_;
  std::vector<std::pair<std::string, JointVector>> named_states_;
  std::vector<std::pair<std::string, std::vector<int>>> groups_;
  std::filesystem::path urdf_path_;
  std::vector<double> urdf_lower_, urdf_upper_, urdf_velocity_, urdf_effort_;  // as in the URDF
  friend class UrdfLoader;
};

}  // namespace recede
