#include "kd_tree.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace recede::planners {
namespace {

constexpr int kBlock = 8;  // points per float block
typedef float F8 __attribute__((vector_size(32)));
typedef std::int32_t I8 __attribute__((vector_size(32)));

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define RECEDE_SCAN_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define RECEDE_SCAN_CLONES
#endif

// Per lane l over the blocks ([block][dim][8]): the smallest squared float distance to qf (min1),
// the block holding it (at), and the second smallest (min2; a tie of the smallest counts as it).
// kDim > 0: the dimension fixed at compile time (the query's broadcasts stay in registers).
template <int kDim>
__attribute__((always_inline)) inline void scan_blocks_impl(const float* lanes, int blocks, int dim,
                                                            const float* qf, float* min1,
                                                            float* min2, std::int32_t* at) {
  const int n = kDim > 0 ? kDim : dim;
  F8 qv[kMaxDof];
  for (int d = 0; d < n; ++d) qv[d] = F8{} + qf[d];
  const float inf = std::numeric_limits<float>::infinity();
  F8 m1 = F8{} + inf, m2 = m1;
  I8 idx = I8{};
  for (int b = 0; b < blocks; ++b) {
    const float* p = lanes + static_cast<std::ptrdiff_t>(b) * n * kBlock;
    F8 acc = F8{};
    for (int d = 0; d < n; ++d) {
      F8 v;
      std::memcpy(&v, p + std::ptrdiff_t{kBlock} * d, sizeof v);
      const F8 x = qv[d] - v;
      acc += x * x;
    }
    const I8 lower = acc < m1;
    m2 = lower ? m1 : (acc < m2 ? acc : m2);
    m1 = lower ? acc : m1;
    idx = lower ? I8{} + b : idx;
  }
  std::memcpy(min1, &m1, sizeof m1);
  std::memcpy(min2, &m2, sizeof m2);
  std::memcpy(at, &idx, sizeof idx);
}

RECEDE_SCAN_CLONES void scan_blocks(const float* lanes, int blocks, int dim, const float* qf,
                                    float* min1, float* min2, std::int32_t* at) {
  switch (dim) {  // the arm sizes that matter get an unrolled loop
    case 6:
      return scan_blocks_impl<6>(lanes, blocks, dim, qf, min1, min2, at);
    case 7:
      return scan_blocks_impl<7>(lanes, blocks, dim, qf, min1, min2, at);
    default:
      return scan_blocks_impl<0>(lanes, blocks, dim, qf, min1, min2, at);
  }
}

}  // namespace

KdTree::KdTree(int linear_threshold, int bucket_size)
    : linear_threshold_(std::clamp(linear_threshold, 1, kMaxLinear)),
      bucket_size_(std::max(bucket_size, 2)) {}

void KdTree::clear() {
  points_.clear();
  flat_.clear();
  dead_.clear();
  lanes_.clear();
  max_abs_ = 0.0;
  nodes_.clear();
  dim_ = 0;
}

int KdTree::add(const JointVector& point) {
  const int index = size();
  if (index == 0) dim_ = static_cast<int>(point.size());
  points_.push_back(point);
  flat_.insert(flat_.end(), point.data(), point.data() + point.size());
  dead_.push_back(0);
  if (index % kBlock == 0)
    lanes_.resize(lanes_.size() + static_cast<std::size_t>(dim_ * kBlock),
                  std::numeric_limits<float>::infinity());
  float* lane = lane_of(index);
  for (int d = 0; d < dim_; ++d) {
    lane[std::ptrdiff_t{kBlock} * d] = static_cast<float>(point[d]);
    max_abs_ = std::max(max_abs_, std::abs(point[d]));
  }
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

void KdTree::remove(int index) {
  dead_.at(static_cast<std::size_t>(index)) = 1;
  float* lane = lane_of(index);
  for (int d = 0; d < dim_; ++d)
    lane[std::ptrdiff_t{kBlock} * d] = std::numeric_limits<float>::infinity();
}

float* KdTree::lane_of(int index) {
  return lanes_.data() + static_cast<std::ptrdiff_t>(index / kBlock) * dim_ * kBlock +
         index % kBlock;
}

int KdTree::exact_scan(const double* q) const {
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size(); ++i) {
    if (dead_[static_cast<std::size_t>(i)] != 0) continue;
    const double d2 = dist2(i, q, best_d2);
    if (d2 < best_d2 || best < 0) {
      best_d2 = d2;
      best = i;
    }
  }
  return best;
}

int KdTree::scan(const double* q) const {
  float qf[kMaxDof] = {};
  double q_abs = 0.0;
  for (int d = 0; d < dim_; ++d) {
    qf[d] = static_cast<float>(q[d]);
    q_abs = std::max(q_abs, std::abs(q[d]));
  }
  const int blocks = (size() + kBlock - 1) / kBlock;
  float min1[kBlock], min2[kBlock];
  std::int32_t at[kBlock];
  scan_blocks(lanes_.data(), blocks, dim_, qf, min1, min2, at);
  const float minf = *std::min_element(min1, min1 + kBlock);
  if (!std::isfinite(minf) || !std::isfinite(q_abs)) return exact_scan(q);  // overflow, NaN, none
  // Float error bound: each difference is off by at most u (|p| + |q|) (1 + u) + u |x| (two
  // roundings to float and the subtraction), so a distance by E + u d; the float sum of squares by
  // a relative (dim + 2) u. Every point whose exact distance can be <= the exact minimum has a
  // float distance <= thr.
  const double u = 0x1p-24;
  const double e_abs = 2.0 * std::sqrt(static_cast<double>(dim_)) * u * (max_abs_ + q_abs);
  const double eps = 4.0 * (dim_ + 2) * u;
  const double d_hi = (std::sqrt(static_cast<double>(minf)) / (1.0 - eps) + e_abs) / (1.0 - u);
  const double t = (1.0 + eps) * ((1.0 + u) * d_hi + e_abs);
  const float thr =
      std::nextafter(static_cast<float>(t * t), std::numeric_limits<float>::infinity());
  // Only each lane's smallest can pass unless some lane's second smallest does too (near ties,
  // duplicates): then the exact scan decides.
  for (int l = 0; l < kBlock; ++l)
    if (min2[l] <= thr) return exact_scan(q);
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int l = 0; l < kBlock; ++l) {
    if (!(min1[l] <= thr)) continue;
    const int i = kBlock * at[l] + l;  // live: removed and padding lanes are +inf
    const double d2 = dist2(i, q, std::numeric_limits<double>::infinity());
    if (d2 < best_d2 || (d2 == best_d2 && i < best)) {
      best_d2 = d2;
      best = i;
    }
  }
  return best;
}

int KdTree::nearest(const JointVector& q) const {
  if (points_.empty()) return -1;
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  const double* qd = q.data();
  if (nodes_.empty()) return scan(qd);
  double off[kMaxDof] = {};
  search(0, qd, 0.0, off, best, best_d2);
  return best;
}

}  // namespace recede::planners
