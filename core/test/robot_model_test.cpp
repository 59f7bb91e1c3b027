#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include <recede/error.hpp>
#include <recede/robot_model.hpp>

namespace recede {
namespace {

const std::string kShared = RECEDE_SHARED_DIR;
const std::string kSource = RECEDE_SOURCE_DIR;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RobotModel reference_panda() {
  return RobotModel::from_urdf_string(read(kShared + "/panda_reference/panda.urdf"),
                                      kShared + "/panda_reference/panda.urdf");
}

RobotModel project_panda() {
  RobotLoadOptions o;
  o.urdf = kSource + "/configs/robots/panda/panda.urdf";
  o.limits = kSource + "/configs/robots/panda/limits.yaml";
  o.srdf = kSource + "/configs/robots/panda/panda.srdf";
  return RobotModel::load(o);
}

// An independent FK: Franka's modified-DH table (Craig convention), written out by hand.
std::vector<Pose> panda_dh(const JointVector& q) {
  const double a[8] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0};
  const double d[8] = {0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const double al[8] = {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2, 0};
  std::vector<Pose> out;
  Pose X;
  for (int i = 0; i < 8; ++i) {
    const double th = i < 7 ? q[i] : 0.0;
    Pose Xa;  // RotX(alpha) TransX(a)
    Xa.R << 1, 0, 0, 0, std::cos(al[i]), -std::sin(al[i]), 0, std::sin(al[i]), std::cos(al[i]);
    Xa.p = Eigen::Vector3d(a[i], 0, 0);
    Pose Xt;  // RotZ(theta) TransZ(d)
    Xt.R << std::cos(th), -std::sin(th), 0, std::sin(th), std::cos(th), 0, 0, 0, 1;
    Xt.p = Eigen::Vector3d(0, 0, d[i]);
    X = X * Xa * Xt;
    out.push_back(X);
  }
  return out;
}

JointVector random_q(const JointLimits& L, std::mt19937_64& rng) {
  JointVector q(L.dof());
  for (int i = 0; i < L.dof(); ++i)
    q[i] = std::uniform_real_distribution<double>(L.lower()[i], L.upper()[i])(rng);
  return q;
}

TEST(RobotModel, ReferenceUrdfParses) {
  const RobotModel m = reference_panda();
  EXPECT_EQ(m.dof(), 7);
  EXPECT_EQ(m.joint_names().front(), "panda_joint1");
  EXPECT_GE(m.link_index("panda_hand"), 0);
  // Meshes are kept, not rejected.
  const Link& l3 = m.links()[static_cast<std::size_t>(m.link_index("panda_link3"))];
  ASSERT_FALSE(l3.collision.empty());
  EXPECT_EQ(l3.collision.front().shape.type, ShapeType::kMesh);
}

TEST(RobotModel, ReferenceFkMatchesIndependentDh) {
  const RobotModel m = reference_panda();
  std::mt19937_64 rng(7);
  std::vector<Pose> X(static_cast<std::size_t>(m.num_links()));
  double worst = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const JointVector q = random_q(m.limits(), rng);
    m.forward_kinematics(q, X);
    const std::vector<Pose> dh = panda_dh(q);
    for (int i = 0; i < 8; ++i) {
      const int li = m.link_index("panda_link" + std::to_string(i + 1));
      ASSERT_GE(li, 0);
      worst = std::max(
          worst, (X[static_cast<std::size_t>(li)].p - dh[static_cast<std::size_t>(i)].p).norm());
      worst =
          std::max(worst, (X[static_cast<std::size_t>(li)].R - dh[static_cast<std::size_t>(i)].R)
                              .cwiseAbs()
                              .maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(RobotModel, ProjectPandaMatchesReferenceAt1000Configurations) {
  const RobotModel ours = project_panda();
  const RobotModel ref = reference_panda();
  ASSERT_EQ(ours.dof(), 7);
  std::mt19937_64 rng(11);
  std::vector<Pose> Xo(static_cast<std::size_t>(ours.num_links())),
      Xr(static_cast<std::size_t>(ref.num_links()));
  double worst = 0;
  int compared = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const JointVector q = random_q(ours.limits(), rng);
    ours.forward_kinematics(q, Xo);
    ref.forward_kinematics(q, Xr);
    for (int i = 0; i < ref.num_links(); ++i) {
      const int j = ours.link_index(ref.links()[static_cast<std::size_t>(i)].name);
      if (j < 0) continue;
      ++compared;
      worst = std::max(
          worst, (Xo[static_cast<std::size_t>(j)].p - Xr[static_cast<std::size_t>(i)].p).norm());
    }
  }
  EXPECT_GE(compared, 1000 * 9);  // link0..8 at least
  EXPECT_LT(worst, 1e-9);
}

TEST(RobotModel, ProjectPandaLimitsAndSrdf) {
  const RobotModel m = project_panda();
  EXPECT_NEAR(m.limits().upper()[3], -0.0698, 1e-12);
  EXPECT_NEAR(m.limits().jerk()[1], 3750.0, 1e-9);
  EXPECT_NEAR(m.limits().acceleration()[6], 20.0, 1e-9);
  EXPECT_TRUE(m.collision_allowed(m.link_index("panda_link0"), m.link_index("panda_link1")));
  EXPECT_FALSE(m.named_states().empty());
  ASSERT_FALSE(m.groups().empty());
  EXPECT_EQ(m.groups().front().first, "panda_arm");
  EXPECT_GE(m.groups().front().second.size(), 8u);  // link0 .. link7 at least
  for (const auto& l : m.links())
    for (const auto& g : l.collision) EXPECT_NE(g.shape.type, ShapeType::kMesh) << l.name;
}

TEST(RobotModel, BadInputsAreErrorsWithPositions) {
  EXPECT_THROW(
      (void)RobotModel::from_urdf_string("<robot name='x'><link name='a'/>", "broken.urdf"),
      ConfigError);
  try {
    (void)RobotModel::from_urdf_string("<robot name='x'><link name='a'/></robot>", "nojoints.urdf");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no movable joints"), std::string::npos) << e.what();
  }
  // A limits file with the wrong joint count.
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + "/lim.yaml")
      << "joints:\n  panda_joint1: {lower: -1, upper: 1, velocity: 1, acceleration: 1, jerk: 1}\n";
  RobotLoadOptions o;
  o.urdf = kShared + "/panda_reference/panda.urdf";
  o.limits = dir + "/lim.yaml";
  try {
    (void)RobotModel::load(o);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("the robot has 7 actuated joints"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("lim.yaml:2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace recede
