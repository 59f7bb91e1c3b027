#pragma once
// FCL 0.7 collision backend: the robot's collision geometry (primitives, and meshes as BVHs)
// against the scene's obstacles, plus self-collision between non-allowed link pairs.
// Threading: one object per thread (queries use scratch state); clone() for another thread.
// No FCL types in this header.
#include <memory>
#include <string>

#include <recede/collision.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

namespace recede::collision {

struct FclOptions {
  double padding_m = 0.0;      ///< inflates every robot primitive by this much [m]
  bool self_collision = true;  ///< check non-allowed robot link pairs
  bool use_meshes = true;      ///< robot mesh geometry as BVHs (else a mesh link is an error)
};

class FclChecker final : public CollisionChecker {
 public:
  /// Builds the FCL model. Throws ConfigError when a mesh cannot be loaded (naming the file).
  FclChecker(const RobotModel& robot, const Scene& scene, const FclOptions& options);
  ~FclChecker() override;
  bool in_collision(const JointVector& q) override;
  DistanceResult distance(const JointVector& q) override;
  std::unique_ptr<CollisionChecker> clone() const override;
  std::string body_name(int body) const override;
  int num_robot_geometries() const;
  int num_self_pairs() const;

 private:
  struct Model;  // immutable, shared between clones
  struct Scratch;
  FclChecker(std::shared_ptr<const Model> model);
  std::shared_ptr<const Model> model_;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace recede::collision
