#pragma once
// KdTree: incremental nearest-neighbour structure over joint space (Euclidean metric) for tree
// planners. A SIMD scan answers queries while the set is small (up to `linear_threshold` points:
// single-precision distances of 8 points at a time over a float copy, then the exact
// double-precision distance of every point the float error bound cannot rule out); past it a
// bucket k-d tree is built and grown (a full bucket splits at the median of its widest
// dimension), so queries stay logarithmic-ish without rebuilding. Coordinates are also kept in
// one contiguous array (stride = dimension) for the distance loops; the search prunes a subtree
// by the squared distance from the query to its cell (the incremental bound of Arya & Mount),
// and a leaf's distance loop stops once a partial sum exceeds the best so far. Exact: the answer
// is the linear scan's (ties: the lowest index). Removed points stay in the structure, skipped by
// queries. Not thread-safe.
#include <vector>

#include <recede/types.hpp>

namespace recede::planners {

class KdTree final {
 public:
  /// Largest linear_threshold: a scan's cost grows linearly, so large sets always get the tree.
  static constexpr int kMaxLinear = 4096;
  /// linear_threshold is clamped to [1, kMaxLinear]. In 7-D the scan beats the tree up to a few
  /// thousand points (bench/nn_bench.cpp), so the default scans up to kMaxLinear.
  explicit KdTree(int linear_threshold = kMaxLinear, int bucket_size = 12);

  /// Adds a point; its index is the previous size(). All points must have the same size.
  int add(const JointVector& point);
  /// Index of the live point closest to q (ties: the lowest index), or -1 when none is live.
  /// Precondition: q.size() equals the points' size.
  int nearest(const JointVector& q) const;
  /// Removes point `index` from future nearest() answers (its index and point() stay valid).
  void remove(int index);
  bool removed(int index) const { return dead_[static_cast<std::size_t>(index)] != 0; }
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
  /// rd: squared distance from q to node n's cell; off[d]: q's offset from the cell along d.
  void search(int n, const double* q, double rd, double* off, int& best, double& best_d2) const;
  /// Squared distance of point i to q, or a value > bound once it exceeds bound.
  double dist2(int i, const double* q, double bound) const;
  /// The exact linear scan's answer via the float pre-pass (size() <= kMaxLinear).
  int scan(const double* q) const;
  int exact_scan(const double* q) const;
  /// Point index's first coordinate in lanes_ (the next dimension is kBlock floats further).
  float* lane_of(int index);

  int linear_threshold_;
  int bucket_size_;
  int dim_ = 0;
  std::vector<JointVector> points_;
  std::vector<double> flat_;  // points_ coordinates, dim_ per point
  std::vector<char> dead_;    // per point: removed
  /// Float copy for the scan, blocks of 8 points: [block][dim][8]; removed and padding lanes +inf.
  std::vector<float> lanes_;
  double max_abs_ = 0.0;     // largest |coordinate| added (the float error bound's scale)
  std::vector<Node> nodes_;  // nodes_[0] is the root once built
};

}  // namespace recede::planners
