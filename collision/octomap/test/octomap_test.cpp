#include <fstream>
#include <functional>
#include <random>
#include <regex>
#include <sstream>
#include <unistd.h>  // getpid: a folder per test process (ctest -j)

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <recede/config.hpp>
#include <recede/context.hpp>
#include <recede/error.hpp>
#include <recede/octomap/octree_io.hpp>
#include <recede/registry.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene_source.hpp>

#include "../../mesh/test/mutate.hpp"
#include "fcl_backend.hpp"
#include "stub_context.hpp"

namespace recede::collision {
namespace {

namespace fs = std::filesystem;

fs::path tmp(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("recede_octomap_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

RobotModel panda(bool meshes) {
  RobotLoadOptions o;
  const fs::path src = RECEDE_SOURCE_DIR;
  o.limits = src / "configs/robots/panda/limits.yaml";
  if (meshes) {
    const fs::path ref = src / "data/panda_reference";
    o.urdf = ref / "panda.urdf";
    o.srdf = ref / "panda.srdf";
    o.package_paths = {ref};
  } else {
    o.urdf = src / "configs/robots/panda/panda.urdf";
    o.srdf = src / "configs/robots/panda/panda.srdf";
  }
  return RobotModel::load(o);
}

JointVector random_q(const RobotModel& r, std::mt19937_64& rng) {
  JointVector q(r.dof());
  for (int j = 0; j < r.dof(); ++j)
    q[j] =
        std::uniform_real_distribution<double>(r.limits().lower()[j], r.limits().upper()[j])(rng);
  return q;
}

/// A "table" of cells (prunable: whole aligned blocks), a post, and scattered random cells, all
/// within the Panda's reach; a few cells observed free.
std::shared_ptr<octomap::OcTree> test_tree(double res, std::mt19937_64& rng) {
  auto t = std::make_shared<octomap::OcTree>(res);
  auto occ = [&](double x, double y, double z) {
    t->updateNode(octomap::point3d(float(x), float(y), float(z)), true);
    t->updateNode(octomap::point3d(float(x), float(y), float(z)), true);
  };
  for (double x = 0.3; x < 0.8; x += res)
    for (double y = -0.4; y < 0.4; y += res) occ(x + 0.5 * res, y + 0.5 * res, 0.3 + 0.5 * res);
  for (double z = 0.0; z < 0.9; z += res) occ(-0.4 + 0.5 * res, 0.3 + 0.5 * res, z + 0.5 * res);
  std::uniform_real_distribution<double> u(-0.8, 0.8), uz(-0.2, 1.0);
  for (int k = 0; k < 150; ++k) {
    const double x = u(rng), y = u(rng), z = uz(rng);
    if (std::hypot(x, y) > 0.25) occ(x, y, z);  // keep clear of the robot's base
  }
  for (int k = 0; k < 50; ++k)
    t->updateNode(octomap::point3d(float(u(rng)), float(u(rng)), float(uz(rng))), false);
  t->updateInnerOccupancy();
  t->prune();
  return t;
}

Scene boxes_for(const octomap::OcTree& tree, double threshold, const Pose& X_WO) {
  std::vector<Obstacle> boxes;
  for (const auto& l : occupied_leaves(tree, threshold)) {
    Obstacle b;
    b.name = "voxel" + std::to_string(boxes.size());
    b.shape.type = ShapeType::kBox;
    b.shape.size = Eigen::Vector3d::Constant(l.size_m);
    b.X_WO = X_WO * Pose{Eigen::Matrix3d::Identity(), l.center};
    boxes.push_back(b);
  }
  return Scene(boxes);
}

Scene octree_scene(const fs::path& file, const Pose& X_WO) {
  Obstacle o;
  o.name = "map";
  o.shape.type = ShapeType::kOctree;
  o.shape.file = file.string();
  o.X_WO = X_WO;
  return Scene({o});
}

TEST(Octree, BtAndOtRoundTrip) {
  std::mt19937_64 rng(1);
  const auto tree = test_tree(0.05, rng);
  const auto leaves = occupied_leaves(*tree, 0.5);
  ASSERT_GT(leaves.size(), 100u);
  for (const char* name : {"rt.bt", "rt.ot"}) {
    save_octree(*tree, tmp(name));
    const auto back = load_octree(tmp(name));
    const auto got = occupied_leaves(*back, 0.5);
    // .bt keeps occupied/free only, so compare the occupied volume cell by cell.
    double v0 = 0, v1 = 0;
    for (const auto& l : leaves) v0 += std::pow(l.size_m, 3);
    for (const auto& l : got) v1 += std::pow(l.size_m, 3);
    EXPECT_NEAR(v0, v1, 1e-9) << name;
    for (const auto& l : leaves) {
      const octomap::OcTreeNode* n = back->search(l.center.x(), l.center.y(), l.center.z());
      ASSERT_NE(n, nullptr) << name;
      EXPECT_TRUE(back->isNodeOccupied(n)) << name;
    }
  }
}

// FCL's octree traversal against one fcl::Box per occupied leaf, through the same backend:
// robot primitives and the reference meshes, octree frame rotated and shifted.
TEST(Octree, FclOctreeAgreesWithBoxPerVoxel) {
  std::mt19937_64 rng(7);
  const auto tree = test_tree(0.05, rng);
  save_octree(*tree, tmp("agree.ot"));
  const Pose X_WO = Pose::from_xyz_rpy({0.05, -0.03, 0.02}, {0.0, 0.0, 0.3});
  FclOptions opt;
  opt.self_collision = false;
  for (bool meshes : {false, true}) {
    const RobotModel robot = panda(meshes);
    FclChecker oct(robot, octree_scene(tmp("agree.ot"), X_WO), opt);
    FclChecker ref(robot, boxes_for(*tree, 0.5, X_WO), opt);
    const int n = meshes ? 150 : 1000;
    int hits = 0, disagree = 0;
    for (int k = 0; k < n; ++k) {
      const JointVector q = random_q(robot, rng);
      const bool a = oct.in_collision(q), b = ref.in_collision(q);
      hits += b;
      disagree += a != b;
    }
    EXPECT_EQ(disagree, 0) << (meshes ? "meshes" : "primitives");
    EXPECT_GT(hits, n / 20);  // both outcomes occur often
    EXPECT_LT(hits, n - n / 20);
  }
}

TEST(Octree, DistanceAgreesWithBoxPerVoxel) {
  std::mt19937_64 rng(8);
  const auto tree = test_tree(0.05, rng);
  save_octree(*tree, tmp("dist.bt"));
  FclOptions opt;
  opt.self_collision = false;
  const RobotModel robot = panda(false);
  FclChecker oct(robot, octree_scene(tmp("dist.bt"), {}), opt);
  FclChecker ref(robot, boxes_for(*tree, 0.5, {}), opt);
  // Not exact: FCL's octree traversal calls the solver's unsigned GJK distance per leaf box,
  // while a box obstacle goes through the signed (GJK/EPA) path; measured differences reach
  // 0.85 mm on cylinder-box pairs. Collision results agree exactly (test above).
  int compared = 0;
  double worst = 0.0;
  for (int k = 0; k < 2000 && compared < 30; ++k) {
    const JointVector q = random_q(robot, rng);
    if (ref.in_collision(q)) continue;
    ++compared;
    const double a = oct.distance(q).distance_m, b = ref.distance(q).distance_m;
    EXPECT_NEAR(a, b, 2e-3);
    worst = std::max(worst, std::abs(a - b));
  }
  EXPECT_EQ(compared, 30);
  RecordProperty("worst_distance_difference_m", std::to_string(worst));
}

TEST(Octree, OccupancyThreshold) {
  octomap::OcTree t(0.1);
  octomap::OcTreeNode* n = t.updateNode(octomap::point3d(0.55f, 0.05f, 0.05f), true);
  n->setLogOdds(static_cast<float>(octomap::logodds(0.6)));
  t.updateInnerOccupancy();
  save_octree(t, tmp("thr.ot"));
  const RobotModel ball = RobotModel::from_urdf_string(
      "<robot name='s'><link name='base'/><link name='ball'><collision><geometry>"
      "<sphere radius='0.02'/></geometry></collision></link><joint name='x' type='prismatic'>"
      "<parent link='base'/><child link='ball'/><axis xyz='1 0 0'/>"
      "<limit lower='-2' upper='2' velocity='1' effort='1'/></joint></robot>",
      "<ball>");
  JointVector q(1);
  q << 0.55;
  FclOptions o;
  EXPECT_TRUE(FclChecker(ball, octree_scene(tmp("thr.ot"), {}), o).in_collision(q));
  o.occupancy_threshold = 0.7;
  EXPECT_FALSE(FclChecker(ball, octree_scene(tmp("thr.ot"), {}), o).in_collision(q));
  q << 0.2;
  o.occupancy_threshold = 0.5;
  EXPECT_FALSE(FclChecker(ball, octree_scene(tmp("thr.ot"), {}), o).in_collision(q));
  // Padding: 0.52 - 0.5 (cell face) = 0.02 gap minus the 0.02 radius -> touching at 0 padding.
  q << 0.47;
  EXPECT_FALSE(FclChecker(ball, octree_scene(tmp("thr.ot"), {}), o).in_collision(q));
  o.padding_m = 0.02;
  EXPECT_TRUE(FclChecker(ball, octree_scene(tmp("thr.ot"), {}), o).in_collision(q));
}

TEST(PointCloud, RayCastingMarksFreeAndOccupied) {
  std::vector<Eigen::Vector3d> wall;
  for (double y = -0.3; y <= 0.3; y += 0.01)
    for (double z = 0.0; z <= 0.6; z += 0.01) wall.emplace_back(0.6, y, z);
  PointCloudOctreeOptions o;
  o.resolution_m = 0.02;
  o.sensor_origin = {0.0, 0.0, 0.3};
  const auto tree = octree_from_point_cloud(wall, o);
  const octomap::OcTreeNode* hit = tree->search(0.6, 0.0, 0.3);
  ASSERT_NE(hit, nullptr);
  EXPECT_TRUE(tree->isNodeOccupied(hit));
  const octomap::OcTreeNode* ray = tree->search(0.3, 0.0, 0.3);  // between sensor and wall
  ASSERT_NE(ray, nullptr);
  EXPECT_FALSE(tree->isNodeOccupied(ray));
  EXPECT_EQ(tree->search(0.9, 0.0, 0.3), nullptr);  // behind the wall: unknown
  o.resolution_m = 0.0;
  EXPECT_THROW((void)octree_from_point_cloud(wall, o), std::invalid_argument);
  o.resolution_m = 0.02;
  EXPECT_THROW((void)octree_from_point_cloud({}, o), std::invalid_argument);
}

// Far points at a fine resolution imply billions of ray cells: refused with the estimate, before
// OctoMap casts a single ray; a max_range_m brings the same cloud under the ceiling.
TEST(PointCloud, RayCastingWorkAboveTheCeilingIsRefused) {
  std::vector<Eigen::Vector3d> far;
  for (int i = 0; i < 100000; ++i) far.emplace_back(600.0, 1e-3 * i, 0.0);
  PointCloudOctreeOptions o;
  o.resolution_m = 0.02;
  try {
    (void)octree_from_point_cloud(far, o);
    FAIL() << "3e9 ray cells accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the ceiling is 1e+09"), std::string::npos) << e.what();
  }
  o.max_range_m = 0.5;
  EXPECT_NO_THROW((void)octree_from_point_cloud(far, o));
}

void write_ply_binary(const fs::path& f, const std::vector<Eigen::Vector3d>& pts) {
  std::ofstream out(f, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\ncomment test\nelement vertex " << pts.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
         "element face 0\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : pts) {
    const float v[3] = {float(p.x()), float(p.y()), float(p.z())};
    out.write(reinterpret_cast<const char*>(v), sizeof v);
    out.put(7);
  }
}

TEST(PointCloud, ReadsPlyAsciiBinaryAndXyz) {
  const std::vector<Eigen::Vector3d> pts = {{0.5, 0.1, 0.2}, {0.5, -0.1, 0.25}, {0.55, 0, 0.3}};
  write_ply_binary(tmp("c.ply"), pts);
  {
    std::ofstream out(tmp("a.ply"));
    out << "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
           "property double z\nend_header\n";
    for (const auto& p : pts) out << p.x() << " " << p.y() << " " << p.z() << "\n";
    std::ofstream x(tmp("c.xyz"));
    x << "# x y z\n";
    for (const auto& p : pts) x << p.x() << " " << p.y() << " " << p.z() << " 1 2\n";
  }
  for (const char* f : {"c.ply", "a.ply", "c.xyz"}) {
    const auto got = read_point_cloud(tmp(f));
    ASSERT_EQ(got.size(), pts.size()) << f;
    for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_LT((got[i] - pts[i]).norm(), 1e-6) << f;
  }
}

TEST(BadInput, CorruptOctreesAndCloudsAreConfigErrors) {
  auto expect_error = [](const fs::path& f, const std::string& pattern, auto&& load) {
    try {
      load(f);
      ADD_FAILURE() << "accepted " << f;
    } catch (const ConfigError& e) {
      EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern))) << e.what();
      EXPECT_NE(std::string(e.what()).find(f.filename().string()), std::string::npos) << e.what();
    }
  };
  auto octree = [](const fs::path& f) { (void)load_octree(f); };
  auto cloud = [](const fs::path& f) { (void)read_point_cloud(f); };
  std::ofstream(tmp("garbage.bt")) << "hello world\n";
  expect_error(tmp("garbage.bt"), "not an OctoMap file", octree);
  std::ofstream(tmp("res.bt")) << "# Octomap OcTree binary file\nid OcTree\nsize 1\nres -1\ndata\n";
  expect_error(tmp("res.bt"), "resolution", octree);
  std::ofstream(tmp("color.ot"))
      << "# Octomap OcTree file\nid ColorOcTree\nsize 1\nres 0.1\ndata\n";
  expect_error(tmp("color.ot"), "not supported", octree);
  std::mt19937_64 rng(3);
  save_octree(*test_tree(0.05, rng), tmp("good.bt"));
  std::ifstream in(tmp("good.bt"), std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  std::ofstream(tmp("trunc.bt"), std::ios::binary) << s.str().substr(0, s.str().size() / 2);
  expect_error(tmp("trunc.bt"), "ends early", octree);
  expect_error(tmp("missing.bt"), "does not exist", octree);
  std::ofstream(tmp("empty.xyz")) << "# nothing\n\n";
  expect_error(tmp("empty.xyz"), "point cloud is empty", cloud);
  std::ofstream(tmp("bad.xyz")) << "1 2 3\n4 five 6\n";
  expect_error(tmp("bad.xyz"), "bad.xyz:2.*expected 'x y z'", cloud);
  std::ofstream(tmp("nan.xyz")) << "1 2 nan\n";
  expect_error(tmp("nan.xyz"), "", cloud);
  std::ofstream(tmp("short.ply")) << "ply\nformat binary_little_endian 1.0\nelement vertex 1000\n"
                                     "property float x\nproperty float y\nproperty float z\n"
                                     "end_header\nabc";
  expect_error(tmp("short.ply"), "shorter than its header", cloud);
  std::ofstream(tmp("cloud.pcd")) << "x";
  expect_error(tmp("cloud.pcd"), "unknown point cloud format", cloud);
  // A corrupt octree named by a scene obstacle fails the fcl backend the same way.
  FclOptions o;
  EXPECT_THROW(FclChecker(panda(false), octree_scene(tmp("trunc.bt"), {}), o), ConfigError);
}

std::string read_bytes(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Seeded mutations of valid files: each load either succeeds or throws ConfigError.
TEST(BadInput, FuzzOctreeAndPointCloudLoaders) {
  std::mt19937_64 tree_rng(11);
  octomap::OcTree small(0.1);
  for (int k = 0; k < 30; ++k)
    small.updateNode(octomap::point3d(0.1f * (k % 5), 0.1f * (k / 5 % 3), 0.1f * (k / 15)),
                     k % 3 != 0);
  small.updateInnerOccupancy();
  save_octree(small, tmp("fz.bt"));
  save_octree(small, tmp("fz.ot"));
  write_ply_binary(tmp("fz.ply"), {{0.5, 0.1, 0.2}, {0.5, -0.1, 0.25}, {0.55, 0, 0.3}});
  std::mt19937_64 rng(20240605);
  for (const char* name : {"fz.bt", "fz.ot", "fz.ply"}) {
    const std::string seed = read_bytes(tmp(name));
    const fs::path f = tmp(std::string("mut_") + name);
    int ok = 0, rejected = 0;
    for (int it = 0; it < 300; ++it) {
      std::ofstream(f, std::ios::binary) << test::mutate(seed, rng);
      try {
        if (std::string(name) == "fz.ply")
          (void)read_point_cloud(f);
        else
          (void)load_octree(f);
        ++ok;
      } catch (const ConfigError&) {
        ++rejected;
      }
    }
    EXPECT_EQ(ok + rejected, 300) << name;
    EXPECT_GT(rejected, 30) << name;
  }
}

// The scene plugins, through the registry as the pipeline uses them.
using Ctx = testing::StubContext;

TEST(ScenePlugins, OctomapAndPointCloud) {
  Registry::instance().scan({RECEDE_PLUGIN_DIR});
  const RobotModel robot = panda(false);
  Ctx ctx(robot);
  std::mt19937_64 rng(5);
  save_octree(*test_tree(0.05, rng), tmp("plugin.bt"));
  auto make = [&](const std::string& plugin, const std::string& yaml) {
    return Registry::instance()
        .create<SceneSource>(Kind::kScene, plugin, parse_yaml(yaml, "<test>"), ctx)
        ->load();
  };
  const Scene a =
      make("octomap", "{file: " + tmp("plugin.bt").string() + ", position: [0, 0, 0.1]}");
  ASSERT_EQ(a.obstacles().size(), 1u);
  EXPECT_EQ(a.obstacles()[0].shape.type, ShapeType::kOctree);
  EXPECT_NEAR(a.obstacles()[0].X_WO.p.z(), 0.1, 1e-12);

  std::ofstream(tmp("wall.xyz")) << "0.61 0.01 0.31\n0.61 0.05 0.31\n0.61 0.01 0.35\n";
  const fs::path out_dir = tmp("run_out");
  fs::remove_all(out_dir);
  Registry::instance().set_output_policy({out_dir, false, false});
  const Scene b = make("pointcloud_octomap", "{cloud: " + tmp("wall.xyz").string() +
                                                 ", resolution_m: 0.02, output: trees/wall.bt}");
  ASSERT_EQ(b.obstacles().size(), 1u);
  EXPECT_EQ(b.obstacles()[0].shape.file, (out_dir / "trees/wall.bt").string());
  EXPECT_GE(occupied_leaves(*load_octree(out_dir / "trees/wall.bt"), 0.5).size(), 2u);
  const Scene c = make("pointcloud_octomap", "{cloud: " + tmp("wall.xyz").string() + "}");
  EXPECT_EQ(c.obstacles()[0].shape.file, (out_dir / "octomap/wall.bt").string());  // default
  EXPECT_TRUE(fs::exists(c.obstacles()[0].shape.file));
  Registry::instance().set_output_policy({});
  try {
    (void)make("pointcloud_octomap", "{cloud: " + tmp("wall.xyz").string() + ", resolution_m: 0}");
    ADD_FAILURE() << "resolution 0 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("resolution_m"), std::string::npos) << e.what();
  }
  std::ofstream(tmp("empty_plugin.xyz")) << "# no points\n";
  try {
    (void)make("pointcloud_octomap", "{cloud: " + tmp("empty_plugin.xyz").string() + "}");
    ADD_FAILURE() << "empty cloud accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace recede::collision

namespace recede::collision {
namespace {

class OutputPolicyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Registry::instance().scan({RECEDE_PLUGIN_DIR});
    std::ofstream(tmp("cloud.xyz")) << "0.61 0.01 0.31\n0.61 0.05 0.31\n";
  }
  void TearDown() override { Registry::instance().set_output_policy({}); }
  Scene load(const std::string& extra) {
    const RobotModel robot = panda(false);
    testing::StubContext ctx(robot);
    return Registry::instance()
        .create<SceneSource>(
            Kind::kScene, "pointcloud_octomap",
            parse_yaml("{cloud: " + tmp("cloud.xyz").string() + extra + "}", "<test>"), ctx)
        ->load();
  }
  static std::string refusal(const std::function<void()>& f) {
    try {
      f();
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(OutputPolicyTest, AbsoluteOutputNeedsPermission) {
  const fs::path file = tmp("absolute.bt");
  fs::remove(file);
  Registry::instance().set_output_policy({tmp("out_a"), false, false});
  const std::string why = refusal([&] { (void)load(", output: " + file.string()); });
  EXPECT_NE(why.find("absolute path"), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(file));
  Registry::instance().set_output_policy({tmp("out_a"), false, true});
  EXPECT_EQ(load(", output: " + file.string()).obstacles()[0].shape.file, file.string());
  EXPECT_TRUE(fs::exists(file));
}

TEST_F(OutputPolicyTest, RelativeOutputStaysInTheOutputFolder) {
  Registry::instance().set_output_policy({tmp("out_b"), false, false});
  for (const char* bad : {"../escape.bt", "a/../../escape.bt"}) {
    const std::string why = refusal([&] { (void)load(std::string(", output: ") + bad); });
    EXPECT_NE(why.find("leads out of the run's output folder"), std::string::npos) << why;
  }
  // A symlink inside the output folder that points out of it counts as outside.
  fs::create_directories(tmp("out_b"));
  fs::create_directories(tmp("elsewhere"));
  fs::remove(tmp("out_b") / "link");
  fs::create_directory_symlink(tmp("elsewhere"), tmp("out_b") / "link");
  const std::string why = refusal([&] { (void)load(", output: link/x.bt"); });
  EXPECT_NE(why.find("leads out of the run's output folder"), std::string::npos) << why;
}

TEST_F(OutputPolicyTest, ASymlinkAtTheTargetIsReplacedNotFollowed) {
  const fs::path out = tmp("out_c");
  fs::remove_all(out);
  fs::create_directories(out);
  const fs::path victim = tmp("victim.txt");
  std::ofstream(victim) << "keep me\n";
  fs::create_symlink(victim, out / "tree.bt");
  Registry::instance().set_output_policy({out, false, false});
  (void)load(", output: tree.bt");
  EXPECT_FALSE(fs::is_symlink(out / "tree.bt"));
  std::ifstream in(victim);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "keep me");
  EXPECT_EQ(fs::status(out / "tree.bt").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
}

TEST_F(OutputPolicyTest, DryRunWritesNothing) {
  const fs::path out = tmp("out_d");
  fs::remove_all(out);
  Registry::instance().set_output_policy({out, true, false});
  const Scene s = load(", output: tree.bt");
  ASSERT_EQ(s.obstacles().size(), 1u);
  EXPECT_FALSE(fs::exists(out));
  Registry::instance().set_output_policy({{}, true, false});
  EXPECT_TRUE(load("").obstacles()[0].shape.file.empty());
}

TEST_F(OutputPolicyTest, WithoutAnOutputFolderAPrivateTemporaryFolder) {
  Registry::instance().set_output_policy({});
  const fs::path a = load("").obstacles()[0].shape.file;
  const fs::path b = load("").obstacles()[0].shape.file;
  EXPECT_NE(a.parent_path(), b.parent_path());  // unique, never a fixed name
  EXPECT_EQ(fs::status(a.parent_path()).permissions() & fs::perms::all, fs::perms::owner_all);
  EXPECT_EQ(fs::status(a).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_GE(occupied_leaves(*load_octree(a), 0.5).size(), 1u);
  fs::remove_all(a.parent_path());
  fs::remove_all(b.parent_path());
}

}  // namespace
}  // namespace recede::collision
