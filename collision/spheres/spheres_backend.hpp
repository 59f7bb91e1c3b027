#pragma once
// `spheres` collision backend: the robot as spheres per link (a SphereModel, e.g. from
// `recede spherize`), obstacles as primitives: boxes, cylinders (exact sphere-cylinder test),
// spheres, capsules; a mesh obstacle becomes boxes (in its own frame) whose union contains every
// point of its triangles, so it is conservative w.r.t. fcl's triangle-based mesh verdicts, and
// that hug its surface (not its interior; see mesh_surface_boxes); an octree obstacle (.bt/.ot)
// becomes one box per occupied leaf. Self-collision: sphere-sphere between
// non-allowed link pairs. Conservative: never "free" where a robot sphere overlaps an obstacle.
// Queries pose links one at a time (FK only as far as needed) and stop on the first hit.
// Threading: the model is immutable and shared by clones; queries keep their scratch on the
// stack, except motion_valid's per-pair inflation array (one per object). One object per thread
// (that array and the base class's check counter are not shared-safe); clone() is cheap.
// No Eigen/Dense, FCL or octomap types in this header.
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <recede/collision.hpp>
#include <recede/collision/sphere_model.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

namespace recede::collision {

struct SpheresOptions {
  std::filesystem::path model;  ///< sphere model YAML (required unless a SphereModel is given)
  double padding_m = 0.0;       ///< inflates every robot sphere [m]
  bool self_collision = true;   ///< check non-allowed robot link pairs
  /// When false (default), a link with collision geometry but no spheres is a ConfigError.
  bool allow_missing_links = false;
  /// Extra link pairs whose self-collision is NOT checked, on top of the robot's allowed pairs
  /// (URDF adjacency + SRDF). An explicit relaxation for pairs that a covering (fatter) model
  /// makes touch although the exact geometry never does; unknown link names are ConfigErrors.
  std::vector<std::pair<std::string, std::string>> extra_allowed_pairs;
  /// Which float kernel: kAuto = the widest this CPU runs (AVX-512: 16 lanes, else AVX2: 8, else
  /// portable: 8); kAvx2 caps it at AVX2, kPortable is the baseline-ISA kernel even where the CPU
  /// has AVX2+FMA (tests and comparisons). Every choice gives the same verdicts.
  enum class Simd { kAuto, kAvx2, kPortable };
  Simd simd = Simd::kAuto;
  /// motion_valid through the batched kernel (false: the core's sample-by-sample default, for
  /// comparisons; the verdicts are identical).
  bool batched_motion = true;
  /// motion_valid certifies runs of consecutive samples at once when their spheres move little
  /// (see kCertifyInflation_m); false: every sample through the kernel. Same verdicts.
  bool interval_certificates = true;
  /// A BVH over every near-obstacle list of at least 16 entries (a mesh's surface boxes), so a
  /// link group walks the boxes near it instead of testing each; false: every list in order
  /// (for comparisons). Same verdicts.
  bool obstacle_bvh = true;
  /// Mesh obstacles: smallest box edge of the surface subdivision [m], in [0.001, 1].
  double mesh_voxel_m = 0.02;
  /// Mesh obstacles: a surface piece at most this thick along its normal axis (and filling its
  /// cell) is one box; slanted faces are inflated by up to this (0: only exactly axis-aligned
  /// faces stop before mesh_voxel_m) [m], in [0, 0.1].
  double mesh_slab_m = 0.01;
  /// The kernel's middle level: a link's spheres in clusters of at most this many, each gated
  /// by its bounding sphere (a link with at most this many spheres: its bound alone), in [1, 512].
  int cluster_spheres = 8;
};

/// A mesh's surface as axis-aligned boxes {lo x, y, z, hi x, y, z} in the mesh frame [m]: the
/// triangles, grouped by orientation, are split recursively (a cell = the AABB of the surface
/// pieces in it, pieces clipped by Sutherland-Hodgman) until a cell is at most voxel_m long, or
/// at most slab_m thick and filled by its pieces; cells whose union is a box are merged; every
/// box is padded by kMeshBoxPad_m. The union contains every point of every triangle (not the
/// enclosed volume: conservative w.r.t. triangle-intersection verdicts such as fcl's).
/// docs/spheres.md §2. Throws std::invalid_argument for voxel_m <= 0 or slab_m < 0.
std::vector<std::array<double, 6>> mesh_surface_boxes(
    const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<int, 3>>& triangles,
    double voxel_m, double slab_m);
/// Padding of every mesh box against rounding [m].
inline constexpr double kMeshBoxPad_m = 1e-6;
/// Smallest accepted SpheresOptions::mesh_voxel_m [m].
inline constexpr double kMinMeshVoxel_m = 0.001;

class SpheresChecker final : public CollisionChecker {
 public:
  /// Loads options.model. Throws ConfigError: missing/malformed file, radius <= 0, a link the
  /// robot lacks (named), unsupported obstacle data, more than 64 links / 512 spheres.
  SpheresChecker(const RobotModel& robot, const Scene& scene, const SpheresOptions& options);
  /// With an in-memory model (options.model ignored).
  SpheresChecker(const RobotModel& robot, const Scene& scene, const SphereModel& spheres,
                 const SpheresOptions& options);
  ~SpheresChecker() override;

  /// Blocks of 16 (AVX-512) or 8 (AVX2, else the portable build) configurations in single
  /// precision. Conservative w.r.t. in_collision: radii are inflated by kFloatSlack_m to absorb
  /// rounding. out[i] = qs[i] in collision. Precondition: every qs[i].size() == dof. Counts
  /// `count` checks.
  void in_collision_batch(const JointVector* qs, int count, bool* out);
  std::unique_ptr<CollisionChecker> clone() const override;
  /// "panda_link3/2" (sphere 2 of that link) or "obstacle:NAME".
  std::string body_name(int body) const override;

  int num_spheres() const;
  int num_self_pairs() const;
  int num_obstacle_primitives() const;
  bool uses_avx2() const;  ///< the AVX2 or the AVX-512 kernel
  /// Configurations per float kernel block: 16 with the AVX-512 kernel, else 8.
  int lanes() const;

  /// Added to every radius in the single-precision batch kernel [m].
  static constexpr double kFloatSlack_m = 5e-5;
  /// Added to every radius in the double kernel when a joint rotation was rounded to a signed
  /// permutation (entries within 1e-9 of 0 / +-1, e.g. URDF rpy 1.57079632679) [m].
  static constexpr double kSnapSlack_m = 1e-9;
  /// motion_valid: largest sphere inflation of an interval certificate [m] (<= the kernel's
  /// kMaxInflation_m, less the rounding allowance of motion_valid's static_assert).
  static constexpr double kCertifyInflation_m = 0.0195;

 private:
  struct Model;
  explicit SpheresChecker(std::shared_ptr<const Model> model);
  /// Double precision, exact primitive tests (the radii as given plus padding_m).
  bool do_in_collision(const JointVector& q) override;
  /// The CollisionChecker contract (every sample q0 + (q1 - q0) i / n, i = 0..n, n =
  /// ceil(max_j |q1_j - q0_j| / resolution_rad), the same samples as motion_valid_discrete),
  /// batched: the samples go lanes() per block in bisection order (endpoints, midpoint, quarters,
  /// ...) through the float kernel, which stops at the first colliding lane; a flagged block is
  /// confirmed sample by sample in double. So the verdict equals that of in_collision on every
  /// sample. Throws std::invalid_argument for resolution_rad <= 0.
  bool do_motion_valid(const JointVector& q0, const JointVector& q1,
                       double resolution_rad) override;
  /// Signed distance between robot spheres and obstacle primitives / non-allowed robot spheres
  /// (negative = penetration depth of the sphere).
  DistanceResult do_distance(const JointVector& q) override;
  static void build_pair_tables(Model& m, const RobotModel& robot, const std::vector<Pose>& X_fold);
  std::shared_ptr<const Model> model_;
  std::vector<float> pair_inflate_;  // motion_valid scratch: per self pair [m]
};

}  // namespace recede::collision
