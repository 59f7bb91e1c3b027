#pragma once
// Convex regions of joint space: named H-polytopes {q | A q <= b} [rad], their YAML files, and
// their growth from a seed using only collision checks (see iris.hpp) and the graph of their
// intersections (see region_graph.hpp). Rows of A are unit-norm, so b_i - a_i q is the distance
// [rad] of q from face i.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace recede::regions {

struct Polytope {
  std::string name;
  Eigen::MatrixXd a;     ///< F x n, unit-norm rows
  Eigen::VectorXd b;     ///< F [rad]
  Eigen::VectorXd seed;  ///< the collision-free configuration it was grown around (n) [rad]
  /// Upper bound on the collision fraction certified at generation (with `confidence`); < 0: none.
  double collision_fraction_bound = -1.0;
  double confidence = 0.0;
  int samples_checked = 0;  ///< collision checks spent growing it

  int dim() const noexcept { return static_cast<int>(a.cols()); }
  int faces() const noexcept { return static_cast<int>(a.rows()); }
  /// a_i q <= b_i + tol_rad for every face.
  bool contains(const Eigen::VectorXd& q, double tol_rad = 1e-9) const;
  /// min_i (b_i - a_i q): > 0 inside, the distance to the nearest face [rad].
  double depth(const Eigen::VectorXd& q) const;
  /// Appends the face a^T q <= b (a is normalised here; a must be non-zero).
  void add_face(const Eigen::VectorXd& a_row, double b_value);
};

/// A box as a polytope (2n faces), e.g. the joint limits shrunk by a margin.
Polytope box_polytope(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                      std::string name = "box");

/// The regions of one scene with the metadata saved beside them.
struct RegionSet {
  std::vector<Polytope> regions;
  std::vector<std::string> joint_names;  ///< may be empty (then only the dimension is checked)
  std::string scene;                     ///< free text: what the regions were computed for
  double margin_rad = 0.0;               ///< c-space margin they were grown with
};

/// Writes `schema: 1, scene, margin_rad, joint_names, regions: [{name, seed, a, b, ...}]`.
/// Throws std::runtime_error naming the file when it cannot be written.
void save_regions(const std::filesystem::path& file, const RegionSet& set);
/// Reads a file written by save_regions. Errors (missing file, malformed YAML, no regions, rows of
/// the wrong length, a region of another dimension, non-finite numbers, duplicate names) are
/// recede::ConfigError naming file:line:column and the key. expected_dof > 0 also checks the
/// dimension against the robot.
RegionSet load_regions(const std::filesystem::path& file, int expected_dof = 0);

}  // namespace recede::regions
