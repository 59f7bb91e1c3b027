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
