#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/robot_model.hpp>

namespace recede {
namespace {

/// A folder of this test process's own (ctest runs tests in parallel, one process each).
std::string private_temp_dir() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/recede_robot_model_test_" +
                          std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

const std::string kData = RECEDE_DATA_DIR;
const std::string kSource = RECEDE_SOURCE_DIR;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RobotModel reference_panda() {
  return RobotModel::from_urdf_string(read(kData + "/panda_reference/panda.urdf"),
                                      kData + "/panda_reference/panda.urdf");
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
  const std::string dir = private_temp_dir();
  std::ofstream(dir + "/lim.yaml")
      << "joints:\n  panda_joint1: {lower: -1, upper: 1, velocity: 1, acceleration: 1, jerk: 1}\n";
  RobotLoadOptions o;
  o.urdf = kData + "/panda_reference/panda.urdf";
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

// ------------------------------------------------------------------------- model integrity

/// A two-link robot: `link_a` is the body of link "a" (the root), then one revolute joint to "b".
std::string two_links(const std::string& link_a, const std::string& link_b = "") {
  return "<robot name='r'>\n<link name='a'>\n" + link_a + "</link>\n<link name='b'>\n" + link_b +
         "</link>\n<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
         "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint>\n</robot>\n";
}

const std::string kBox = "<collision><geometry><box size='0.1 0.1 0.1'/></geometry></collision>\n";

/// The ConfigError message of `f`, or "" when it does not throw one.
template <typename F>
std::string config_error(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

/// Config entries for allow_links_without_collision, each at cfg.yaml:3:5.
std::vector<ConfiguredLink> listed(std::initializer_list<const char*> names) {
  std::vector<ConfiguredLink> out;
  for (const char* n : names) {
    ConfiguredLink l;
    l.name = n;
    l.mark = SourceMark{"cfg.yaml", 3, 5};
    l.key_path = "robot.x[0]";
    out.push_back(std::move(l));
  }
  return out;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = private_temp_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(RobotModelIntegrity, MalformedCollisionElementsAreErrorsWithTheirLine) {
  struct Case {
    std::string collision, expect;
  };
  const std::vector<Case> cases = {
      {"<geometry><cylinder radius='abc' length='0.2'/></geometry>", "radius=\"abc\""},
      {"<geometry><cylinder radius='nan' length='0.2'/></geometry>", "radius=\"nan\""},
      {"<geometry><sphere radius='-0.1'/></geometry>", "positive finite number"},
      {"<geometry><box size='0.1 0 0.1'/></geometry>", "size=\"0.1 0 0.1\""},
      {"<geometry><box size='1 1'/></geometry>", "3 positive finite numbers"},
      {"<geometry><sphere radius='1e999'/></geometry>", "radius=\"1e999\""},
      {"<geometry><sphere radius='0.1abc'/></geometry>", "radius=\"0.1abc\""},
      {"<geometry><capsule radius='1' length='1'/></geometry>", "unknown shape <capsule>"},
      {"<geometry></geometry>", "no shape element"},
      {"", "no <geometry>"},
      {"<geometry><mesh/></geometry>", "non-empty 'filename'"},
      {"<geometry><mesh filename='m.stl' scale='1 1'/></geometry>", "scale=\"1 1\""},
      {"<geometry><box size='1 1 1'/><sphere radius='1'/></geometry>", "more than one shape"},
      {"<origin xyz='nan 0 0'/><geometry><box size='1 1 1'/></geometry>", "xyz=\"nan 0 0\""},
  };
  for (const Case& c : cases) {
    // The collision element is on line 4 of the URDF (a's <visual> is on line 3).
    const std::string urdf = two_links(
        "<visual><geometry><box size='1 1 1'/></geometry></visual>\n<collision name='bad'>" +
        c.collision + "</collision>\n");
    const std::string msg =
        config_error([&] { (void)RobotModel::from_urdf_string(urdf, "bad.urdf"); });
    EXPECT_NE(msg.find("bad.urdf:4: link 'a' collision 'bad'"), std::string::npos)
        << c.collision << " -> " << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.collision << " -> " << msg;
  }
}

TEST(RobotModelIntegrity, UrdfdomDiagnosticsBecomeErrorsAtTheLink) {
  // urdfdom drops a link's geometry when its <visual> does not parse; recede refuses it.
  const std::string urdf =
      two_links(kBox, "<visual><geometry><box size='1 x 1'/></geometry></visual>\n" + kBox);
  const std::string msg =
      config_error([&] { (void)RobotModel::from_urdf_string(urdf, "vis.urdf"); });
  EXPECT_NE(msg.find("vis.urdf:5: URDF rejected by urdfdom"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Could not parse visual element for Link [b]"), std::string::npos) << msg;
}

TEST(RobotModelIntegrity, VisualWithoutCollisionIsAnErrorUnlessListed) {
  const std::string text =
      two_links(kBox, "<visual><geometry><box size='1 1 1'/></geometry></visual>\n");
  const std::string msg =
      config_error([&] { (void)RobotModel::from_urdf_string(text, "vis_only.urdf"); });
  EXPECT_NE(msg.find("vis_only.urdf:6: link 'b' has <visual> but no <collision>"),
            std::string::npos)
      << msg;
  RobotLoadOptions o;
  o.urdf = write_temp("vis_only.urdf", text);
  EXPECT_NE(config_error([&] { (void)RobotModel::load_geometry(o); }).find("link 'b'"),
            std::string::npos);
  o.allow_links_without_collision = listed({"b"});
  const RobotModel m = RobotModel::load_geometry(o);
  EXPECT_EQ(m.num_collision_bodies(), 1);
  // A listed name must be a link without collision geometry.
  o.allow_links_without_collision = listed({"c"});
  EXPECT_NE(config_error([&] {
              (void)RobotModel::load_geometry(o);
            }).find("cfg.yaml:3:5: key 'robot.x[0]': 'c' is not a link of"),
            std::string::npos);
  o.allow_links_without_collision = listed({"a"});
  EXPECT_NE(config_error([&] {
              (void)RobotModel::load_geometry(o);
            }).find("link 'a' has collision geometry"),
            std::string::npos);
}

TEST(RobotModelIntegrity, NoCollisionGeometryAtAllNeedsEveryLinkListed) {
  RobotLoadOptions o;
  o.urdf = write_temp("bare.urdf", two_links(""));
  EXPECT_NE(config_error([&] {
              (void)RobotModel::load_geometry(o);
            }).find("bare.urdf: robot 'r' has no collision geometry at all"),
            std::string::npos);
  o.allow_links_without_collision = listed({"a"});
  EXPECT_NE(config_error([&] { (void)RobotModel::load_geometry(o); }).find("no collision geometry"),
            std::string::npos);
  o.allow_links_without_collision = listed({"a", "b"});
  EXPECT_EQ(RobotModel::load_geometry(o).num_collision_bodies(), 0);
  // Links without any geometry (frames such as panda_link8) are fine; text models may be bare.
  EXPECT_EQ(RobotModel::from_urdf_string(two_links(""), "bare").num_collision_bodies(), 0);
}

TEST(RobotModelIntegrity, AllowListFromConfig) {
  const ConfigNode robot = parse_yaml("allow_links_without_collision: [b, c]\n", "cfg.yaml");
  const std::vector<ConfiguredLink> l = read_links_without_collision(robot);
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[1].name, "c");
  EXPECT_EQ(l[1].mark.line, 1);
  EXPECT_TRUE(read_links_without_collision(parse_yaml("urdf: x\n", "cfg.yaml")).empty());
  for (const char* bad :
       {"allow_links_without_collision: b\n", "allow_links_without_collision: [b, b]\n",
        "allow_links_without_collision: [[b]]\n"})
    EXPECT_THROW((void)read_links_without_collision(parse_yaml(bad, "cfg.yaml")), ConfigError)
        << bad;
}

TEST(RobotModelIntegrity, CollisionBodyCountOfThePandas) {
  const std::string urdf = kSource + "/configs/robots/panda/panda.urdf";
  const std::string text = read(urdf);
  int elements = 0;
  for (auto p = text.find("<collision"); p != std::string::npos; p = text.find("<collision", p + 1))
    ++elements;
  EXPECT_GT(elements, 10);
  EXPECT_EQ(project_panda().num_collision_bodies(), elements);
  // The reference Panda: one mesh per link with geometry (link0..7, hand, two fingers).
  EXPECT_EQ(reference_panda().num_collision_bodies(), 11);
}

TEST(RobotModelIntegrity, JointLimitsMustBeOrdered) {
  std::string urdf = two_links(kBox, kBox);
  urdf.replace(urdf.find("lower='-1'"), 10, "lower='2'");
  EXPECT_NE(config_error([&] {
              (void)RobotModel::from_urdf_string(urdf, "lim.urdf");
            }).find("lim.urdf:8: joint 'j': <limit lower> must be below upper"),
            std::string::npos);
}

// ------------------------------------------------------------------------- size and structure

/// A chain of `links` links; joints with index < `movable` are revolute, the rest fixed. Each
/// link has a small box.
std::string chain_urdf(int links, int movable) {
  std::ostringstream s;
  s << "<robot name='chain'>\n";
  for (int i = 0; i < links; ++i) s << "<link name='l" << i << "'>" << kBox << "</link>\n";
  for (int i = 1; i < links; ++i)
    s << "<joint name='j" << i << "' type='" << (i <= movable ? "revolute" : "fixed")
      << "'><parent link='l" << i - 1 << "'/><child link='l" << i << "'/>"
      << "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint>\n";
  s << "</robot>\n";
  return s.str();
}

TEST(RobotModelSize, LinksAboveTheCeilingAreRefusedWithTheCount) {
  const std::string msg =
      config_error([&] { (void)RobotModel::from_urdf_string(chain_urdf(10000, 7), "big.urdf"); });
  EXPECT_NE(msg.find("big.urdf:1: URDF has 10000 links; recede reads at most 1000"),
            std::string::npos)
      << msg;
}

TEST(RobotModelSize, ADeepChainAtTheCeilingLoadsWithItsAdjacentPairs) {
  // 1000 links: 7 revolute joints, then 992 fixed ones (one rigid body of 993 links).
  const RobotModel m = RobotModel::from_urdf_string(chain_urdf(kMaxLinks, 7), "deep.urdf");
  ASSERT_EQ(m.num_links(), kMaxLinks);
  EXPECT_EQ(m.dof(), 7);
  EXPECT_EQ(m.num_collision_bodies(), kMaxLinks);
  for (int i = 1; i < m.num_links(); ++i)
    ASSERT_EQ(m.links()[static_cast<std::size_t>(i)].parent, i - 1);
  EXPECT_EQ(m.link_index("l999"), 999);
  EXPECT_EQ(m.link_index("l1000"), -1);
  EXPECT_TRUE(m.collision_allowed(7, 999));   // same rigid body
  EXPECT_TRUE(m.collision_allowed(6, 999));   // neighbouring bodies
  EXPECT_FALSE(m.collision_allowed(5, 999));  // two joints apart
  EXPECT_FALSE(m.collision_allowed(0, 2));
  EXPECT_TRUE(m.collision_allowed(0, 1));
  // Pairs: 7 parent-child pairs among l0..l7, the body of 993 links, and l6 with each of it.
  const std::size_t body = 993;
  EXPECT_EQ(m.allowed_collisions().size(), 6 + body * (body - 1) / 2 + body);
}

TEST(RobotModelSize, BranchesKeepDepthFirstOrder) {
  const std::string urdf =
      "<robot name='t'><link name='root'/><link name='a'/><link name='a1'/><link name='b'/>"
      "<joint name='ja' type='revolute'><parent link='root'/><child link='a'/>"
      "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint>"
      "<joint name='ja1' type='fixed'><parent link='a'/><child link='a1'/></joint>"
      "<joint name='jb' type='revolute'><parent link='root'/><child link='b'/>"
      "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>";
  const RobotModel m = RobotModel::from_urdf_string(urdf, "tree.urdf");
  ASSERT_EQ(m.num_links(), 4);
  EXPECT_EQ(m.links()[1].parent, 0);
  EXPECT_EQ(m.links()[static_cast<std::size_t>(m.link_index("a1"))].parent, m.link_index("a"));
  EXPECT_EQ(m.link_index("a1"), m.link_index("a") + 1);  // a's subtree before its sibling
  EXPECT_FALSE(m.collision_allowed(m.link_index("a1"), m.link_index("b")));
}

// The joints must form a tree: refused before urdfdom, which leaks the cycles it builds.
TEST(RobotModelSize, JointsThatDoNotFormATreeAreRefusedAtTheirLine) {
  auto robot = [](const std::string& joints) {
    std::string s = "<robot name='t'>\n<link name='a'/>\n<link name='b'/>\n<link name='c'/>\n";
    return s + joints + "</robot>\n";
  };
  auto joint = [](const std::string& name, const std::string& parent, const std::string& child) {
    return "<joint name='" + name + "' type='revolute'><parent link='" + parent +
           "'/><child link='" + child +
           "'/><limit lower='-1' upper='1' velocity='1' effort='1'/></joint>\n";
  };
  const struct {
    std::string joints, expected;
  } cases[] = {
      {joint("j", "a", "a") + joint("k", "a", "b"),
       "loop.urdf:5: joint 'j': its child link 'a' is also its parent"},
      {joint("j", "a", "b") + joint("k", "c", "b"),
       "loop.urdf:6: joint 'k': link 'b' already has a parent joint"},
      {joint("j", "a", "b") + joint("k", "b", "c") + joint("l", "c", "a"),
       "the joints form a cycle through link"},
  };
  for (const auto& c : cases) {
    const std::string msg =
        config_error([&] { (void)RobotModel::from_urdf_string(robot(c.joints), "loop.urdf"); });
    EXPECT_NE(msg.find(c.expected), std::string::npos) << msg;
  }
}

// ------------------------------------------------------------------------- SRDF named states

RobotLoadOptions two_link_srdf(const std::string& state_value) {
  RobotLoadOptions o;
  o.urdf = write_temp("srdf_robot.urdf", two_links(kBox, kBox));
  o.srdf =
      write_temp("states.srdf",
                 "<robot name='r'>\n<group_state name='up' group='g'>\n<joint name='j' value='" +
                     state_value + "'/>\n</group_state>\n</robot>\n");
  return o;
}

TEST(RobotModelSrdf, NamedStatesMustBeFiniteAndWithinTheLimits) {
  EXPECT_EQ(RobotModel::load_geometry(two_link_srdf("0.5")).named_states().size(), 1u);
  for (const char* value : {"nan", "inf", "0.5abc", ""}) {
    const std::string v = value;
    const std::string msg =
        config_error([&] { (void)RobotModel::load_geometry(two_link_srdf(v)); });
    EXPECT_NE(msg.find("states.srdf:3: SRDF group_state 'up' joint 'j': value '" + v +
                       "' is not one finite number"),
              std::string::npos)
        << msg;
  }
  const std::string msg =
      config_error([&] { (void)RobotModel::load_geometry(two_link_srdf("1.5")); });
  EXPECT_NE(msg.find("states.srdf:3: SRDF group_state 'up' joint 'j' = 1.5"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("outside the URDF position limits [-1.0"), std::string::npos) << msg;
}

// ------------------------------------------------------------------------- input files

TEST(RobotModelFiles, OnlyRegularFilesOfBoundedSizeAreRead) {
  const std::string dir = private_temp_dir() + "/model_files";
  std::filesystem::create_directories(dir + "/folder.urdf");
  const std::string fifo = dir + "/fifo.urdf";
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string big = dir + "/big.urdf";
  std::ofstream(big) << "<robot/>";
  std::filesystem::resize_file(big, kMaxModelFileBytes + 1);  // sparse: no 64 MiB written
  for (const std::string& f : {dir + "/folder.urdf", fifo, std::string("/dev/zero")}) {
    RobotLoadOptions o;
    o.urdf = f;
    EXPECT_NE(config_error([&] {
                (void)RobotModel::load_geometry(o);
              }).find(f + ": URDF is not a regular file"),
              std::string::npos)
        << f;
  }
  RobotLoadOptions o;
  o.urdf = big;
  EXPECT_NE(config_error([&] { (void)RobotModel::load_geometry(o); }).find("recede reads at most"),
            std::string::npos);
  o = two_link_srdf("0");
  o.srdf = fifo;
  EXPECT_NE(config_error([&] { (void)RobotModel::load_geometry(o); }).find("SRDF is not a regular"),
            std::string::npos);
  o = two_link_srdf("0");
  o.limits = "/dev/null";
  EXPECT_NE(config_error([&] { (void)RobotModel::load(o); }).find("limits is not a regular"),
            std::string::npos);
  // A collision mesh path that names a folder.
  std::filesystem::create_directories(dir + "/mesh.stl");
  o = RobotLoadOptions{};
  o.urdf = dir + "/mesh_robot.urdf";
  std::ofstream(o.urdf.string()) << two_links(
      kBox, "<collision><geometry><mesh filename='mesh.stl'/></geometry></collision>");
  const std::string msg = config_error([&] { (void)RobotModel::load_geometry(o); });
  EXPECT_NE(msg.find("mesh_robot.urdf:6: link 'b' collision #1: collision mesh is not a regular"),
            std::string::npos)
      << msg;
}

}  // namespace
}  // namespace recede
