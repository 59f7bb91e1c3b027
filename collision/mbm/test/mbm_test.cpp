#include <algorithm>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include <recede/error.hpp>
#include <recede/mbm/problem.hpp>
#include <recede/robot_model.hpp>

#include "../../mesh/test/mutate.hpp"
#include "fcl_backend.hpp"

namespace recede::mbm {
namespace {

namespace fs = std::filesystem;
const fs::path kMbm = fs::path(RECEDE_DATA_DIR) / "mbm";
const fs::path kPanda = fs::path(RECEDE_DATA_DIR) / "panda_reference";

std::vector<fs::path> all_problems() {
  std::vector<fs::path> files;
  for (const auto& family : fs::directory_iterator(kMbm)) {
    if (!family.is_directory() || family.path().filename() == "meshes") continue;
    for (const auto& f : fs::directory_iterator(family.path()))
      if (f.path().extension() == ".yaml") files.push_back(f.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

RobotModel reference_panda(bool franka_limits) {
  RobotLoadOptions o;
  o.urdf = kPanda / "panda.urdf";
  o.srdf = kPanda / "panda.srdf";
  o.package_paths = {kPanda};
  if (franka_limits) o.limits = fs::path(RECEDE_SOURCE_DIR) / "configs/robots/panda/limits.yaml";
  if (franka_limits) return RobotModel::load(o);
  std::ifstream in(o.urdf);
  std::stringstream text;
  text << in.rdbuf();
  return RobotModel::from_urdf_string(text.str(), o.urdf.string());  // URDF (old, wider) limits
}

TEST(Mbm, ReadsBoxesWithFullSidesAndCylindersAndMeshes) {
  const Problem p = load_problem(kMbm / "cage/cage_0001.yaml");
  EXPECT_EQ(p.family, "cage");
  EXPECT_EQ(p.index, 1);
  ASSERT_EQ(p.joint_names.size(), 7u);
  EXPECT_EQ(p.start.size(), 7);
  EXPECT_EQ(p.obstacles.size(), 8u);
  for (const auto& o : p.obstacles) EXPECT_EQ(o.shape.type, ShapeType::kBox);
  const Problem k = load_problem(kMbm / "kitchen/kitchen_0003.yaml");
  ASSERT_EQ(k.obstacles.size(), 5u);
  EXPECT_EQ(k.obstacles[0].shape.type, ShapeType::kMesh);
  EXPECT_TRUE(fs::exists(k.obstacles[0].shape.file)) << k.obstacles[0].shape.file;
  EXPECT_EQ(k.notes.size(), 2u);
}

// A box of full size [sx, sy, sz] at the origin: points inside half the size collide.
TEST(Mbm, BoxSizeIsFullSideLength) {
  const fs::path dir = fs::temp_directory_path() / "recede_mbm_test/fam";
  fs::create_directories(dir);
  std::ofstream(dir / "p.yaml")
      << "joint_names: [x]\nstart: [0]\ngoal: [1]\nobstacles:\n"
         "  - {type: box, name: b, position: [1, 0, 0], orientation_xyzw: [0, 0, 0, 1], "
         "size: [0.4, 0.4, 0.4]}\n";
  const Problem p = load_problem(dir / "p.yaml");
  const RobotModel slider = RobotModel::from_urdf_string(
      "<robot name='s'><link name='base'/><link name='ball'><collision><geometry>"
      "<sphere radius='0.01'/></geometry></collision></link><joint name='x' type='prismatic'>"
      "<parent link='base'/><child link='ball'/><axis xyz='1 0 0'/>"
      "<limit lower='-2' upper='2' velocity='1' effort='1'/></joint></robot>",
      "<slider>");
  collision::FclChecker c(slider, problem_scene(p), {});
  JointVector q(1);
  q << 0.8 - 0.01 - 1e-3;  // sphere surface 1 mm short of the face at x = 0.8
  EXPECT_FALSE(c.in_collision(q));
  q << 0.8 - 0.01 + 1e-3;
  EXPECT_TRUE(c.in_collision(q));
}

// All 90 problems of data/mbm (one test per family, so ctest can spread them): start and goal are
// collision-free with the reference Panda's meshes (kitchen 3 and 10 touch only under the sphere
// model, so they must pass here), and within the current Franka position limits with a 1e-6 rad
// tolerance (many lie exactly on a limit), except table_under_pick 3, whose goal joint 4 lies
// outside the current range but inside the URDF's.
class MbmFamily : public ::testing::TestWithParam<std::string> {};

TEST_P(MbmFamily, StartsAndGoalsValidWithReferenceMeshes) {
  static const RobotModel panda = reference_panda(true);
  static const RobotModel panda_urdf_limits = reference_panda(false);
  const std::set<std::string> outside_franka = {"table_under_pick_0003.yaml"};
  constexpr double kTol = 1e-6;
  int problems = 0, meshes = 0;
  for (const auto& f : all_problems()) {
    if (f.parent_path().filename() != GetParam()) continue;
    SCOPED_TRACE(f.string());
    ++problems;
    const Problem p = load_problem(f);
    collision::FclChecker c(panda, problem_scene(p), {});
    for (const auto& [what, q_problem] : {std::pair{"start", p.start}, std::pair{"goal", p.goal}}) {
      const JointVector q = to_robot_order(p, q_problem, panda);
      EXPECT_FALSE(c.in_collision(q)) << what;
      const bool exception = outside_franka.count(f.filename().string()) > 0;
      const JointLimits& lim = exception ? panda_urdf_limits.limits() : panda.limits();
      for (int j = 0; j < 7; ++j) {
        EXPECT_GE(q[j], lim.lower()[j] - kTol) << what << " joint " << j + 1;
        EXPECT_LE(q[j], lim.upper()[j] + kTol) << what << " joint " << j + 1;
      }
    }
    for (const auto& o : p.obstacles) meshes += o.shape.type == ShapeType::kMesh;
  }
  EXPECT_EQ(problems, 10);
  const int expected_meshes = GetParam() == "kitchen" ? 50 : GetParam() == "table_bars" ? 30 : 0;
  EXPECT_EQ(meshes, expected_meshes);
}

INSTANTIATE_TEST_SUITE_P(Shared, MbmFamily,
                         ::testing::Values("bookshelf_small", "bookshelf_tall", "bookshelf_thin",
                                           "box", "cage", "table_pick", "table_under_pick",
                                           "kitchen", "table_bars"));

// load_problems: every problem under a folder, recursively and sorted by path; YAML files that are
// not problems are skipped; a malformed problem is an error.
TEST(Mbm, LoadProblemsListsAFolder) {
  const std::vector<Problem> all = load_problems(kMbm);
  ASSERT_EQ(all.size(), 90u);
  const std::vector<fs::path> files = all_problems();
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].file, files[i]);
  const fs::path dir = fs::temp_directory_path() / "recede_mbm_test/list";
  fs::remove_all(dir);
  fs::create_directories(dir / "fam/sub");
  const std::string problem =
      "family: fam\njoint_names: [x]\nstart: [0]\ngoal: [1]\nobstacles: []\n";
  std::ofstream(dir / "fam/sub/b.yml") << problem;
  std::ofstream(dir / "fam/a.yaml") << problem;
  std::ofstream(dir / "fam/notes.yaml") << "title: not a problem\n";
  std::ofstream(dir / "fam/readme.txt") << "family: fam\n";
  const std::vector<Problem> two = load_problems(dir);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].file.filename(), "a.yaml");
  EXPECT_EQ(two[1].file.filename(), "b.yml");
  EXPECT_EQ(two[1].family, "fam");
  std::ofstream(dir / "fam/c.yaml") << "family: fam\nstart: [0]\ngoal: [1]\nobstacles: []\n";
  EXPECT_THROW((void)load_problems(dir), ConfigError);  // no joint_names
}

TEST(Mbm, NinetyProblemsAndTheListedLimitException) {
  EXPECT_EQ(all_problems().size(), 90u);
  const RobotModel panda = reference_panda(true);
  // The listed exception really is outside the current Franka range (joint 4 > -0.0698).
  const Problem t = load_problem(kMbm / "table_under_pick/table_under_pick_0003.yaml");
  EXPECT_GT(t.goal[3], panda.limits().upper()[3]);
  EXPECT_NE(t.notes.at(0).find("OUTSIDE"), std::string::npos);
}

TEST(Mbm, BadProblemFilesAreConfigErrors) {
  const fs::path dir = fs::temp_directory_path() / "recede_mbm_test/bad";
  fs::create_directories(dir);
  auto expect_error = [&](const std::string& text, const std::string& pattern) {
    std::ofstream(dir / "p.yaml") << text;
    try {
      (void)load_problem(dir / "p.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ConfigError& e) {
      EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern))) << e.what();
    }
  };
  const std::string head = "joint_names: [a, b]\nstart: [0, 0]\ngoal: [1, 1]\n";
  expect_error("joint_names: [a, b]\nstart: [0]\ngoal: [1, 1]\nobstacles: []\n",
               "p.yaml:2.*expected 2 joint values");
  expect_error(
      head + "obstacles:\n  - {type: cone, position: [0,0,0], orientation_xyzw: [0,0,0,1]}\n",
      "unknown MBM obstacle type 'cone'");
  expect_error(head +
                   "obstacles:\n  - {type: box, position: [0,0,0], orientation_xyzw: [0,0,0,1], "
                   "size: [1, 0, 1]}\n",
               "box size must be");
  expect_error(head +
                   "obstacles:\n  - {type: mesh, position: [0,0,0], orientation_xyzw: [0,0,0,1], "
                   "mesh: meshes/none.stl}\n",
               "not found \\(tried .*none.stl");
  expect_error(head +
                   "obstacles:\n  - {type: box, position: [0,0,0], orientation_xyzw: [0,0,0,0], "
                   "size: [1, 1, 1]}\n",
               "quaternion");
  expect_error(head + "obstacle: []\n", "obstacle");
  expect_error("[1, 2", "");
}

// Seeded mutations of real problem files: every outcome is a loaded problem or a ConfigError.
TEST(Mbm, FuzzProblemFiles) {
  const fs::path dir = fs::temp_directory_path() / "recede_mbm_fuzz/fam";
  fs::create_directories(dir);
  std::error_code ec;  // meshes resolve against the folder above the family folder
  if (!fs::exists(dir.parent_path() / "meshes"))
    fs::create_directory_symlink(kMbm / "meshes", dir.parent_path() / "meshes", ec);
  std::vector<std::string> seeds;
  for (const char* f : {"cage/cage_0001.yaml", "kitchen/kitchen_0003.yaml",
                        "bookshelf_small/bookshelf_small_0002.yaml"}) {
    std::ifstream in(kMbm / f);
    std::stringstream s;
    s << in.rdbuf();
    seeds.push_back(s.str());
  }
  std::mt19937_64 rng(20240605);
  int accepted = 0, rejected = 0;
  for (int it = 0; it < 400; ++it) {
    const std::string text = collision::test::mutate(seeds[it % seeds.size()], rng);
    std::ofstream(dir / "p.yaml", std::ios::binary) << text;
    try {
      (void)load_problem(dir / "p.yaml");
      ++accepted;
    } catch (const ConfigError&) {
      ++rejected;
    }
  }
  EXPECT_EQ(accepted + rejected, 400);
  EXPECT_GT(rejected, 0);
}

}  // namespace
}  // namespace recede::mbm
