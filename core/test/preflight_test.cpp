// The pre-execution check of static runs (core/src/preflight.hpp): a controller rolled out on the
// triple integrator, every sample of its motion checked, long steps at the given resolution.
#include "../src/preflight.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include <recede/collision.hpp>
#include <recede/controller.hpp>
#include <recede/error.hpp>

namespace recede {
namespace {

// Collision when lo < q[0] < hi [rad]; records every configuration it is asked about.
class ThresholdChecker final : public CollisionChecker {
 public:
  explicit ThresholdChecker(double lo, double hi = 1e9) : threshold_(lo), hi_(hi) {}
  bool do_in_collision(const JointVector& q) override {
    asked.push_back(q);
    return q[0] > threshold_ && q[0] < hi_;
  }
  DistanceResult do_distance(const JointVector& q) override {
    DistanceResult d;
    d.distance_m = threshold_ - q[0];
    return d;
  }
  std::unique_ptr<CollisionChecker> clone() const override {
    return std::make_unique<ThresholdChecker>(threshold_, hi_);
  }
  std::string body_name(int) const override { return "joint0"; }
  std::vector<JointVector> asked;

 private:
  double threshold_;
  double hi_;
};

// Constant jerk 6 rad/s^3 on joint 0 for 1 s (q0 = t^3 reaches 1 rad), then finished.
class ConstantJerkController final : public Controller {
 public:
  void start(const ControlTask& task) override {
    if (task.path.size() < 2) throw TaskError("test: needs a path");
    ++starts;
  }
  ControlStatus step(double t_s, const JointState&, Command& out) noexcept override {
    if (t_s >= 1.0 - 1e-12) return ControlStatus::kFinished;
    out.jerk_begin.setZero();
    out.jerk_end.setZero();
    out.jerk_begin[0] = out.jerk_end[0] = 6.0;
    return ControlStatus::kRunning;
  }
  int starts = 0;
};

ControlTask task_for(int dof, double dt_s) {
  JointVector a = JointVector::Zero(dof), b = JointVector::Zero(dof);
  b[0] = 1.0;
  return ControlTask{JointState::at_rest(a), Path{a, b}, nullptr, dt_s};
}

// Largest joint-0 gap between checked configurations (the test motions move joint 0 only,
// monotonically).
double largest_gap(const std::vector<JointVector>& qs) {
  std::vector<double> q0;
  q0.reserve(qs.size());
  for (const JointVector& q : qs) q0.push_back(q[0]);
  std::sort(q0.begin(), q0.end());
  double gap = 0;
  for (std::size_t i = 1; i < q0.size(); ++i) gap = std::max(gap, q0[i] - q0[i - 1]);
  return gap;
}

TEST(Preflight, FindsTheFirstPredictedCollisionAtItsTime) {
  ConstantJerkController controller;
  ThresholdChecker checker(0.5);
  const preflight::Hit hit =
      preflight::check_predicted_motion(controller, task_for(3, 1e-3), checker, 0.005, 10000);
  EXPECT_EQ(controller.starts, 1);
  ASSERT_TRUE(hit.collides);
  EXPECT_EQ(hit.bodies, "joint0 and joint0");
  // q0 = t^3 crosses 0.5 rad at t = 0.7937 s; samples are at most 0.005 rad apart (~2 ms there).
  EXPECT_NEAR(hit.t_s, std::cbrt(0.5), 0.003);
  EXPECT_LE(largest_gap(checker.asked), 0.005 + 1e-12);
}

TEST(Preflight, ChecksAFreeMotionToItsEndAtTheResolution) {
  ConstantJerkController controller;
  ThresholdChecker checker(2.0);
  const preflight::Hit hit =
      preflight::check_predicted_motion(controller, task_for(2, 1e-3), checker, 0.005, 10000);
  EXPECT_FALSE(hit.collides);
  EXPECT_NEAR(hit.duration_s, 1.0, 1e-9);
  ASSERT_FALSE(checker.asked.empty());
  EXPECT_NEAR(checker.asked.back()[0], 1.0, 1e-9);  // the final configuration is checked
  EXPECT_LE(largest_gap(checker.asked), 0.005 + 1e-12);
  EXPECT_GE(checker.asked.size(), 200u);  // 1 rad at <= 0.005 rad per check
}

// A contact narrower than one control step (a grazing touch, as a shortcut path's tracked motion
// can have): it contains a single sample, which the validator of the executed run checks, so the
// prediction checks it too — every sample, not only one per resolution_rad of motion.
TEST(Preflight, ChecksEverySampleTheValidatorWill) {
  ConstantJerkController controller;
  // q0 = t^3: the sample at t = 0.5 s is 0.125 rad; its neighbours are 0.00075 rad away.
  ThresholdChecker checker(0.125 - 1e-6, 0.125 + 1e-6);
  const preflight::Hit hit =
      preflight::check_predicted_motion(controller, task_for(1, 1e-3), checker, 0.005, 10000);
  ASSERT_TRUE(hit.collides);
  EXPECT_NEAR(hit.t_s, 0.5, 1e-9);
  EXPECT_GE(checker.asked.size(), 501u);  // t = 0, 1 ms, ..., 0.5 s
}

TEST(Preflight, StepsLongerThanTheResolutionAreCheckedBetweenSamples) {
  // 20 ms periods: q0 = t^3 goes 0.941 -> 1.0 rad in the last step; the obstacle band
  // (0.95, 0.96) lies between those two samples.
  ConstantJerkController controller;
  ThresholdChecker checker(0.95, 0.96);
  const preflight::Hit hit =
      preflight::check_predicted_motion(controller, task_for(1, 0.02), checker, 0.002, 1000);
  ASSERT_TRUE(hit.collides);
  EXPECT_EQ(hit.bodies, "(between samples)");
  EXPECT_NEAR(hit.t_s, 1.0, 1e-9);
  // Without the segment check, the same samples pass.
  ThresholdChecker coarse(0.95, 0.96);
  ConstantJerkController again;
  EXPECT_FALSE(
      preflight::check_predicted_motion(again, task_for(1, 0.02), coarse, 0.2, 1000).collides);
}

TEST(Preflight, AControllerThatRefusesTheTaskThrows) {
  ConstantJerkController controller;
  ThresholdChecker checker(2.0);
  ControlTask task = task_for(2, 1e-3);
  task.path.resize(1);
  EXPECT_THROW(preflight::check_predicted_motion(controller, task, checker, 0.005, 100), TaskError);
}

}  // namespace
}  // namespace recede
