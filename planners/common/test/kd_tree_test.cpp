#include "kd_tree.hpp"

#include <random>

#include <gtest/gtest.h>

namespace recede::planners {
namespace {

TEST(KdTree, MatchesLinearScanOnRandomPoints) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int dim : {1, 3, 7}) {
    KdTree tree(64, 8);
    std::vector<JointVector> points;
    for (int n = 0; n < 3000; ++n) {
      JointVector p(dim);
      for (int d = 0; d < dim; ++d) p[d] = u(rng);
      // Clustered and duplicated points too (RRT trees are not uniform).
      if (n % 7 == 0 && !points.empty()) p = points[static_cast<std::size_t>(n / 2)];
      points.push_back(p);
      EXPECT_EQ(tree.add(p), n);
    }
    EXPECT_TRUE(tree.uses_tree());
    for (int k = 0; k < 300; ++k) {
      JointVector qv(dim);
      for (int d = 0; d < dim; ++d) qv[d] = u(rng);
      double best = 1e300;
      for (const auto& p : points) best = std::min(best, (p - qv).squaredNorm());
      const int got = tree.nearest(qv);
      ASSERT_GE(got, 0);
      EXPECT_DOUBLE_EQ((tree.point(got) - qv).squaredNorm(), best) << "dim " << dim;
    }
  }
}

TEST(KdTree, RemovedPointsAreNeverNearest) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int n : {20, 2000}) {  // the linear scan and the tree
    KdTree tree(64, 8);
    std::vector<JointVector> points;
    for (int i = 0; i < n; ++i) {
      JointVector p(7);
      for (int d = 0; d < 7; ++d) p[d] = u(rng);
      points.push_back(p);
      tree.add(p);
    }
    std::vector<bool> gone(static_cast<std::size_t>(n), false);
    for (int i = 0; i < n; i += 3) {
      tree.remove(i);
      gone[static_cast<std::size_t>(i)] = true;
    }
    for (int k = 0; k < 200; ++k) {
      JointVector qv(7);
      for (int d = 0; d < 7; ++d) qv[d] = u(rng);
      // A removed point's exact coordinates must not come back either.
      if (k % 10 == 0) qv = points[static_cast<std::size_t>(3 * (k / 10) % n)];
      double best = 1e300;
      for (int i = 0; i < n; ++i)
        if (!gone[static_cast<std::size_t>(i)])
          best = std::min(best, (points[static_cast<std::size_t>(i)] - qv).squaredNorm());
      const int got = tree.nearest(qv);
      ASSERT_GE(got, 0);
      EXPECT_TRUE(tree.removed(got) == false) << "n " << n;
      EXPECT_DOUBLE_EQ((tree.point(got) - qv).squaredNorm(), best) << "n " << n;
    }
  }
  KdTree one;
  one.add(JointVector::Zero(2));
  one.remove(0);
  EXPECT_EQ(one.nearest(JointVector::Zero(2)), -1);
}

// The scan's float pre-pass must never change the answer: the same index as the k-d tree (both
// exact, ties to the lowest index) on near-ties, duplicates, large coordinates and removed points.
TEST(KdTree, ScanAnswersExactlyAsTheTree) {
  std::mt19937_64 rng(5);
  for (double scale : {1.0, 1e3}) {
    std::uniform_real_distribution<double> u(-3.0 * scale, 3.0 * scale);
    KdTree scan(KdTree::kMaxLinear), tree(1, 8);
    std::vector<JointVector> points;
    for (int n = 0; n < 2500; ++n) {
      JointVector p(7);
      for (int d = 0; d < 7; ++d) p[d] = u(rng);
      if (n % 5 == 0 && n > 0) {  // a near-duplicate (below float resolution) or a duplicate
        p = points[static_cast<std::size_t>(n / 3)];
        if (n % 10 == 0) p[n % 7] += 1e-9 * scale;
      }
      points.push_back(p);
      scan.add(p);
      tree.add(p);
    }
    for (int i = 0; i < 2500; i += 11) {
      scan.remove(i);
      tree.remove(i);
    }
    EXPECT_FALSE(scan.uses_tree());
    EXPECT_TRUE(tree.uses_tree());
    for (int k = 0; k < 600; ++k) {
      JointVector qv(7);
      for (int d = 0; d < 7; ++d) qv[d] = u(rng);
      if (k % 3 == 0) {  // right on, or a hair from, a stored point: the float distances tie
        qv = points[static_cast<std::size_t>((37 * k) % 2500)];
        if (k % 2 == 0) qv[k % 7] += 3e-9 * scale;
      }
      const int a = scan.nearest(qv), b = tree.nearest(qv);
      ASSERT_GE(a, 0);
      EXPECT_EQ(a, b) << "scale " << scale << " query " << k;
    }
  }
}

TEST(KdTree, EmptyAndSmall) {
  KdTree tree;
  JointVector a(2);
  a << 1.0, 2.0;
  EXPECT_EQ(tree.nearest(a), -1);
  tree.add(a);
  EXPECT_EQ(tree.nearest(JointVector::Zero(2)), 0);
  EXPECT_FALSE(tree.uses_tree());
}

}  // namespace
}  // namespace recede::planners
