#include "kd_tree.hpp"

#include <algorithm>
#include <limits>

namespace recede::planners {

KdTree::KdTree(int linear_threshold, int bucket_size)
    : linear_threshold_(std::max(linear_threshold, 1)), bucket_size_(std::max(bucket_size, 2)) {}

void KdTree::clear() {
  points_.clear();
  flat_.clear();
  dead_.clear();
  nodes_.clear();
  dim_ = 0;
}

int KdTree::add(const JointVector& point) {
  const int index = size();
  if (index == 0) dim_ = static_cast<int>(point.size());
  points_.push_back(point);
  flat_.insert(flat_.end(), point.data(), point.data() + point.size());
  dead_.push_back(0);
  if (!nodes_.empty()) {
    insert(index);
  } else if (size() >= linear_threshold_) {
    nodes_.emplace_back();  // root leaf
    for (int i = 0; i < size(); ++i) insert(i);
  }
  return index;
}

void KdTree::insert(int index) {
  const JointVector& p = points_[static_cast<std::size_t>(index)];
  int n = 0;
  while (nodes_[static_cast<std::size_t>(n)].split_dim >= 0) {
    const Node& node = nodes_[static_cast<std::size_t>(n)];
    n = p[node.split_dim] < node.split ? node.left : node.right;
  }
  nodes_[static_cast<std::size_t>(n)].bucket.push_back(index);
  if (static_cast<int>(nodes_[static_cast<std::size_t>(n)].bucket.size()) > bucket_size_)
    split_leaf(n);
}

void KdTree::split_leaf(int n) {
  std::vector<int> bucket = std::move(nodes_[static_cast<std::size_t>(n)].bucket);
  nodes_[static_cast<std::size_t>(n)].bucket.clear();
  const int dim = static_cast<int>(points_[static_cast<std::size_t>(bucket.front())].size());
  int best_dim = 0;
  double best_spread = -1.0;
  for (int d = 0; d < dim; ++d) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int i : bucket) {
      const double v = points_[static_cast<std::size_t>(i)][d];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (hi - lo > best_spread) {
      best_spread = hi - lo;
      best_dim = d;
    }
  }
  if (!(best_spread > 0.0)) {  // identical points: keep an oversized leaf
    nodes_[static_cast<std::size_t>(n)].bucket = std::move(bucket);
    return;
  }
  std::vector<double> values;
  values.reserve(bucket.size());
  for (int i : bucket) values.push_back(points_[static_cast<std::size_t>(i)][best_dim]);
  auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  double split = *mid;
  if (split <= *std::min_element(values.begin(), values.end())) {
    // Median equals the minimum: split just above it so both sides are non-empty.
    double next = std::numeric_limits<double>::infinity();
    for (double v : values)
      if (v > split) next = std::min(next, v);
    split = 0.5 * (split + next);
  }
  Node left, right;
  for (int i : bucket) {
    (points_[static_cast<std::size_t>(i)][best_dim] < split ? left : right).bucket.push_back(i);
  }
  const int li = static_cast<int>(nodes_.size());
  nodes_.push_back(std::move(left));
  nodes_.push_back(std::move(right));
  Node& node = nodes_[static_cast<std::size_t>(n)];
  node.split_dim = best_dim;
  node.split = split;
  node.left = li;
  node.right = li + 1;
}

double KdTree::dist2(int i, const double* q, double bound) const {
  const double* p = flat_.data() + static_cast<std::ptrdiff_t>(i) * dim_;
  double d2 = 0.0;
  int d = 0;
  // Four terms at a time, then the bound test: a partial sum only grows.
  for (; d + 4 <= dim_; d += 4) {
    const double a = p[d] - q[d], b = p[d + 1] - q[d + 1], c = p[d + 2] - q[d + 2],
                 e = p[d + 3] - q[d + 3];
    d2 += (a * a + b * b) + (c * c + e * e);
    if (d2 > bound) return d2;
  }
  for (; d < dim_; ++d) {
    const double a = p[d] - q[d];
    d2 += a * a;
  }
  return d2;
}

void KdTree::search(int n, const double* q, double rd, double* off, int& best,
                    double& best_d2) const {
  const Node& node = nodes_[static_cast<std::size_t>(n)];
  if (node.split_dim < 0) {
    for (int i : node.bucket) {
      if (dead_[static_cast<std::size_t>(i)] != 0) continue;
      const double d2 = dist2(i, q, best_d2);
      if (d2 < best_d2 || (d2 == best_d2 && i < best)) {
        best_d2 = d2;
        best = i;
      }
    }
    return;
  }
  const int dim = node.split_dim;
  const double diff = q[dim] - node.split;
  const int near = diff < 0.0 ? node.left : node.right;
  const int far = diff < 0.0 ? node.right : node.left;
  search(near, q, rd, off, best, best_d2);
  // The far cell is at least |diff| away along dim; replace this dimension's old offset.
  const double old = off[dim];
  const double rd_far = rd - old * old + diff * diff;
  if (rd_far <= best_d2) {
    off[dim] = diff;
    search(far, q, rd_far, off, best, best_d2);
    off[dim] = old;
  }
}

void KdTree::remove(int index) { dead_.at(static_cast<std::size_t>(index)) = 1; }

int KdTree::nearest(const JointVector& q) const {
  if (points_.empty()) return -1;
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  const double* qd = q.data();
  if (nodes_.empty()) {
    for (int i = 0; i < size(); ++i) {
      if (dead_[static_cast<std::size_t>(i)] != 0) continue;
      const double d2 = dist2(i, qd, best_d2);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = i;
      }
    }
    return best;
  }
  double off[kMaxDof] = {};
  search(0, qd, 0.0, off, best, best_d2);
  return best;
}

}  // namespace recede::planners
