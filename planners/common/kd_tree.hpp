#pragma once
// KdTree: incremental nearest-neighbour structure over joint space (Euclidean metric) for tree
// planners. A linear scan answers queries while the set is small; past `linear_threshold` points a
// bucket k-d tree is built and grown (a full bucket splits at the median of its widest
// dimension), so queries stay logarithmic-ish without rebuilding. Not thread-safe.
#include <vector>

#include <recede/types.hpp>

namespace recede::planners {

class KdTree final {
 public:
  explicit KdTree(int linear_threshold = 64, int bucket_size = 12);

  /// Adds a point; its index is the previous size(). All points must have the same size.
  int add(const JointVector& point);
  /// Index of the point closest to q (ties: the lowest index), or -1 when empty.
  int nearest(const JointVector& q) const;
  int size() const noexcept { return static_cast<int>(points_.size()); }
  const JointVector& point(int index) const { return points_[static_cast<std::size_t>(index)]; }
  void clear();
  /// True once queries use the tree rather than the linear scan (for tests).
  bool uses_tree() const noexcept { return !nodes_.empty(); }

 private:
  struct Node {
    int split_dim = -1;  ///< -1: leaf
    double split = 0.0;
    int left = -1, right = -1;
    std::vector<int> bucket;  ///< leaf only
  };
  void insert(int index);
  void split_leaf(int node);
  void search(int node, const JointVector& q, int& best, double& best_d2) const;

  int linear_threshold_;
  int bucket_size_;
  std::vector<JointVector> points_;
  std::vector<Node> nodes_;  // nodes_[0] is the root once built
};

}  // namespace recede::planners
