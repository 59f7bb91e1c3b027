// The spheres backend: hand-computed cases, bad inputs, batch vs single, octree/mesh obstacles,
// and agreement with the fcl backend on the SAME geometry (reference mesh Panda vs its covering
// sphere model; project primitive Panda vs its covering model) in three MotionBenchMaker scenes:
// a configuration FCL finds in collision that the spheres call free is a failure.
// RECEDE_SPHERES_AGREEMENT_CONFIGS=10000 gives the numbers of docs/spheres.md (default 2000).
#include "spheres_backend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <recede/collision/mesh.hpp>
#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

#include "fcl_backend.hpp"

namespace recede::collision {
namespace {

using Vec = Eigen::Vector3d;

JointVector q1(double v) {
  JointVector q(1);
  q[0] = v;
  return q;
}

// A slider (prismatic x) carrying one 0.1 m sphere at its origin.
RobotModel slider() {
  return RobotModel::from_urdf_string(
      "<robot name='slider'><link name='base'/>"
      "<link name='ball'><collision><geometry><sphere radius='0.1'/></geometry></collision></link>"
      "<joint name='x' type='prismatic'><parent link='base'/><child link='ball'/>"
      "<axis xyz='1 0 0'/><limit lower='-3' upper='3' velocity='1' effort='1'/></joint></robot>",
      "<slider>");
}
SphereModel one_sphere(const std::string& link = "ball", double r = 0.1) {
  SphereModel m;
  m.links.push_back({link, {{Vec::Zero(), r}}, {"<test>", 0, 0}});
  return m;
}
Obstacle make(const std::string& name, ShapeType t, Vec p, Vec size = Vec::Zero(), double r = 0,
              double len = 0, Eigen::Matrix3d R = Eigen::Matrix3d::Identity()) {
  Obstacle o;
  o.name = name;
  o.shape.type = t;
  o.shape.size = size;
  o.shape.radius = r;
  o.shape.length = len;
  o.X_WO.p = p;
  o.X_WO.R = R;
  return o;
}

TEST(Spheres, HandComputedPrimitives) {
  const RobotModel robot = slider();
  // Box [0.9, 1.1] in x; the ball touches it at x = 0.8.
  {
    SpheresChecker c(robot, Scene({make("wall", ShapeType::kBox, {1, 0, 0}, {0.2, 0.2, 0.2})}),
                     one_sphere(), {});
    EXPECT_FALSE(c.in_collision(q1(0.79)));
    EXPECT_TRUE(c.in_collision(q1(0.81)));
    EXPECT_TRUE(c.in_collision(q1(1.0)));
    EXPECT_NEAR(c.distance(q1(0.5)).distance_m, 0.3, 1e-12);
    EXPECT_NEAR(c.distance(q1(1.0)).distance_m, -0.2, 1e-12);  // centre inside: -(0.1 + 0.1)
    EXPECT_EQ(c.body_name(c.distance(q1(0.5)).body_b), "obstacle:wall");
    EXPECT_EQ(c.body_name(c.distance(q1(0.5)).body_a), "ball/0");
  }
  // Box corner: rotated 45 deg about z, half-diagonal 0.1*sqrt(2) along x.
  {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 4, Vec::UnitZ()).toRotationMatrix();
    SpheresChecker c(robot,
                     Scene({make("d", ShapeType::kBox, {1, 0, 0}, {0.2, 0.2, 0.2}, 0, 0, R)}),
                     one_sphere(), {});
    const double touch = 1.0 - 0.1 * std::sqrt(2.0) - 0.1;
    EXPECT_FALSE(c.in_collision(q1(touch - 1e-4)));
    EXPECT_TRUE(c.in_collision(q1(touch + 1e-4)));
    // The same edge with the box tilted about y (not z-aligned: the general box test), single
    // and batched.
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(M_PI / 4, Vec::UnitY()).toRotationMatrix();
    SpheresChecker t(robot,
                     Scene({make("t", ShapeType::kBox, {1, 0, 0}, {0.2, 0.2, 0.2}, 0, 0, Ry)}),
                     one_sphere(), {});
    EXPECT_FALSE(t.in_collision(q1(touch - 1e-4)));
    EXPECT_TRUE(t.in_collision(q1(touch + 1e-4)));
    const std::vector<JointVector> qs = {q1(touch - 1e-3), q1(touch + 1e-3), q1(0.0), q1(1.0)};
    bool out[4];
    t.in_collision_batch(qs.data(), 4, out);
    EXPECT_FALSE(out[0]);
    EXPECT_TRUE(out[1]);
    EXPECT_FALSE(out[2]);
    EXPECT_TRUE(out[3]);
    c.in_collision_batch(qs.data(), 4, out);
    EXPECT_FALSE(out[0]);
    EXPECT_TRUE(out[1]);
  }
  // Cylinder along y (rotated), radius 0.05, length 0.4, at x = 1: side contact at 0.85;
  // a cylinder along x: cap contact at 1 - 0.2 - 0.1 = 0.7.
  {
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(M_PI / 2, Vec::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d Rx = Eigen::AngleAxisd(M_PI / 2, Vec::UnitY()).toRotationMatrix();
    SpheresChecker side(robot,
                        Scene({make("c", ShapeType::kCylinder, {1, 0, 0}, {}, 0.05, 0.4, Ry)}),
                        one_sphere(), {});
    EXPECT_FALSE(side.in_collision(q1(0.849)));
    EXPECT_TRUE(side.in_collision(q1(0.851)));
    EXPECT_NEAR(side.distance(q1(0.5)).distance_m, 0.35, 1e-12);
    SpheresChecker cap(robot,
                       Scene({make("c", ShapeType::kCylinder, {1, 0, 0}, {}, 0.05, 0.4, Rx)}),
                       one_sphere(), {});
    EXPECT_FALSE(cap.in_collision(q1(0.699)));
    EXPECT_TRUE(cap.in_collision(q1(0.701)));
    // Cylinder rim: the ball approaches the rim diagonally (centre at (x, 0.05 + d, 0)).
    SpheresChecker capsule(robot,
                           Scene({make("k", ShapeType::kCapsule, {1, 0, 0}, {}, 0.05, 0.4, Rx)}),
                           one_sphere(), {});
    EXPECT_FALSE(capsule.in_collision(q1(0.649)));  // 1 - 0.2 - 0.05 - 0.1
    EXPECT_TRUE(capsule.in_collision(q1(0.651)));
    SpheresChecker ball(robot, Scene({make("s", ShapeType::kSphere, {1, 0, 0}, {}, 0.05)}),
                        one_sphere(), {});
    EXPECT_FALSE(ball.in_collision(q1(0.849)));
    EXPECT_TRUE(ball.in_collision(q1(0.851)));
  }
  // Padding inflates the robot spheres.
  SpheresOptions pad;
  pad.padding_m = 0.05;
  SpheresChecker p(robot, Scene({make("wall", ShapeType::kBox, {1, 0, 0}, {0.2, 0.2, 0.2})}),
                   one_sphere(), pad);
  EXPECT_TRUE(p.in_collision(q1(0.79)));
  // Beyond the joint limits (+-3) the checks stay exact (no pruning by the limits).
  SpheresChecker far(robot, Scene({make("far", ShapeType::kBox, {5, 0, 0}, {0.2, 0.2, 0.2})}),
                     one_sphere(), {});
  EXPECT_TRUE(far.in_collision(q1(5.0)));
  EXPECT_FALSE(far.in_collision(q1(2.9)));
  {
    const std::vector<JointVector> qs = {q1(5.0), q1(2.9)};
    bool out[2];
    far.in_collision_batch(qs.data(), 2, out);
    EXPECT_TRUE(out[0]);
    EXPECT_FALSE(out[1]);
  }
  auto clone = p.clone();
  EXPECT_TRUE(clone->in_collision(q1(0.79)));
  EXPECT_FALSE(clone->in_collision(q1(0.0)));
}

TEST(Spheres, CylinderRimExact) {
  // A sphere of radius 0.1 moving along the diagonal towards the rim of a z-cylinder
  // (radius 0.2, half length 0.3) at the origin: contact when |(x - 0.2, z - 0.3)| = 0.1.
  const RobotModel robot = RobotModel::from_urdf_string(
      "<robot name='d'><link name='base'/><link name='ball'><collision><geometry>"
      "<sphere radius='0.1'/></geometry></collision></link><joint name='x' type='prismatic'>"
      "<parent link='base'/><child link='ball'/><axis xyz='0.70710678118654752 0 "
      "0.70710678118654752'/><limit lower='-3' upper='3' velocity='1' effort='1'/></joint></robot>",
      "<diag>");
  // Ball centre = s (1,0,1)/sqrt2 + (0.2 - 0.3, 0, 0): rim point (0.2, 0.3) reached at ...
  SpheresChecker c(robot, Scene({make("c", ShapeType::kCylinder, {0.1, 0, -0.0}, {}, 0.2, 0.6)}),
                   one_sphere(), {});
  // Relative to the cylinder centre (0.1, 0, 0) the ball is at (s/sqrt2 - 0.1, 0, s/sqrt2).
  // Distance to the rim (0.2, 0.3): sqrt((u - 0.3)^2 + (u - 0.3)^2) for u = s/sqrt2 >= 0.3.
  const double u_touch = 0.3 + 0.1 / std::sqrt(2.0);
  const double s_touch = u_touch * std::sqrt(2.0);
  EXPECT_TRUE(c.in_collision(q1(s_touch - 1e-4)));
  EXPECT_FALSE(c.in_collision(q1(s_touch + 1e-4)));
  EXPECT_NEAR(c.distance(q1(s_touch + 0.01)).distance_m, 0.01, 1e-9);
}

TEST(Spheres, BadInputs) {
  const RobotModel robot = slider();
  const auto dir = std::filesystem::temp_directory_path();
  // Unknown link: ConfigError naming it (and suggesting the real one).
  try {
    SpheresChecker c(robot, Scene(), one_sphere("bal"), {});
    FAIL() << "no error for an unknown link";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("link 'bal'.*does not have.*'ball'")))
        << e.what();
  }
  // radius <= 0 in a file.
  const auto bad = dir / "recede_spheres_bad_radius.yaml";
  std::ofstream(bad) << "links:\n  ball:\n    - {center: [0, 0, 0], radius: 0.0}\n";
  SpheresOptions o;
  o.model = bad;
  try {
    SpheresChecker c(robot, Scene(), o);
    FAIL() << "no error for radius 0";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("radius must be > 0"))) << e.what();
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("recede_spheres_bad_radius.yaml:3")))
        << e.what();
  }
  std::ofstream(bad) << "links:\n  ball:\n    - {center: [0, 0, 0], radius: -0.1}\n";
  EXPECT_THROW(SpheresChecker(robot, Scene(), o), ConfigError);
  std::ofstream(bad) << "links:\n  ball:\n    - {center: [0, 0], radius: 0.1}\n";
  EXPECT_THROW(SpheresChecker(robot, Scene(), o), ConfigError);
  // Missing file.
  o.model = dir / "recede_spheres_no_such_model.yaml";
  try {
    SpheresChecker c(robot, Scene(), o);
    FAIL() << "no error for a missing file";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("not found.*no_such_model"))) << e.what();
  }
  // A link with geometry but no spheres.
  SphereModel empty;
  EXPECT_THROW(SpheresChecker(robot, Scene(), empty, {}), ConfigError);
  SpheresOptions allow;
  allow.allow_missing_links = true;
  EXPECT_FALSE(SpheresChecker(robot, Scene(), empty, allow).in_collision(q1(0)));
}

TEST(Spheres, OctreeAndMeshObstacles) {
  const RobotModel robot = slider();
  const auto file = std::filesystem::temp_directory_path() / "recede_spheres_test.bt";
  {
    octomap::OcTree tree(0.05);
    tree.updateNode(octomap::point3d(1.0f, 0.0f, 0.0f), true);
    tree.updateNode(octomap::point3d(1.0f, 0.0f, 0.0f), true);
    ASSERT_TRUE(tree.writeBinary(file.string()));
  }
  Obstacle oc;
  oc.name = "map";
  oc.shape.type = ShapeType::kOctree;
  oc.shape.file = file.string();
  SpheresChecker c(robot, Scene({oc}), one_sphere(), {});
  EXPECT_EQ(c.num_obstacle_primitives(), 1);
  EXPECT_FALSE(c.in_collision(q1(0.0)));
  EXPECT_TRUE(c.in_collision(q1(1.0)));
  EXPECT_FALSE(c.in_collision(q1(1.5)));
  Obstacle missing = oc;
  missing.shape.file = "/nonexistent/map.bt";
  EXPECT_THROW(SpheresChecker(robot, Scene({missing}), one_sphere(), {}), ConfigError);
  // A mesh obstacle: boxes around its surface (conservative).
  Obstacle mesh;
  mesh.name = "shelves";
  mesh.shape.type = ShapeType::kMesh;
  mesh.shape.file = std::string(RECEDE_DATA_DIR) + "/panda_reference/meshes/collision/link0.obj";
  mesh.X_WO.p = {2.0, 0, 0};
  SpheresChecker m(robot, Scene({mesh}), one_sphere(), {});
  EXPECT_TRUE(m.in_collision(q1(2.0)));
  EXPECT_FALSE(m.in_collision(q1(0.0)));
}

// A U of triangles (walls x = 1 and a slanted one from x = 1.6 at z = -0.5 to 1.7 at z = 0.5,
// floor z = -0.5; all |y| <= 0.5) as an ASCII STL.
void write_u_stl(const std::filesystem::path& f) {
  const std::vector<std::array<Vec, 4>> quads = {
      {Vec(1.0, -0.5, -0.5), Vec(1.0, 0.5, -0.5), Vec(1.0, 0.5, 0.5), Vec(1.0, -0.5, 0.5)},
      {Vec(1.6, -0.5, -0.5), Vec(1.6, 0.5, -0.5), Vec(1.7, 0.5, 0.5), Vec(1.7, -0.5, 0.5)},
      {Vec(1.0, -0.5, -0.5), Vec(1.6, -0.5, -0.5), Vec(1.6, 0.5, -0.5), Vec(1.0, 0.5, -0.5)}};
  std::ofstream o(f);
  o << "solid u\n";
  for (const auto& q : quads)
    for (const auto& t : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
      o << " facet normal 0 0 0\n  outer loop\n";
      for (int i : t) o << "   vertex " << q[i].x() << " " << q[i].y() << " " << q[i].z() << "\n";
      o << "  endloop\n endfacet\n";
    }
  o << "endsolid u\n";
}

TEST(SpheresMesh, SurfaceBoxesNotBoundingBox) {
  const RobotModel robot = slider();
  const auto file = std::filesystem::temp_directory_path() / "recede_spheres_u.stl";
  write_u_stl(file);
  Obstacle u;
  u.name = "u";
  u.shape.type = ShapeType::kMesh;
  u.shape.file = file.string();
  SpheresChecker c(robot, Scene({u}), one_sphere(), {});
  EXPECT_GT(c.num_obstacle_primitives(), 2);
  EXPECT_LE(c.num_obstacle_primitives(), 40);
  EXPECT_FALSE(c.in_collision(q1(0.85)));  // outside, 0.05 m clear of the wall x = 1
  EXPECT_TRUE(c.in_collision(q1(0.95)));   // touches the wall x = 1
  EXPECT_TRUE(c.in_collision(q1(1.05)));
  EXPECT_FALSE(c.in_collision(q1(1.3)));   // inside the U, clear of its walls
  EXPECT_FALSE(c.in_collision(q1(1.45)));  // 0.199 m from the slanted wall
  EXPECT_TRUE(c.in_collision(q1(1.58)));   // 0.07 m from it
  EXPECT_FALSE(c.in_collision(q1(1.85)));  // outside, 0.05 m beyond the slanted wall's top
  const DistanceResult d = c.distance(q1(1.3));
  EXPECT_NEAR(d.distance_m, 0.2, 1e-5);  // to the wall x = 1 (same boxes as in_collision)
  EXPECT_EQ(c.body_name(d.body_b), "obstacle:u");
  EXPECT_LT(c.distance(q1(1.05)).distance_m, 0.0);
  EXPECT_EQ(c.body_name(c.distance(q1(1.05)).body_b), "obstacle:u");
  const JointVector qs[3] = {q1(0.85), q1(1.3), q1(1.05)};
  bool out[3];
  c.in_collision_batch(qs, 3, out);
  EXPECT_FALSE(out[0]);
  EXPECT_FALSE(out[1]);
  EXPECT_TRUE(out[2]);
  SpheresOptions bad;
  bad.mesh_voxel_m = 0.0;
  EXPECT_THROW(SpheresChecker(robot, Scene({u}), one_sphere(), bad), ConfigError);
  bad.mesh_voxel_m = 0.02;
  bad.mesh_slab_m = -1.0;
  EXPECT_THROW(SpheresChecker(robot, Scene({u}), one_sphere(), bad), ConfigError);
  std::filesystem::remove(file);
}

// Every point of every triangle of the MBM meshes lies in a box (vertices, edge midpoints and
// random interior points); prints the box counts (docs/spheres.md §2).
TEST(SpheresMesh, MbmMeshBoxesCoverTriangles) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (const std::string name :
       {"kitchen/cupboard", "kitchen/cupboard_door_l", "kitchen/cupboard_door_r",
        "kitchen/dishwasher_door", "kitchen/kitchen_counter", "table_bars/left_bars",
        "table_bars/right_bars", "table_bars/shelves"}) {
    const TriangleMesh mesh =
        load_mesh(std::string(RECEDE_DATA_DIR) + "/mbm/meshes/" + name + ".stl", Vec::Ones());
    const SpheresOptions def;
    const auto boxes =
        mesh_surface_boxes(mesh.vertices, mesh.triangles, def.mesh_voxel_m, def.mesh_slab_m);
    double volume = 0;
    Vec lo = Vec::Constant(1e9), hi = -lo;
    for (const auto& b : boxes) {
      volume += (b[3] - b[0]) * (b[4] - b[1]) * (b[5] - b[2]);
      lo = lo.cwiseMin(Vec(b[0], b[1], b[2])), hi = hi.cwiseMax(Vec(b[3], b[4], b[5]));
    }
    std::printf(
        "[mesh boxes] %s: %zu triangles -> %zu boxes (voxel %.3f m, slab %.3f m), box volume "
        "%.1f%% of the bounding box's\n",
        name.c_str(), mesh.triangles.size(), boxes.size(), def.mesh_voxel_m, def.mesh_slab_m,
        100.0 * volume / (hi - lo).prod());
    EXPECT_LE(boxes.size(), 1500u) << name;
    auto covered = [&](const Vec& p) {
      for (const auto& bx : boxes)
        if (p.x() >= bx[0] && p.x() <= bx[3] && p.y() >= bx[1] && p.y() <= bx[4] &&
            p.z() >= bx[2] && p.z() <= bx[5])
          return true;
      return false;
    };
    // Tight: the cupboard's cavity (below and above its shelf) is in no box (its bounding box
    // holds it).
    if (name == "kitchen/cupboard") {
      EXPECT_FALSE(covered(Vec(0.75, -0.3, 1.5))) << name;
      EXPECT_FALSE(covered(Vec(0.75, -0.3, 1.85))) << name;
    }
    int uncovered = 0;
    for (const auto& t : mesh.triangles) {
      const Vec a = mesh.vertices[static_cast<std::size_t>(t[0])];
      const Vec b = mesh.vertices[static_cast<std::size_t>(t[1])];
      const Vec c = mesh.vertices[static_cast<std::size_t>(t[2])];
      std::vector<Vec> pts = {a, b, c, 0.5 * (a + b), 0.5 * (b + c), 0.5 * (a + c)};
      for (int k = 0; k < 4; ++k) {
        double x = u01(rng), y = u01(rng);
        if (x + y > 1) x = 1 - x, y = 1 - y;
        pts.push_back(a + x * (b - a) + y * (c - a));
      }
      for (const Vec& p : pts) uncovered += !covered(p);
    }
    EXPECT_EQ(uncovered, 0) << name;
  }
}

// --------------------------------------------------------------------------- Panda agreement
RobotModel reference_panda() {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_DATA_DIR) + "/panda_reference/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_DATA_DIR) + "/panda_reference/panda.srdf";
  o.package_paths = {std::string(RECEDE_DATA_DIR) + "/panda_reference"};
  return RobotModel::load(o);
}
RobotModel project_panda() {
  RobotLoadOptions o;
  o.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  o.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  o.srdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.srdf";
  return RobotModel::load(o);
}
// The MBM yaml names meshes relative to the suite folder (meshes/kitchen/x.stl beside kitchen/);
// parse_obstacles resolves them beside the yaml: point them at data/mbm/meshes.
Scene mbm_scene_of(const ConfigNode& doc) {
  std::vector<Obstacle> obstacles = parse_obstacles(doc.at("obstacles"));
  for (Obstacle& o : obstacles)
    if (o.shape.type == ShapeType::kMesh && !std::filesystem::exists(o.shape.file)) {
      const std::filesystem::path f(o.shape.file);
      o.shape.file = (f.parent_path().parent_path().parent_path().parent_path() / "meshes" /
                      f.parent_path().filename() / f.filename())
                         .string();
    }
  return Scene(obstacles);
}
Scene mbm_scene(const std::string& family, int index) {
  char name[64];
  std::snprintf(name, sizeof(name), "%s/%s_%04d.yaml", family.c_str(), family.c_str(), index);
  return mbm_scene_of(load_yaml_file(std::string(RECEDE_DATA_DIR) + "/mbm/" + name));
}
std::vector<JointVector> random_configurations(const RobotModel& m, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<JointVector> out;
  for (int k = 0; k < count; ++k) {
    JointVector q(m.dof());
    for (int i = 0; i < m.dof(); ++i)
      q[i] =
          std::uniform_real_distribution<double>(m.limits().lower()[i], m.limits().upper()[i])(rng);
    out.push_back(q);
  }
  return out;
}
int agreement_configs() {
  const char* env = std::getenv("RECEDE_SPHERES_AGREEMENT_CONFIGS");
  return env ? std::max(1, std::atoi(env)) : 2000;
}

void agreement(const RobotModel& robot, const std::string& model_file, bool meshes,
               const std::string& label, bool self_collision = true,
               const std::vector<std::string>& families = {"bookshelf_small", "cage",
                                                           "table_pick"}) {
  const int n = agreement_configs();
  for (const std::string& family : families) {
    const Scene scene = mbm_scene(family, 1);
    FclOptions fo;
    fo.use_meshes = meshes;
    fo.self_collision = self_collision;
    FclChecker fcl(robot, scene, fo);
    SpheresOptions so;
    so.model = model_file;
    so.self_collision = self_collision;
    SpheresChecker sph(robot, scene, so);
    const auto qs = random_configurations(robot, n, 7);
    std::vector<char> batch_raw(qs.size());
    bool* batch = reinterpret_cast<bool*>(batch_raw.data());
    sph.in_collision_batch(qs.data(), static_cast<int>(qs.size()), batch);
    int fcl_hits = 0, false_free = 0, false_free_batch = 0, conservative = 0, batch_not_single = 0,
        single_not_batch = 0;
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const bool f = fcl.in_collision(qs[i]);
      const bool s = sph.in_collision(qs[i]);
      fcl_hits += f;
      if (f && !s) {
        if (false_free++ < 3)
          ADD_FAILURE() << label << " " << family << ": false free at " << qs[i].transpose();
      }
      false_free_batch += f && !batch[i];
      conservative += !f && s;
      batch_not_single += batch[i] && !s;
      // A batch-only hit must be a near-contact the float slack explains (both spheres of a
      // self pair carry kFloatSlack_m), never a kernel that flags free configurations.
      if (batch[i] && !s) {
        EXPECT_LE(sph.distance(qs[i]).distance_m, 2 * SpheresChecker::kFloatSlack_m + 1e-5)
            << label << " " << family << ": batch-only hit at " << qs[i].transpose();
      }
      single_not_batch += s && !batch[i];
    }
    const int fcl_free = n - fcl_hits;
    std::printf(
        "[agreement] %s %s_0001: %d configs, fcl in collision %d, false-free %d (batch %d), "
        "conservative %d = %.1f%% of fcl-free, batch-only hits %d\n",
        label.c_str(), family.c_str(), n, fcl_hits, false_free, false_free_batch, conservative,
        fcl_free > 0 ? 100.0 * conservative / fcl_free : 0.0, batch_not_single);
    EXPECT_EQ(false_free, 0) << label << " " << family;
    EXPECT_EQ(false_free_batch, 0) << label << " " << family;
    EXPECT_EQ(single_not_batch, 0) << "the batch kernel must be at least as conservative";
  }
}

TEST(SpheresAgreement, ReferenceMeshPandaVsFclMeshes) {
  agreement(reference_panda(),
            std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres.yaml", true,
            "reference-mesh");
}

// The excess-bounded cover model (`recede spherize --method cover`), the same checks.
TEST(SpheresAgreement, ReferenceMeshTightPandaVsFclMeshes) {
  agreement(reference_panda(),
            std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres_tight.yaml", true,
            "reference-mesh-tight");
}

// The mesh-obstacle scenes (kitchen, table_bars: every obstacle a mesh, become surface boxes).
TEST(SpheresAgreement, ReferenceMeshPandaVsFclMeshObstacles) {
  agreement(reference_panda(),
            std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres.yaml", true,
            "reference-mesh", true, {"kitchen", "table_bars"});
}
TEST(SpheresAgreement, ReferenceMeshTightPandaVsFclMeshObstacles) {
  agreement(reference_panda(),
            std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres_tight.yaml", true,
            "reference-mesh-tight", true, {"kitchen", "table_bars"});
}

// The MBM start and goal of kitchen_0001 / table_bars_0001: whatever fcl (meshes) calls free,
// the tight sphere model must call free too (there the arm reaches into the meshes' bounding
// boxes).
TEST(SpheresAgreement, MeshSceneEndpointsFreeWhereFclFree) {
  const RobotModel robot = reference_panda();
  SpheresOptions so;
  so.model = std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres_tight.yaml";
  int fcl_free = 0;
  // RECEDE_SPHERES_ALL_ENDPOINTS=1: also print problems 2..10 (asserted: 0001 only).
  const int last = std::getenv("RECEDE_SPHERES_ALL_ENDPOINTS") ? 10 : 1;
  for (int index = 1; index <= last; ++index)
    for (const std::string family : {"kitchen", "table_bars"}) {
      char name[64];
      std::snprintf(name, sizeof(name), "%s_%04d", family.c_str(), index);
      const ConfigNode doc =
          load_yaml_file(std::string(RECEDE_DATA_DIR) + "/mbm/" + family + "/" + name + ".yaml");
      const Scene scene = mbm_scene_of(doc);
      FclOptions fo;
      fo.use_meshes = true;
      FclChecker fcl(robot, scene, fo);
      SpheresChecker sph(robot, scene, so);
      for (const std::string key : {"start", "goal"}) {
        const std::vector<double> v = doc.at(key).as_double_vector();
        ASSERT_EQ(static_cast<int>(v.size()), robot.dof());
        JointVector q(robot.dof());
        for (int i = 0; i < robot.dof(); ++i) q[i] = v[static_cast<std::size_t>(i)];
        const bool f = fcl.in_collision(q), s = sph.in_collision(q);
        const DistanceResult d = sph.distance(q);
        std::printf("[endpoints] %s %s: fcl %s, spheres %s (distance %.4f m, %s - %s)\n", name,
                    key.c_str(), f ? "collision" : "free", s ? "collision" : "free", d.distance_m,
                    sph.body_name(d.body_a).c_str(), sph.body_name(d.body_b).c_str());
        if (index > 1) continue;
        if (!f) {
          ++fcl_free;
          EXPECT_FALSE(s) << name << " " << key << ": " << sph.body_name(d.body_a) << " hits "
                          << sph.body_name(d.body_b);
        } else {
          EXPECT_TRUE(s) << name << " " << key;
        }
      }
    }
  EXPECT_GT(fcl_free, 0);
}

TEST(SpheresAgreement, ProjectPandaVsFclPrimitives) {
  agreement(project_panda(), std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/spheres.yaml",
            false, "project-primitives");
}

// The same without self-collision (both backends): robot-vs-scene agreement only.
TEST(SpheresAgreement, ProjectPandaVsFclPrimitivesSceneOnly) {
  agreement(project_panda(), std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/spheres.yaml",
            false, "project-primitives-scene-only", false);
}
TEST(SpheresAgreement, ReferenceMeshPandaVsFclMeshesSceneOnly) {
  agreement(reference_panda(),
            std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres.yaml", true,
            "reference-mesh-scene-only", false);
}

TEST(SpheresAgreement, ReadyPoseIsFreeAndDistanceSign) {
  const RobotModel robot = reference_panda();
  SpheresOptions so;
  so.model = std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres.yaml";
  const Scene scene = mbm_scene("cage", 1);
  SpheresChecker c(robot, scene, so);
  JointVector ready(7);
  ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  EXPECT_FALSE(c.in_collision(ready));
  EXPECT_GT(c.distance(ready).distance_m, 0.0);
  for (const auto& q : random_configurations(robot, 300, 3)) {
    const bool hit = c.in_collision(q);
    const double d = c.distance(q).distance_m;
    EXPECT_EQ(hit, d <= 0.0) << "distance " << d << " at " << q.transpose();
  }
}

// Self-collision only (empty scene), where the q6/q7 pair tables decide most lanes: the exact
// single path must equal distance() <= 0 everywhere, inside and outside the joint limits (the
// tables only cover the limits), and the batch must contain it within the float slack.
TEST(SpheresAgreement, SelfPairTablesAreExact) {
  const RobotModel robot = reference_panda();
  SpheresOptions so;
  so.model = std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres.yaml";
  SpheresChecker c(robot, Scene(), so);
  SpheresOptions ao = so;
  ao.simd = SpheresOptions::Simd::kAvx2;
  SpheresChecker capped(robot, Scene(), ao);  // 8 lanes where c runs 16 (AVX-512 CPUs)
  EXPECT_EQ(capped.lanes(), 8);
  so.simd = SpheresOptions::Simd::kPortable;
  SpheresChecker portable(robot, Scene(), so);
  EXPECT_FALSE(portable.uses_avx2());
  EXPECT_EQ(portable.lanes(), 8);
  std::printf("[kernel] auto: %d lanes%s\n", c.lanes(), c.uses_avx2() ? " (SIMD)" : " (portable)");
  auto qs = random_configurations(robot, 2000, 11);
  std::mt19937_64 rng(5);
  for (std::size_t i = 0; i < qs.size(); i += 7) {  // some beyond the limits of joints 6 and 7
    qs[i][5] += std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
    qs[i][6] += std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
  }
  std::vector<char> raw(qs.size());
  bool* batch = reinterpret_cast<bool*>(raw.data());
  c.in_collision_batch(qs.data(), static_cast<int>(qs.size()), batch);
  std::vector<char> raw_portable(qs.size());
  bool* batch_portable = reinterpret_cast<bool*>(raw_portable.data());
  portable.in_collision_batch(qs.data(), static_cast<int>(qs.size()), batch_portable);
  std::vector<char> raw_capped(qs.size());
  bool* batch_capped = reinterpret_cast<bool*>(raw_capped.data());
  capped.in_collision_batch(qs.data(), static_cast<int>(qs.size()), batch_capped);
  int hits = 0;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    const bool hit = c.in_collision(qs[i]);
    const double d = c.distance(qs[i]).distance_m;
    hits += hit;
    EXPECT_EQ(hit, d <= 0.0) << "distance " << d << " at " << qs[i].transpose();
    if (hit) {
      EXPECT_TRUE(batch[i]) << "batch misses a hit at " << qs[i].transpose();
    }
    if (batch[i] && !hit) {
      EXPECT_LE(d, 2 * SpheresChecker::kFloatSlack_m + 1e-5);
    }
    if (hit) {
      EXPECT_TRUE(batch_portable[i]) << "portable batch misses a hit at " << qs[i].transpose();
    }
    if (batch_portable[i] && !hit) {
      EXPECT_LE(d, 2 * SpheresChecker::kFloatSlack_m + 1e-5);
    }
    // The same float arithmetic per lane, whatever the block width.
    EXPECT_EQ(batch_capped[i], batch[i])
        << "8 vs " << c.lanes() << " lanes at " << qs[i].transpose();
  }
  EXPECT_GT(hits, 100);  // the sample does exercise self-collisions
  EXPECT_LT(hits, 1900);
}

// ------------------------------------------------------------------------- batched motion check
// The reference: every sample of the CollisionChecker::motion_valid contract through the single
// (double) in_collision, in index order.
bool motion_by_samples(CollisionChecker& c, const JointVector& q0, const JointVector& q1,
                       double resolution_rad) {
  const double span = (q1 - q0).cwiseAbs().maxCoeff();
  const auto n = std::max(1L, static_cast<long>(std::ceil(span / resolution_rad)));
  for (long i = 0; i <= n; ++i) {
    const JointVector q =
        i == 0   ? q0
        : i == n ? q1
                 : JointVector(q0 + (q1 - q0) * (static_cast<double>(i) / static_cast<double>(n)));
    if (c.in_collision(q)) return false;
  }
  return true;
}

// Random edges in MBM scenes: a free start (so verdicts are mixed), a random direction, length
// drawn from short planner edges (0.1-0.5 rad) and long path edges (up to 2.5 rad).
struct Edge {
  JointVector q0, q1;
  double resolution_rad;
};
std::vector<Edge> random_edges(const RobotModel& robot, CollisionChecker& c, int count,
                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double kRes[] = {0.005, 0.005, 0.005, 0.001, 0.02, 0.3};  // 0.3: 1-2 segments
  std::vector<Edge> out;
  const auto starts = random_configurations(robot, 40 * count, seed + 1);
  for (const JointVector& q0 : starts) {
    if (static_cast<int>(out.size()) == count) break;
    if (c.in_collision(q0)) continue;
    JointVector d(robot.dof());
    for (int j = 0; j < robot.dof(); ++j) d[j] = u(rng);
    const double len = out.size() % 4 == 3 ? 0.5 + 2.0 * (u(rng) + 1) : 0.3 + 0.2 * u(rng);
    Edge e{q0, JointVector(q0 + d * (len / d.norm())), kRes[out.size() % 6]};
    if (out.size() % 50 == 7) e.q1 = e.q0;  // zero-length edges too
    out.push_back(e);
  }
  return out;
}

TEST(SpheresMotion, BatchedEqualsSampleLoop) {
  const RobotModel robot = reference_panda();
  SpheresOptions so;
  so.model = std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres.yaml";
  SpheresOptions po = so;
  po.simd = SpheresOptions::Simd::kPortable;
  SpheresOptions ao = so;
  ao.simd = SpheresOptions::Simd::kAvx2;
  for (const std::string family :
       {"bookshelf_small", "cage", "table_pick", "box", "bookshelf_thin"}) {
    const Scene scene = mbm_scene(family, 1);
    SpheresChecker c(robot, scene, so);
    SpheresChecker portable(robot, scene, po);
    SpheresChecker capped(robot, scene, ao);
    auto clone = c.clone();
    int invalid = 0;
    const auto edges = random_edges(robot, c, 1500, 17);
    ASSERT_EQ(edges.size(), 1500u) << family;
    for (const Edge& e : edges) {
      const bool ref = motion_by_samples(c, e.q0, e.q1, e.resolution_rad);
      invalid += !ref;
      EXPECT_EQ(c.motion_valid(e.q0, e.q1, e.resolution_rad), ref)
          << family << " " << e.q0.transpose() << " -> " << e.q1.transpose() << " @ "
          << e.resolution_rad;
      EXPECT_EQ(portable.motion_valid(e.q0, e.q1, e.resolution_rad), ref) << family << " portable";
      EXPECT_EQ(capped.motion_valid(e.q0, e.q1, e.resolution_rad), ref) << family << " 8 lanes";
      EXPECT_EQ(clone->motion_valid(e.q1, e.q0, e.resolution_rad),
                motion_by_samples(c, e.q1, e.q0, e.resolution_rad))
          << family << " reversed";
      EXPECT_EQ(motion_valid_discrete(c, e.q0, e.q1, e.resolution_rad), ref) << family;
    }
    std::printf("[motion] %s_0001: %zu edges, %d invalid\n", family.c_str(), edges.size(), invalid);
    EXPECT_GT(invalid, 100) << family << ": the edges exercise collisions";
    EXPECT_LT(invalid, 1400) << family;
  }
}

// The kernel's cluster level only gates work: every cluster size gives the same verdicts
// (configurations and edges, tight model, the batched and the single-configuration kernels).
TEST(SpheresMotion, ClusterSizeNeverChangesVerdicts) {
  const RobotModel robot = reference_panda();
  SpheresOptions so;
  so.model = std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres_tight.yaml";
  for (const std::string family : {"cage", "table_pick", "bookshelf_thin"}) {
    const Scene scene = mbm_scene(family, 1);
    so.cluster_spheres = 512;  // one cluster per link: the link bound gates alone
    SpheresChecker ref(robot, scene, so);
    const auto qs = random_configurations(robot, 1500, 23);
    const auto edges = random_edges(robot, ref, 300, 29);
    for (int size : {1, 3, 8}) {
      so.cluster_spheres = size;
      SpheresChecker c(robot, scene, so);
      int hits = 0;
      for (const JointVector& q : qs) {
        const bool r = ref.in_collision(q);
        hits += r;
        ASSERT_EQ(c.in_collision(q), r) << family << " size " << size << " " << q.transpose();
      }
      EXPECT_GT(hits, 100) << family;
      for (const Edge& e : edges)
        ASSERT_EQ(c.motion_valid(e.q0, e.q1, e.resolution_rad),
                  ref.motion_valid(e.q0, e.q1, e.resolution_rad))
            << family << " size " << size;
    }
  }
}

// The obstacle BVH (mesh scenes: hundreds of surface boxes) only skips boxes no lane can touch:
// with and without it, every configuration (single double path and float batch) and every edge
// (search and final resolutions, certificates on) gets the same verdict, and the single path
// agrees with distance() <= 0, which loops over every primitive.
TEST(SpheresMotion, ObstacleBvhNeverChangesVerdicts) {
  const RobotModel robot = reference_panda();
  SpheresOptions so;
  so.model = std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres_tight.yaml";
  SpheresOptions flat = so;
  flat.obstacle_bvh = false;
  for (const std::string family : {"kitchen", "table_bars"}) {
    const Scene scene = mbm_scene(family, 1);
    SpheresChecker c(robot, scene, so);
    SpheresChecker ref(robot, scene, flat);
    const auto qs = random_configurations(robot, 1500, 41);
    std::vector<char> raw(qs.size()), raw_ref(qs.size());
    bool* batch = reinterpret_cast<bool*>(raw.data());
    bool* batch_ref = reinterpret_cast<bool*>(raw_ref.data());
    c.in_collision_batch(qs.data(), static_cast<int>(qs.size()), batch);
    ref.in_collision_batch(qs.data(), static_cast<int>(qs.size()), batch_ref);
    int hits = 0;
    for (std::size_t i = 0; i < qs.size(); ++i) {
      const bool hit = c.in_collision(qs[i]);
      hits += hit;
      ASSERT_EQ(hit, ref.in_collision(qs[i])) << family << " " << qs[i].transpose();
      ASSERT_EQ(batch[i], batch_ref[i]) << family << " batch " << qs[i].transpose();
      if (i % 5 == 0) {
        EXPECT_EQ(hit, c.distance(qs[i]).distance_m <= 0.0) << family;
      }
    }
    int invalid = 0;
    for (const Edge& e : random_edges(robot, ref, 600, 43)) {
      for (const double res : {0.04, 0.005}) {
        const bool v = ref.motion_valid(e.q0, e.q1, res);
        invalid += !v;
        ASSERT_EQ(c.motion_valid(e.q0, e.q1, res), v)
            << family << " " << e.q0.transpose() << " -> " << e.q1.transpose() << " @ " << res;
      }
    }
    std::printf(
        "[bvh] %s_0001: %zu configurations (%d in collision), %d of 1200 edge checks "
        "invalid\n",
        family.c_str(), qs.size(), hits, invalid);
    EXPECT_GT(hits, 100) << family;
    EXPECT_LT(hits, 1400) << family;
    EXPECT_GT(invalid, 100) << family;
  }
}

// No edge that FCL on the reference meshes (same samples) finds in collision is valid for the
// covering spheres.
TEST(SpheresMotion, NoFalseFreeEdgesVsFclMeshes) {
  const RobotModel robot = reference_panda();
  SpheresOptions so;
  so.model = std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres.yaml";
  for (const std::string family : {"bookshelf_small", "cage", "table_pick"}) {
    const Scene scene = mbm_scene(family, 1);
    SpheresChecker c(robot, scene, so);
    FclOptions fo;
    fo.use_meshes = true;
    FclChecker fcl(robot, scene, fo);
    int fcl_invalid = 0, false_free = 0;
    for (const Edge& e : random_edges(robot, fcl, 300, 23)) {
      const double res = std::max(e.resolution_rad, 0.005);
      const bool f = fcl.motion_valid(e.q0, e.q1, res);
      const bool s = c.motion_valid(e.q0, e.q1, res);
      fcl_invalid += !f;
      false_free += !f && s;
    }
    std::printf("[motion] %s_0001 vs fcl meshes: 300 edges, fcl invalid %d, false-free %d\n",
                family.c_str(), fcl_invalid, false_free);
    EXPECT_EQ(false_free, 0) << family;
    EXPECT_GT(fcl_invalid, 20) << family;
  }
}

// Interval certificates (fine resolutions) against every sample through the kernel: the same
// verdicts, on near-contact edges too (edges that end just inside an obstacle), and fewer
// kernel evaluations (so the certificates are exercised).
TEST(SpheresMotion, IntervalCertificatesKeepVerdicts) {
  const RobotModel robot = reference_panda();
  SpheresOptions so;
  so.model = std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres.yaml";
  SpheresOptions plain = so;
  plain.interval_certificates = false;
  SpheresOptions capped = so;  // certificates on 8-lane blocks where c runs 16 (AVX-512)
  capped.simd = SpheresOptions::Simd::kAvx2;
  for (const std::string family : {"bookshelf_small", "cage", "table_pick"}) {
    const Scene scene = mbm_scene(family, 1);
    SpheresChecker c(robot, scene, so);
    SpheresChecker c8(robot, scene, capped);
    SpheresChecker p(robot, scene, plain);
    SpheresChecker probe(robot, scene, plain);
    int invalid = 0, near_contact = 0;
    for (Edge e : random_edges(robot, c, 600, 31)) {
      for (const double res : {0.001, 0.002, 0.005}) {  // 0.005: h = 1 (3-sample runs)
        // Bisect the edge towards its first colliding sample (at 0.01 rad): end just past it or
        // just before it (a prefix that grazes it).
        if (!motion_by_samples(probe, e.q0, e.q1, 0.01)) {
          double lo = 0, hi = 1;
          for (int it = 0; it < 20; ++it) {
            const double mid = 0.5 * (lo + hi);
            (motion_by_samples(probe, e.q0, JointVector(e.q0 + (e.q1 - e.q0) * mid), 0.01) ? lo
                                                                                           : hi) =
                mid;
          }
          e.q1 = e.q0 + (e.q1 - e.q0) * (near_contact % 2 == 0 ? hi : lo);
          ++near_contact;
        }
        const bool ref = p.motion_valid(e.q0, e.q1, res);
        invalid += !ref;
        EXPECT_EQ(c.motion_valid(e.q0, e.q1, res), ref)
            << family << " " << e.q0.transpose() << " -> " << e.q1.transpose() << " @ " << res;
        EXPECT_EQ(c8.motion_valid(e.q0, e.q1, res), ref) << family << " 8 lanes @ " << res;
      }
    }
    std::printf(
        "[motion] %s_0001 certificates: %d edge checks invalid (%d near contact), "
        "kernel samples %llu vs %llu without\n",
        family.c_str(), invalid, near_contact, static_cast<unsigned long long>(c.checks()),
        static_cast<unsigned long long>(p.checks()));
    EXPECT_GT(invalid, 50) << family;
    EXPECT_LT(c.checks(), p.checks()) << family << ": certificates never used";
  }
}

TEST(SpheresMotion, BadInputsAndStaticHit) {
  const RobotModel robot = reference_panda();
  SpheresOptions so;
  so.model = std::string(RECEDE_SPHERES_DIR) + "/models/panda_reference_spheres.yaml";
  SpheresChecker c(robot, mbm_scene("cage", 1), so);
  JointVector ready(7);
  ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  EXPECT_THROW(c.motion_valid(ready, ready, 0.0), std::invalid_argument);
  EXPECT_THROW(c.motion_valid(ready, ready, -1.0), std::invalid_argument);
  EXPECT_THROW(c.motion_valid(ready, JointVector::Zero(6), 0.01), std::logic_error);
  EXPECT_TRUE(c.motion_valid(ready, ready, 0.005));
  const std::uint64_t before = c.checks();
  JointVector q1 = ready;
  q1[0] += 0.1;  // 20 segments, 21 samples
  const bool ok = c.motion_valid(ready, q1, 0.005);
  EXPECT_EQ(ok, motion_by_samples(c, ready, q1, 0.005));
  if (ok) {
    EXPECT_GE(c.checks() - before, 21u);  // every sample counted
  }
  // An obstacle around the base: every configuration collides (static_hit in both kernels).
  std::vector<Obstacle> obs(1);
  obs[0].name = "engulf";
  obs[0].shape.type = ShapeType::kSphere;
  obs[0].shape.radius = 0.05;
  SpheresChecker engulfed(robot, Scene(obs), so);
  EXPECT_FALSE(engulfed.motion_valid(ready, q1, 0.005));
}

}  // namespace
}  // namespace recede::collision
