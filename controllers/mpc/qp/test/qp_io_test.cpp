#include "recede/mpc/qp_io.hpp"

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "recede/mpc/jerk_qp.hpp"
#include "test_support.hpp"

namespace recede::mpc {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Minimal parse of a numeric JSON array following "key": into a vector.
std::vector<double> array_after(const std::string& s, const std::string& key) {
  std::vector<double> out;
  size_t pos = s.find("\"" + key + "\":[");
  if (pos == std::string::npos) return out;
  pos = s.find('[', pos) + 1;
  const size_t end = s.find(']', pos);
  std::stringstream ss(s.substr(pos, end - pos));
  std::string tok;
  while (std::getline(ss, tok, ',')) out.push_back(std::stod(tok));
  return out;
}

TEST(QpIoTest, StandardFormHasExpectedShapeAndOptimumOfGiSolution) {
  std::mt19937_64 rng(21);
  const JerkQpProblem p = testing::random_panda_problem(rng, 2.0, 10);
  JerkQpStandardForm f;
  ASSERT_TRUE(build_jerk_qp_standard_form(p, f));
  const int n = 7, nh = 10;
  EXPECT_EQ(f.qp.p.rows(), 3 * n * nh + n * (nh + 1));
  EXPECT_EQ(f.qp.a.rows(), 3 * n * nh + 3 * n + 3 * n * (nh - 1) + n * (nh + 1));
  // the GI solution mapped into v is feasible for (A, l, u) and has the same cost
  JerkQpSolver gi;
  gi.setup(n, nh);
  JerkQpSolution sol;
  ASSERT_EQ(gi.solve(p, sol), JerkQpStatus::solved);
  Eigen::VectorXd v(f.qp.q.size());
  const double h = p.h_s;
  for (int k = 1; k <= nh; ++k)
    for (int r = 0; r < 3 * n; ++r) v(f.state_index(k, r)) = sol.x(r, k) * std::pow(h, r / n);
  for (int k = 0; k <= nh; ++k)
    for (int j = 0; j < n; ++j) v(f.input_index(k, j)) = sol.u(j, k) * h * h * h;
  const Eigen::VectorXd av = f.qp.a * v;
  for (int i = 0; i < av.size(); ++i) {
    EXPECT_GE(av(i), f.qp.l(i) - 1e-9) << i;
    EXPECT_LE(av(i), f.qp.u(i) + 1e-9) << i;
  }
  const Eigen::SparseMatrix<double> pu = f.qp.p.triangularView<Eigen::Upper>();
  // P holds the upper triangle: P v = (U + Uᵀ − diag) v
  Eigen::VectorXd pv = pu * v + Eigen::SparseMatrix<double>(pu.transpose()) * v;
  for (int i = 0; i < v.size(); ++i) pv(i) -= f.qp.p.coeff(i, i) * v(i);
  const double obj = 0.5 * v.dot(pv) + f.qp.q.dot(v) + f.cost_offset;
  EXPECT_NEAR(obj, sol.cost, 1e-9 * (1 + sol.cost));
  Eigen::MatrixXd u, x;
  jerk_solution_from_standard_form(f, v, p.x0, u, x);
  EXPECT_LT((u - sol.u).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((x - sol.x).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_FALSE(build_jerk_qp_standard_form(JerkQpProblem{}, f));
}

TEST(QpIoTest, JsonRoundTripsFullPrecision) {
  SparseQp qp;
  qp.p.resize(2, 2);
  qp.p.insert(0, 0) = 1.0 / 3.0;
  qp.p.insert(0, 1) = 0.1;
  qp.p.insert(1, 0) = 0.1;  // lower part is not written
  qp.p.insert(1, 1) = 2.0;
  qp.a.resize(1, 2);
  qp.a.insert(0, 1) = -7.25;
  qp.q = Eigen::Vector2d(std::acos(-1.0), -1e-17);
  qp.l = Eigen::VectorXd::Constant(1, -1e30);
  qp.u = Eigen::VectorXd::Constant(1, 0.125);
  const std::string path = ::testing::TempDir() + "qp_io_test.json";
  ASSERT_TRUE(write_qp_json(path, qp, Eigen::Vector2d(1.0 / 7.0, 2.0), Eigen::VectorXd(),
                            "solved"));
  const std::string s = slurp(path);
  EXPECT_NE(s.find("\"status\":\"solved\""), std::string::npos);
  EXPECT_NE(s.find("\"P\":{\"rows\":2,\"cols\":2,\"i\":[0,0,1],\"j\":[0,1,1]"), std::string::npos);
  const auto q = array_after(s, "q");
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q[0], std::acos(-1.0));
  EXPECT_EQ(q[1], -1e-17);
  const auto x = array_after(s, "x");
  ASSERT_EQ(x.size(), 2u);
  EXPECT_EQ(x[0], 1.0 / 7.0);
  EXPECT_EQ(array_after(s, "l")[0], -kAdmmInfinity);
  EXPECT_NE(s.find("\"y\":[]"), std::string::npos);
  const auto pv = array_after(s, "v");
  ASSERT_EQ(pv.size(), 3u);
  EXPECT_EQ(pv[0], 1.0 / 3.0);
  std::remove(path.c_str());
  EXPECT_FALSE(write_qp_json("/nonexistent-dir/x.json", qp, {}, {}, "x"));
}

}  // namespace
}  // namespace recede::mpc
