// Coverage of the spherizer: every mesh vertex and dense random surface samples of every link's
// collision geometry lie inside some sphere of that link (after the YAML round trip), for a
// synthetic robot, a reference mesh, and the shipped Panda models; for the excess-bounded cover
// method also its budget rule and its measured excess on a box.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include <recede/collision/mesh.hpp>
#include <recede/collision/sphere_model.hpp>
#include <recede/collision/spherize.hpp>
#include <recede/error.hpp>
#include <recede/robot_model.hpp>

namespace recede::collision {
namespace {

using Vec = Eigen::Vector3d;

// Random points on the true surface of one collision geometry, in the link frame.
std::vector<Vec> surface_samples(const CollisionGeometry& g, int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec> out;
  const Shape& s = g.shape;
  auto on_sphere = [&](double R) {
    const double z = 2 * u(rng) - 1, t = 2 * M_PI * u(rng), r = std::sqrt(1 - z * z);
    return Vec(R * r * std::cos(t), R * r * std::sin(t), R * z);
  };
  for (int i = 0; i < n; ++i) {
    Vec p;
    switch (s.type) {
      case ShapeType::kBox: {
        p = Vec(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).cwiseProduct(s.size);
        const int axis = static_cast<int>(u(rng) * 3) % 3;
        p[axis] = (u(rng) < 0.5 ? -0.5 : 0.5) * s.size[axis];
        break;
      }
      case ShapeType::kCylinder: {
        const double t = 2 * M_PI * u(rng), w = u(rng);
        if (w < 0.6) {
          p = Vec(s.radius * std::cos(t), s.radius * std::sin(t), (u(rng) - 0.5) * s.length);
        } else {  // caps, including the rim
          const double r = s.radius * std::sqrt(u(rng));
          p = Vec(r * std::cos(t), r * std::sin(t), (w < 0.8 ? -0.5 : 0.5) * s.length);
        }
        if (i % 50 == 0)  // rim points exactly
          p = Vec(s.radius * std::cos(t), s.radius * std::sin(t), 0.5 * s.length);
        break;
      }
      case ShapeType::kSphere:
        p = on_sphere(s.radius);
        break;
      case ShapeType::kCapsule:
        p = on_sphere(s.radius);
        p.z() += (p.z() > 0 ? 0.5 : -0.5) * s.length;
        break;
      default:
        continue;
    }
    out.push_back(g.X_LG * p);
  }
  if (s.type == ShapeType::kMesh) {
    const TriangleMesh m = load_mesh(s.file, s.scale);
    for (const auto& v : m.vertices) out.push_back(g.X_LG * v);
    for (const auto& t : m.triangles)
      for (int k = 0; k < 12; ++k) {
        double a = u(rng), b = u(rng);
        if (a + b > 1) a = 1 - a, b = 1 - b;
        const Vec& A = m.vertices[static_cast<std::size_t>(t[0])];
        const Vec& B = m.vertices[static_cast<std::size_t>(t[1])];
        const Vec& C = m.vertices[static_cast<std::size_t>(t[2])];
        out.push_back(g.X_LG * Vec(A + a * (B - A) + b * (C - A)));
      }
  }
  return out;
}

// Returns the number of samples outside every sphere of their link, and the worst excess.
std::pair<long, double> uncovered(const RobotModel& robot, const SphereModel& model, int n) {
  std::mt19937_64 rng(11);
  long bad = 0;
  double worst = 0.0;
  for (const auto& link : robot.links()) {
    if (link.collision.empty()) continue;
    const LinkSphereSet* set = nullptr;
    for (const auto& s : model.links)
      if (s.link == link.name) set = &s;
    if (set == nullptr) {
      ADD_FAILURE() << "no spheres for " << link.name;
      continue;
    }
    for (const auto& g : link.collision)
      for (const Vec& p : surface_samples(g, n, rng)) {
        double excess = std::numeric_limits<double>::infinity();
        for (const auto& s : set->spheres)
          excess = std::min(excess, (p - s.center_L).norm() - s.radius_m);
        if (excess > 1e-9) {
          if (bad++ < 5)
            ADD_FAILURE() << link.name << ": point " << p.transpose() << " outside by " << excess;
          worst = std::max(worst, excess);
        }
      }
  }
  return {bad, worst};
}

SphereModel round_trip(const SphereModel& m, const std::string& name) {
  const auto file = std::filesystem::temp_directory_path() / name;
  std::ofstream(file) << to_yaml(m, {"test"});
  return load_sphere_model(file);
}

const char* kPrimsUrdf =
    "<robot name='prims'><link name='base'><collision><geometry><box size='0.3 0.2 0.1'/>"
    "</geometry></collision></link>"
    "<link name='arm'><collision><origin xyz='0 0 0.2' rpy='0.3 0 0'/><geometry>"
    "<cylinder radius='0.04' length='0.4'/></geometry></collision>"
    "<collision><origin xyz='0.05 0 0.42'/><geometry><sphere radius='0.06'/></geometry>"
    "</collision></link>"
    "<joint name='j' type='revolute'><parent link='base'/><child link='arm'/><axis xyz='0 0 1'/>"
    "<limit lower='-3' upper='3' velocity='1' effort='1'/></joint></robot>";

TEST(Spherize, PrimitivesAreCovered) {
  const RobotModel robot = RobotModel::from_urdf_string(kPrimsUrdf, "<prims>");
  SpherizeOptions o;
  o.total_spheres = 9;
  const SpherizeResult r = spherize(robot, o);
  ASSERT_EQ(r.model.links.size(), 2u);
  EXPECT_LE(r.model.sphere_count(), 9);
  for (const auto& rep : r.report) {
    EXPECT_GE(rep.spheres, 1);
    EXPECT_GT(rep.max_overapprox_m, 0.0);
    EXPECT_LT(rep.max_overapprox_m, 0.2);
  }
  const SphereModel back = round_trip(r.model, "recede_spherize_prims.yaml");
  EXPECT_EQ(back.sphere_count(), r.model.sphere_count());
  const auto [bad, worst] = uncovered(robot, back, 20000);
  EXPECT_EQ(bad, 0) << "worst excess " << worst << " m";
}

// The cover method: the same coverage checks (every primitive's random surface points, after
// the YAML round trip), the excess reported per link near E, within the budget.
TEST(SpherizeCover, PrimitivesAreCovered) {
  const RobotModel robot = RobotModel::from_urdf_string(kPrimsUrdf, "<prims>");
  SpherizeOptions o;
  o.method = SpherizeMethod::kCover;
  o.total_spheres = 400;
  o.max_excess_m = 0.01;
  const SpherizeResult r = spherize(robot, o);
  ASSERT_EQ(r.model.links.size(), 2u);
  EXPECT_LE(r.model.sphere_count(), 400);
  for (const auto& rep : r.report) {
    EXPECT_GE(rep.spheres, 1);
    EXPECT_DOUBLE_EQ(rep.target_excess_m, 0.01) << rep.link;  // the budget did not force E up
    EXPECT_GT(rep.max_overapprox_m, 0.0);
    EXPECT_LE(rep.max_overapprox_m, o.max_excess_m + o.element_size_m) << rep.link;
  }
  const SphereModel back = round_trip(r.model, "recede_spherize_cover_prims.yaml");
  EXPECT_EQ(back.sphere_count(), r.model.sphere_count());
  const auto [bad, worst] = uncovered(robot, back, 20000);
  EXPECT_EQ(bad, 0) << "worst excess " << worst << " m";
}

// A budget smaller than the cover at E needs: E is raised until it fits; coverage still holds.
TEST(SpherizeCover, BudgetRaisesExcess) {
  const RobotModel robot = RobotModel::from_urdf_string(kPrimsUrdf, "<prims>");
  SpherizeOptions o;
  o.method = SpherizeMethod::kCover;
  o.total_spheres = 12;
  o.max_excess_m = 0.04;
  o.element_size_m = 0.02;
  const SpherizeResult r = spherize(robot, o);
  EXPECT_LE(r.model.sphere_count(), 12);
  for (const auto& rep : r.report) EXPECT_GT(rep.target_excess_m, 0.04) << rep.link;
  const auto [bad, worst] =
      uncovered(robot, round_trip(r.model, "recede_spherize_cover6.yaml"), 4000);
  EXPECT_EQ(bad, 0) << "worst excess " << worst << " m";
}

// Exact excess on a box: every point of the sphere union's boundary (sampled) is within E (+ the
// 1e-6 rounding) of the solid box, measured with the exact point-box distance; the report's
// estimate (nearest surface sample) stays within E + one element.
TEST(SpherizeCover, BoxExcessWithinBound) {
  const Vec h(0.12, 0.05, 0.035);
  const RobotModel robot = RobotModel::from_urdf_string(
      "<robot name='box'><link name='w'/><link name='b'><collision><geometry>"
      "<box size='0.24 0.1 0.07'/></geometry></collision></link><joint name='j' type='revolute'>"
      "<parent link='w'/><child link='b'/><axis xyz='0 0 1'/>"
      "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>",
      "<box>");
  for (const double E : {0.01, 0.006}) {
    SpherizeOptions o;
    o.method = SpherizeMethod::kCover;
    o.total_spheres = 5000;  // sharp edges are costly: ~one sphere per element along them
    o.max_excess_m = E;
    const SpherizeResult r = spherize(robot, o);
    ASSERT_EQ(r.report.size(), 1u);
    EXPECT_DOUBLE_EQ(r.report[0].target_excess_m, E);
    EXPECT_LE(r.report[0].max_overapprox_m, E + o.element_size_m);
    const SphereModel m = round_trip(r.model, "recede_spherize_cover_box.yaml");
    const auto& S = m.links.at(0).spheres;
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    double worst = 0.0;
    for (const auto& s : S)
      for (int k = 0; k < 2000; ++k) {
        const Vec x = s.center_L + s.radius_m * Vec(n(rng), n(rng), n(rng)).normalized();
        bool inside_other = false;
        for (const auto& o2 : S)
          inside_other = inside_other || (&o2 != &s && (x - o2.center_L).norm() < o2.radius_m);
        if (inside_other) continue;
        worst = std::max(worst, (x.cwiseAbs() - h).cwiseMax(0.0).norm());
      }
    EXPECT_LE(worst, E + 1e-5) << "E " << E << ", " << S.size() << " spheres";
    EXPECT_GT(worst, 0.5 * E) << "E " << E;  // the bound is used, not a degenerate fit
    const auto [bad, w] = uncovered(robot, m, 20000);
    EXPECT_EQ(bad, 0) << "worst excess " << w << " m";
  }
}

TEST(Spherize, ReferenceMeshLinkIsCovered) {
  const std::string mesh =
      std::string(RECEDE_DATA_DIR) + "/panda_reference/meshes/collision/link7.obj";
  const RobotModel robot = RobotModel::from_urdf_string(
      "<robot name='m'><link name='b'/><joint name='j' type='revolute'><parent link='b'/>"
      "<child link='l7'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/>"
      "</joint><link name='l7'><collision><origin xyz='0.01 0 0' rpy='0 0.2 0'/><geometry>"
      "<mesh filename='" +
          mesh + "'/></geometry></collision></link></robot>",
      "<mesh>");
  SpherizeOptions o;
  o.total_spheres = 4;
  const SpherizeResult r = spherize(robot, o);
  ASSERT_EQ(r.model.links.size(), 1u);
  const auto [bad, worst] = uncovered(robot, round_trip(r.model, "recede_spherize_l7.yaml"), 0);
  EXPECT_EQ(bad, 0) << "worst excess " << worst << " m";
}

TEST(Spherize, BudgetSmallerThanLinksIsAnError) {
  const RobotModel robot = RobotModel::from_urdf_string(
      "<robot name='two'><link name='a'><collision><geometry><sphere radius='0.1'/></geometry>"
      "</collision></link><link name='b'><collision><geometry><sphere radius='0.1'/></geometry>"
      "</collision></link><joint name='f' type='revolute'><parent link='a'/><child link='b'/>"
      "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>",
      "<two>");
  SpherizeOptions o;
  o.total_spheres = 1;
  EXPECT_THROW(spherize(robot, o), ConfigError);
}

// Bad options and a robot without geometry are ConfigErrors naming the problem, not crashes.
std::string spherize_error(const RobotModel& robot, const SpherizeOptions& o) {
  try {
    (void)spherize(robot, o);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Spherize, OptionsOutOfRangeAreErrors) {
  const RobotModel robot = RobotModel::from_urdf_string(kPrimsUrdf, "<prims>");
  struct Case {
    SpherizeOptions o;
    std::string expect;
  };
  std::vector<Case> cases(7);
  cases[0].o.element_size_m = -1.0;
  cases[0].expect = "element_size_m must be positive";
  cases[1].o.element_size_m = std::nan("");
  cases[1].expect = "element_size_m must be positive";
  cases[2].o.total_spheres = 0;
  cases[2].expect = "total_spheres must be >= 1";
  cases[3].o.max_excess_m = 0.0;
  cases[3].expect = "max_excess_m must be positive";
  cases[4].o.grid_m = -0.01;
  cases[4].expect = "grid_m must be positive";
  cases[5].o.chord_tolerance_m = std::numeric_limits<double>::infinity();
  cases[5].expect = "chord_tolerance_m must be positive";
  // Elements finer than the link allows: refused before memory runs out.
  cases[6].o.element_size_m = 1e-6;
  cases[6].o.max_elements_per_link = 1000;
  cases[6].expect = "link 'base' has more than 1000 surface elements at element size";
  for (const Case& c : cases)
    EXPECT_NE(spherize_error(robot, c.o).find(c.expect), std::string::npos)
        << c.expect << " -> " << spherize_error(robot, c.o);
}

TEST(Spherize, RobotWithoutCollisionGeometryIsAnError) {
  const RobotModel robot = RobotModel::from_urdf_string(
      "<robot name='bare'><link name='a'/><link name='b'/><joint name='j' type='revolute'>"
      "<parent link='a'/><child link='b'/><limit lower='-1' upper='1' velocity='1' effort='1'/>"
      "</joint></robot>",
      "<bare>");
  for (const SpherizeMethod m : {SpherizeMethod::kKCentre, SpherizeMethod::kCover}) {
    SpherizeOptions o;
    o.method = m;
    EXPECT_NE(spherize_error(robot, o).find("robot 'bare' has no collision geometry to spherize"),
              std::string::npos);
  }
}

// The shipped models cover their robots (every vertex, 12 random points per mesh triangle,
// 4000 random points per primitive).
TEST(Spherize, ShippedProjectPandaModelCovers) {
  RobotLoadOptions lo;
  lo.urdf = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/panda.urdf";
  lo.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  const RobotModel robot = RobotModel::load(lo);
  const SphereModel m =
      load_sphere_model(std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/spheres.yaml");
  check_sphere_model(m, robot);
  const auto [bad, worst] = uncovered(robot, m, 4000);
  EXPECT_EQ(bad, 0) << "worst excess " << worst << " m";
}

TEST(Spherize, ShippedReferencePandaModelCovers) {
  RobotLoadOptions lo;
  lo.urdf = std::string(RECEDE_DATA_DIR) + "/panda_reference/panda.urdf";
  lo.limits = std::string(RECEDE_SOURCE_DIR) + "/configs/robots/panda/limits.yaml";
  lo.package_paths = {std::string(RECEDE_DATA_DIR) + "/panda_reference"};
  const RobotModel robot = RobotModel::load(lo);
  for (const char* file : {"panda_reference_spheres.yaml", "panda_reference_spheres_tight.yaml"}) {
    const SphereModel m = load_sphere_model(std::string(RECEDE_SPHERES_DIR) + "/models/" + file);
    check_sphere_model(m, robot);
    const auto [bad, worst] = uncovered(robot, m, 0);
    EXPECT_EQ(bad, 0) << file << ": worst excess " << worst << " m";
  }
}

}  // namespace
}  // namespace recede::collision
