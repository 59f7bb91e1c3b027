// Mesh loading in every format the scene and URDF use (files written here), mesh obstacles with
// scale and pose in the fcl backend, URDF mesh resolution (package://, relative,
// RECEDE_PACKAGE_PATH, the error listing the paths tried), and a fuzz loop over the loader.
#include <cstdlib>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <recede/collision/mesh.hpp>
#include <recede/error.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

#include "fcl_backend.hpp"
#include "mutate.hpp"

namespace recede::collision {
namespace {

namespace fs = std::filesystem;

// A folder per test process: ctest -j runs the tests of this binary in parallel processes, which
// must not rewrite each other's files (in one common folder EveryFormatLoadsTheSameBox races).
fs::path tmp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("recede_mesh_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

// An axis-aligned box of full size [0.2, 0.4, 0.6] centred at the origin (asymmetric, so a
// swapped or rotated axis shows).
const Eigen::Vector3d kSize(0.2, 0.4, 0.6);
std::vector<Eigen::Vector3d> box_vertices() {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i)
    v.emplace_back((i & 1 ? 0.5 : -0.5) * kSize.x(), (i & 2 ? 0.5 : -0.5) * kSize.y(),
                   (i & 4 ? 0.5 : -0.5) * kSize.z());
  return v;
}
const int kFaces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                           {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};

void write_stl_ascii(const fs::path& f) {
  std::ofstream o(f);
  const auto v = box_vertices();
  o << "solid box\n";
  for (const auto& t : kFaces) {
    o << " facet normal 0 0 0\n  outer loop\n";
    for (int i : t) o << "   vertex " << v[i].x() << " " << v[i].y() << " " << v[i].z() << "\n";
    o << "  endloop\n endfacet\n";
  }
  o << "endsolid box\n";
}

void write_stl_binary(const fs::path& f) {
  std::ofstream o(f, std::ios::binary);
  const auto v = box_vertices();
  const std::string header(80, 'b');
  o.write(header.data(), 80);
  const std::uint32_t n = 12;
  o.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : kFaces) {
    float data[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) data[3 + 3 * k + c] = static_cast<float>(v[t[k]][c]);
    o.write(reinterpret_cast<const char*>(data), sizeof data);
    const std::uint16_t attr = 0;
    o.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

void write_obj(const fs::path& f) {
  std::ofstream o(f);
  o << "# box\n";
  for (const auto& p : box_vertices()) o << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  for (const auto& t : kFaces) o << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
}

void write_ply(const fs::path& f, bool binary) {
  std::ofstream o(f, std::ios::binary);
  o << "ply\nformat " << (binary ? "binary_little_endian" : "ascii")
    << " 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : box_vertices()) {
    if (binary) {
      const float d[3] = {float(p.x()), float(p.y()), float(p.z())};
      o.write(reinterpret_cast<const char*>(d), sizeof d);
    } else {
      o << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
  }
  for (const auto& t : kFaces) {
    if (binary) {
      o.put(3);
      o.write(reinterpret_cast<const char*>(t), 3 * sizeof(int));
    } else {
      o << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
    }
  }
}

void write_dae(const fs::path& f) {
  std::ofstream o(f);
  o << R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries><geometry id="box" name="box"><mesh>
    <source id="box-pos"><float_array id="box-pos-array" count="24">)";
  for (const auto& p : box_vertices()) o << p.x() << " " << p.y() << " " << p.z() << " ";
  o << R"(</float_array>
      <technique_common><accessor source="#box-pos-array" count="8" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="box-vtx"><input semantic="POSITION" source="#box-pos"/></vertices>
    <triangles count="12"><input semantic="VERTEX" source="#box-vtx" offset="0"/><p>)";
  for (const auto& t : kFaces) o << t[0] << " " << t[1] << " " << t[2] << " ";
  o << R"(</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="Scene"><node id="n" name="n">
    <instance_geometry url="#box"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
)";
}

struct Format {
  const char* file;
  void (*write)(const fs::path&);
};
const Format kFormats[] = {
    {"box_ascii.stl", write_stl_ascii},
    {"box_binary.stl", write_stl_binary},
    {"box.obj", write_obj},
    {"box_ascii.ply", [](const fs::path& f) { write_ply(f, false); }},
    {"box_binary.ply", [](const fs::path& f) { write_ply(f, true); }},
    {"box.dae", write_dae},
};

TEST(Mesh, EveryFormatLoadsTheSameBox) {
  for (const auto& fmt : kFormats) {
    SCOPED_TRACE(fmt.file);
    fmt.write(tmp(fmt.file));
    const TriangleMesh m = load_mesh(tmp(fmt.file), Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(m.triangles.size(), 12u);
    Eigen::Vector3d lo = m.vertices.front(), hi = lo;
    for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    const Eigen::Vector3d expected = kSize.cwiseProduct(Eigen::Vector3d(1, 2, 3));
    EXPECT_LT((hi - lo - expected).norm(), 1e-6) << (hi - lo).transpose();
    EXPECT_LT((hi + lo).norm(), 1e-6);
  }
}

RobotModel ball_on_x_slider() {
  return RobotModel::from_urdf_string(
      "<robot name='s'><link name='base'/><link name='ball'><collision><geometry>"
      "<sphere radius='0.01'/></geometry></collision></link><joint name='x' type='prismatic'>"
      "<parent link='base'/><child link='ball'/><axis xyz='1 0 0'/>"
      "<limit lower='-3' upper='3' velocity='1' effort='1'/></joint></robot>",
      "<slider>");
}

// A scaled, rotated, shifted mesh obstacle: after scale [2, 1, 1] and 90 degrees about z, the
// box's x extent is its (unscaled) y size, 0.4 m; centred at x = 1 its near face is at 0.8.
TEST(Mesh, ObstacleScaleAndPoseInFcl) {
  const RobotModel robot = ball_on_x_slider();
  for (const auto& fmt : kFormats) {
    SCOPED_TRACE(fmt.file);
    fmt.write(tmp(fmt.file));
    Obstacle o;
    o.name = "m";
    o.shape.type = ShapeType::kMesh;
    o.shape.file = tmp(fmt.file).string();
    o.shape.scale = {2.0, 1.0, 1.0};
    o.X_WO = Pose::from_xyz_rpy({1.0, 0.0, 0.0}, {0, 0, M_PI / 2});
    FclChecker c(robot, Scene({o}), {});
    JointVector q(1);
    q << 0.8 - 0.01 - 2e-3;
    EXPECT_FALSE(c.in_collision(q));
    EXPECT_NEAR(c.distance(q).distance_m, 2e-3, 1e-6);
    q << 0.8 - 0.01 + 2e-3;
    EXPECT_TRUE(c.in_collision(q));
    q << 1.2 + 0.01 + 2e-3;  // the far face
    EXPECT_FALSE(c.in_collision(q));
  }
}

// Meshes as robot geometry are checked with padding by distance; primitives are inflated.
TEST(Mesh, LinkPaddingAppliesToMeshesAndPrimitives) {
  write_obj(tmp("pad.obj"));
  const RobotModel robot = RobotModel::from_urdf_string(
      "<robot name='s'><link name='base'/><link name='m'><collision><geometry><mesh filename='" +
          tmp("pad.obj").string() +
          "'/></geometry></collision></link><joint name='x' type='prismatic'>"
          "<parent link='base'/><child link='m'/><axis xyz='1 0 0'/>"
          "<limit lower='-3' upper='3' velocity='1' effort='1'/></joint></robot>",
      "<mesh slider>");
  Obstacle wall;
  wall.name = "wall";
  wall.shape.type = ShapeType::kBox;
  wall.shape.size = {0.1, 2, 2};
  wall.X_WO.p = {1.0, 0, 0};  // near face at 0.95; mesh face at q + 0.1
  JointVector q(1);
  q << 0.95 - 0.1 - 0.03;  // 3 cm gap
  FclOptions o;
  EXPECT_FALSE(FclChecker(robot, Scene({wall}), o).in_collision(q));
  o.link_padding_m["m"] = 0.02;
  EXPECT_FALSE(FclChecker(robot, Scene({wall}), o).in_collision(q));
  EXPECT_NEAR(FclChecker(robot, Scene({wall}), o).distance(q).distance_m, 0.01, 1e-6);
  o.padding_m = 0.015;  // 0.035 total > 0.03
  EXPECT_TRUE(FclChecker(robot, Scene({wall}), o).in_collision(q));
  o.link_padding_m["nope"] = 0.1;
  EXPECT_THROW(FclChecker(robot, Scene({wall}), o), ConfigError);
}

// URDF mesh paths: package://, relative to the URDF, RECEDE_PACKAGE_PATH; a missing collision
// mesh names the URDF line and every path tried; visual meshes are never read.
TEST(Mesh, UrdfMeshResolution) {
  const fs::path pkg = tmp("pkgroot/my_robot");
  fs::create_directories(pkg / "meshes");
  write_stl_binary(pkg / "meshes/box.stl");
  const fs::path urdf = tmp("pkgroot/my_robot/robot.urdf");
  auto write_urdf = [&](const std::string& collision_uri) {
    std::ofstream o(urdf);
    o << "<robot name='r'>\n<link name='base'/>\n<link name='arm'>\n"
         "  <visual><geometry><mesh filename='package://my_robot/meshes/missing_visual.dae'/>"
         "</geometry></visual>\n"
         "  <collision>\n    <geometry>\n      <mesh filename='"
      << collision_uri
      << "'/>\n    </geometry>\n  </collision>\n</link>\n"
         "<joint name='j' type='revolute'><parent link='base'/><child link='arm'/>"
         "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/></joint>\n"
         "</robot>\n";
  };
  auto load = [&](std::vector<fs::path> roots) {
    RobotLoadOptions o;
    o.urdf = urdf;
    o.package_paths = std::move(roots);
    const fs::path lim = tmp("pkgroot/limits.yaml");
    std::ofstream(lim) << "joints:\n  j: {lower: -1, upper: 1, velocity: 1, acceleration: 1, "
                          "jerk: 1, torque: 1}\n";
    o.limits = lim;
    return RobotModel::load(o);
  };
  const std::string expect_file = (pkg / "meshes/box.stl").lexically_normal().string();
  write_urdf("package://my_robot/meshes/box.stl");
  EXPECT_EQ(load({tmp("pkgroot")}).links()[1].collision.at(0).shape.file, expect_file);
  EXPECT_EQ(load({pkg}).links()[1].collision.at(0).shape.file, expect_file);  // root = package
  write_urdf("meshes/box.stl");  // relative to the URDF
  const RobotModel rel = load({});
  EXPECT_EQ(rel.links()[1].collision.at(0).shape.file, expect_file);
  EXPECT_EQ(FclChecker(rel, Scene(), {}).num_robot_geometries(), 1);  // visual never needed
  write_urdf("package://my_robot/meshes/box.stl");
  ::setenv("RECEDE_PACKAGE_PATH",
           (tmp("elsewhere").string() + ":" + tmp("pkgroot").string()).c_str(), 1);
  EXPECT_EQ(load({}).links()[1].collision.at(0).shape.file, expect_file);
  ::unsetenv("RECEDE_PACKAGE_PATH");
  write_urdf("package://my_robot/meshes/nothere.stl");
  try {
    (void)load({tmp("pkgroot"), tmp("other")});
    ADD_FAILURE() << "missing mesh accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.mark().line, 7) << m;  // the <mesh> line of the collision
    EXPECT_NE(m.find("link 'arm'"), std::string::npos) << m;
    EXPECT_NE(m.find((tmp("pkgroot") / "my_robot/meshes/nothere.stl").string()), std::string::npos)
        << m;
    EXPECT_NE(m.find((tmp("other") / "my_robot/meshes/nothere.stl").string()), std::string::npos)
        << m;
    EXPECT_EQ(m.find("missing_visual"), std::string::npos) << m;
  }
}

TEST(Mesh, ReferencePandaUsesItsObjMeshes) {
  RobotLoadOptions o;
  const fs::path ref = fs::path(RECEDE_DATA_DIR) / "panda_reference";
  o.urdf = ref / "panda.urdf";
  o.srdf = ref / "panda.srdf";
  o.package_paths = {ref};
  o.limits = fs::path(RECEDE_SOURCE_DIR) / "configs/robots/panda/limits.yaml";
  const RobotModel robot = RobotModel::load(o);  // visual meshes (not shipped) are ignored
  int meshes = 0;
  for (const auto& l : robot.links())
    for (const auto& g : l.collision) {
      EXPECT_EQ(g.shape.type, ShapeType::kMesh);
      EXPECT_EQ(fs::path(g.shape.file).extension(), ".obj");
      ++meshes;
    }
  EXPECT_GE(meshes, 10);
  EXPECT_EQ(FclChecker(robot, Scene(), {}).num_robot_geometries(), meshes);
}

TEST(Mesh, CorruptFilesAreConfigErrors) {
  auto expect_error = [](const fs::path& f, const std::string& pattern) {
    try {
      (void)load_mesh(f, Eigen::Vector3d::Ones());
      ADD_FAILURE() << "accepted " << f;
    } catch (const ConfigError& e) {
      EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern))) << e.what();
      EXPECT_NE(std::string(e.what()).find(f.filename().string()), std::string::npos);
    }
  };
  expect_error(tmp("none.stl"), "does not exist");
  std::ofstream(tmp("garbage.stl"), std::ios::binary) << "\x01\x02garbage";
  expect_error(tmp("garbage.stl"), "cannot read mesh|no triangles");
  std::ofstream(tmp("empty.obj")) << "# nothing\n";
  expect_error(tmp("empty.obj"), "cannot read mesh|no triangles");
  std::ofstream(tmp("nan.obj")) << "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  expect_error(tmp("nan.obj"), "non-finite|cannot read");
  write_stl_binary(tmp("trunc.stl"));
  fs::resize_file(tmp("trunc.stl"), 84 + 50 * 3);
  expect_error(tmp("trunc.stl"), "cannot read mesh|no triangles");
  std::ofstream(tmp("far.obj")) << "v 0 0 0\nv 1 0 0\nv 0 2e4 0\nf 1 2 3\n";
  expect_error(tmp("far.obj"), "mesh vertex 2 \\(after scaling\\) lies beyond \\+-10000 m");
  write_obj(tmp("box_scaled.obj"));  // within the bound unscaled, beyond it at scale 1e5
  EXPECT_NO_THROW((void)load_mesh(tmp("box_scaled.obj"), Eigen::Vector3d::Ones()));
  EXPECT_THROW((void)load_mesh(tmp("box_scaled.obj"), Eigen::Vector3d::Constant(1e5)),
               ConfigError);
}

TEST(Mesh, OnlyRegularFilesOfBoundedSizeAreRead) {
  auto message = [](const fs::path& f) -> std::string {
    try {
      (void)load_mesh(f, Eigen::Vector3d::Ones());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "accepted";
  };
  fs::create_directories(tmp("folder.stl"));
  const fs::path fifo = tmp("fifo.obj");
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const fs::path& f : {tmp("folder.stl"), fifo, fs::path("/dev/zero")})
    EXPECT_NE(message(f).find(f.string() + ": mesh is not a regular file"), std::string::npos)
        << message(f);
  write_stl_binary(tmp("huge.stl"));
  fs::resize_file(tmp("huge.stl"), kMaxModelFileBytes + 1);  // sparse
  EXPECT_NE(message(tmp("huge.stl")).find("recede reads at most 67108864"), std::string::npos)
      << message(tmp("huge.stl"));
}

TEST(Mesh, FuzzLoader) {
  std::mt19937_64 rng(424242);
  for (const auto& fmt : {kFormats[1], kFormats[2], kFormats[5], kFormats[3], kFormats[4]}) {
    fmt.write(tmp(fmt.file));
    std::ifstream in(tmp(fmt.file), std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    const std::string seed = s.str();
    const fs::path f = tmp(std::string("fuzz_") + fmt.file);
    int ok = 0, rejected = 0;
    for (int it = 0; it < 200; ++it) {
      std::ofstream(f, std::ios::binary) << test::mutate(seed, rng);
      try {
        const TriangleMesh m = load_mesh(f, Eigen::Vector3d::Ones(), /*reader_timeout_s=*/1.0);
        ok += !m.triangles.empty();
      } catch (const ConfigError&) {
        ++rejected;
      }
    }
    EXPECT_EQ(ok + rejected, 200) << fmt.file;
  }
}

}  // namespace
}  // namespace recede::collision
