#pragma once
// FCL 0.7 collision backend: the robot's collision geometry (primitives, and meshes as BVHs)
// against the scene's obstacles (primitives, meshes as BVHs, OctoMap octrees as fcl::OcTreed),
// plus self-collision between non-allowed link pairs.
// Threading: one object per thread (queries use scratch state); clone() for another thread.
// No FCL types in this header.
#include <map>
#include <memory>
#include <string>

#include <recede/collision.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

namespace recede::collision {

struct FclOptions {
  /// Safety margin around every robot body [m]: primitives are inflated (boxes and cylinders
  /// grow on every face, so the inflated shape contains all points within padding), meshes count
  /// as colliding when closer than their padding. distance() reports distance minus padding.
  double padding_m = 0.0;
  /// Extra margin per link name, added to padding_m [m] (names must exist in the robot).
  std::map<std::string, double> link_padding_m;
  bool self_collision = true;  ///< check non-allowed robot link pairs
  /// Apply the padding to self-collision pairs too (default: padding is a margin to obstacles;
  /// self-collision uses the unpadded geometry).
  bool self_padding = false;
  bool use_meshes = true;  ///< robot mesh geometry as BVHs (else a mesh link is an error)
  /// Octree cells with occupancy probability >= this are obstacles; others (and unknown space)
  /// are free. In [0.5, 1).
  double occupancy_threshold = 0.5;
  /// When > 0, motion_valid samples the segment so that no robot point moves farther than this
  /// between samples [m] (in addition to the joint-space resolution). With padding >= max_step_m/2
  /// the unpadded robot is then collision-free along the whole segment.
  double max_step_m = 0.0;
  /// Narrow phase for primitive-primitive pairs (sphere, capsule, box, cylinder): recede's
  /// allocation-free GJK/EPA (convex.hpp), or FCL's own (libccd: allocates per pair; use it for an
  /// independent check). Meshes and octrees always go through FCL.
  enum class NarrowPhase { kGjk, kFcl };
  NarrowPhase narrow_phase = NarrowPhase::kGjk;
};

class FclChecker final : public CollisionChecker, public MovingObstacles {
 public:
  /// Builds the FCL model. Throws ConfigError when a mesh cannot be loaded (naming the file).
  FclChecker(const RobotModel& robot, const Scene& scene, const FclOptions& options);
  ~FclChecker() override;
  std::unique_ptr<CollisionChecker> clone() const override;
  std::string body_name(int body) const override;
  /// Moves the obstacles of this object (clones made later copy the current poses): transforms
  /// and culling spheres are updated, nothing is rebuilt.
  void set_obstacle_poses(const std::vector<Pose>& X_WO) override;
  int num_robot_geometries() const;
  int num_self_pairs() const;
  /// Per joint i (q order): an upper bound r_i on the distance of any (padded) robot point moved
  /// by joint i from its axis, valid in every configuration [m] (1 for prismatic joints). A
  /// straight joint-space move dq displaces no robot point farther than sum_i r_i |dq_i|.
  const JointVector& joint_reach_m() const;
  /// Samples motion_valid uses for q0 -> q1 (segments, so samples = this + 1).
  int motion_segments(const JointVector& q0, const JointVector& q1, double resolution_rad) const;

 private:
  struct Model;  // immutable, shared between clones
  struct Scratch;
  FclChecker(std::shared_ptr<const Model> model);
  bool do_in_collision(const JointVector& q) override;
  DistanceResult do_distance(const JointVector& q) override;
  /// The default bisection-order check; with max_step_m > 0 the number of samples also bounds
  /// every robot point's Cartesian displacement between samples by max_step_m (see
  /// joint_reach_m).
  bool do_motion_valid(const JointVector& q0, const JointVector& q1,
                       double resolution_rad) override;
  std::shared_ptr<const Model> model_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace recede::collision
