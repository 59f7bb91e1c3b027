// The only FCL include of the fcl backend.
#include "fcl_backend.hpp"

#include <algorithm>

#include <fcl/fcl.h>

#include <recede/collision/mesh.hpp>
#include <recede/error.hpp>

namespace recede::collision {

namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

Geometry make_geometry(const Shape& shape, double padding, const std::string& what) {
  switch (shape.type) {
    case ShapeType::kBox:
      return std::make_shared<fcl::Boxd>(shape.size.x() + 2 * padding, shape.size.y() + 2 * padding,
                                         shape.size.z() + 2 * padding);
    case ShapeType::kSphere:
      return std::make_shared<fcl::Sphered>(shape.radius + padding);
    case ShapeType::kCylinder:
      return std::make_shared<fcl::Cylinderd>(shape.radius + padding, shape.length + 2 * padding);
    case ShapeType::kCapsule:
      return std::make_shared<fcl::Capsuled>(shape.radius + padding, shape.length);
    case ShapeType::kMesh: {
      const TriangleMesh mesh = load_mesh(shape.file, shape.scale);
      auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> tris;
      tris.reserve(mesh.triangles.size());
      for (const auto& t : mesh.triangles)
        tris.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                          static_cast<std::size_t>(t[2]));
      bvh->beginModel();
      bvh->addSubModel(mesh.vertices, tris);
      bvh->endModel();
      return bvh;
    }
    case ShapeType::kOctree:
      break;
  }
  throw ConfigError(
      what + ": shape type '" + to_string(shape.type) + "' is not supported by the fcl backend",
      {shape.file, 0, 0});
}

/// Radius of a sphere about the shape's frame origin that contains it [m].
double bounding_radius(const Shape& s, double padding) {
  switch (s.type) {
    case ShapeType::kBox:
      return 0.5 * s.size.norm() + std::sqrt(3.0) * padding;
    case ShapeType::kSphere:
      return s.radius + padding;
    case ShapeType::kCylinder:
      return std::hypot(s.radius + padding, 0.5 * s.length + padding);
    case ShapeType::kCapsule:
      return 0.5 * s.length + s.radius + padding;
    case ShapeType::kMesh: {
      double r = 0;
      for (const auto& v : load_mesh(s.file, s.scale).vertices) r = std::max(r, v.norm());
      return r + padding;
    }
    case ShapeType::kOctree:
      break;
  }
  return std::numeric_limits<double>::infinity();
}

fcl::Transform3d to_fcl(const Pose& X) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = X.R;
  T.translation() = X.p;
  return T;
}

}  // namespace

struct FclChecker::Model {
  RobotModel robot;  // a copy: the checker may outlive the model it was built from
  struct RobotGeom {
    int link;
    Geometry geometry;
    Pose X_LG;
    double radius;
    std::string name;
  };
  struct ObstacleGeom {
    Geometry geometry;
    fcl::Transform3d X_WO;
    Eigen::Vector3d center;
    double radius;
    std::string name;
  };
  std::vector<RobotGeom> robot_geoms;
  std::vector<ObstacleGeom> obstacles;
  std::vector<std::pair<int, int>> self_pairs;  // indices into robot_geoms
  explicit Model(const RobotModel& r) : robot(r) {}
};

struct FclChecker::Scratch {
  std::vector<Pose> X_WL;
  std::vector<fcl::CollisionObjectd> robot_objects;
  std::vector<fcl::CollisionObjectd> obstacle_objects;
  std::vector<Eigen::Vector3d> centers;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::DistanceRequestd distance_request{false, true};
  fcl::DistanceResultd distance_result;

  explicit Scratch(const Model& m) {
    X_WL.resize(static_cast<std::size_t>(m.robot.num_links()));
    robot_objects.reserve(m.robot_geoms.size());
    for (const auto& g : m.robot_geoms) robot_objects.emplace_back(g.geometry);
    obstacle_objects.reserve(m.obstacles.size());
    for (const auto& o : m.obstacles) obstacle_objects.emplace_back(o.geometry, o.X_WO);
    centers.resize(m.robot_geoms.size());
    request.num_max_contacts = 1;
    request.enable_contact = false;
  }
};

FclChecker::FclChecker(const RobotModel& robot, const Scene& scene, const FclOptions& options) {
  auto model = std::make_shared<Model>(robot);
  const RobotModel& r = model->robot;
  for (int l = 0; l < r.num_links(); ++l) {
    for (const auto& g : r.links()[static_cast<std::size_t>(l)].collision) {
      const std::string what =
          "link '" + r.links()[static_cast<std::size_t>(l)].name + "' geometry '" + g.name + "'";
      if (g.shape.type == ShapeType::kMesh && !options.use_meshes)
        throw ConfigError(what + " is a mesh and use_meshes is false",
                          {r.urdf_path().string(), 0, 0});
      if (g.shape.type == ShapeType::kMesh && !std::filesystem::exists(g.shape.file))
        throw ConfigError(
            what + ": mesh '" + g.shape.file +
                "' not found (set robot.package_paths or RECEDE_PACKAGE_PATH)",
            {r.urdf_path().string(), r.links()[static_cast<std::size_t>(l)].urdf_line, 0});
      model->robot_geoms.push_back({l, make_geometry(g.shape, options.padding_m, what), g.X_LG,
                                    bounding_radius(g.shape, options.padding_m), g.name});
    }
  }
  for (const auto& o : scene.obstacles()) {
    Model::ObstacleGeom og{make_geometry(o.shape, 0.0, "obstacle '" + o.name + "'"), to_fcl(o.X_WO),
                           o.X_WO.p, bounding_radius(o.shape, 0.0), o.name};
    model->obstacles.push_back(std::move(og));
  }
  if (options.self_collision) {
    for (std::size_t i = 0; i < model->robot_geoms.size(); ++i)
      for (std::size_t j = i + 1; j < model->robot_geoms.size(); ++j) {
        const int a = model->robot_geoms[i].link, b = model->robot_geoms[j].link;
        if (a != b && !r.collision_allowed(a, b))
          model->self_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
  }
  model_ = std::move(model);
  scratch_ = std::make_unique<Scratch>(*model_);
}

FclChecker::FclChecker(std::shared_ptr<const Model> model)
    : model_(std::move(model)), scratch_(std::make_unique<Scratch>(*model_)) {}

FclChecker::~FclChecker() = default;

std::unique_ptr<CollisionChecker> FclChecker::clone() const {
  return std::unique_ptr<CollisionChecker>(new FclChecker(model_));  // private constructor
}

int FclChecker::num_robot_geometries() const {
  return static_cast<int>(model_->robot_geoms.size());
}
int FclChecker::num_self_pairs() const { return static_cast<int>(model_->self_pairs.size()); }

std::string FclChecker::body_name(int body) const {
  const int nr = static_cast<int>(model_->robot_geoms.size());
  if (body >= 0 && body < nr) {
    const auto& g = model_->robot_geoms[static_cast<std::size_t>(body)];
    return model_->robot.links()[static_cast<std::size_t>(g.link)].name + "/" + g.name;
  }
  if (body >= nr && body < nr + static_cast<int>(model_->obstacles.size()))
    return "obstacle:" + model_->obstacles[static_cast<std::size_t>(body - nr)].name;
  return "?";
}

namespace {
void place(const std::vector<Pose>& X_WL, const auto& g, fcl::CollisionObjectd& obj,
           Eigen::Vector3d& center) {
  const Pose X_WG = X_WL[static_cast<std::size_t>(g.link)] * g.X_LG;
  obj.setTransform(X_WG.R, X_WG.p);
  center = X_WG.p;
}
}  // namespace

bool FclChecker::in_collision(const JointVector& q) {
  count_check();
  const Model& m = *model_;
  Scratch& s = *scratch_;
  m.robot.forward_kinematics(q, s.X_WL);
  for (std::size_t i = 0; i < m.robot_geoms.size(); ++i)
    place(s.X_WL, m.robot_geoms[i], s.robot_objects[i], s.centers[i]);
  for (std::size_t i = 0; i < m.robot_geoms.size(); ++i) {
    const double ri = m.robot_geoms[i].radius;
    for (std::size_t o = 0; o < m.obstacles.size(); ++o) {
      const auto& ob = m.obstacles[o];
      if ((s.centers[i] - ob.center).squaredNorm() > (ri + ob.radius) * (ri + ob.radius)) continue;
      s.result.clear();
      if (fcl::collide(&s.robot_objects[i], &s.obstacle_objects[o], s.request, s.result) > 0)
        return true;
    }
  }
  for (const auto& [a, b] : m.self_pairs) {
    const double r = m.robot_geoms[static_cast<std::size_t>(a)].radius +
                     m.robot_geoms[static_cast<std::size_t>(b)].radius;
    if ((s.centers[static_cast<std::size_t>(a)] - s.centers[static_cast<std::size_t>(b)])
            .squaredNorm() > r * r)
      continue;
    s.result.clear();
    if (fcl::collide(&s.robot_objects[static_cast<std::size_t>(a)],
                     &s.robot_objects[static_cast<std::size_t>(b)], s.request, s.result) > 0)
      return true;
  }
  return false;
}

DistanceResult FclChecker::distance(const JointVector& q) {
  const Model& m = *model_;
  Scratch& s = *scratch_;
  m.robot.forward_kinematics(q, s.X_WL);
  for (std::size_t i = 0; i < m.robot_geoms.size(); ++i)
    place(s.X_WL, m.robot_geoms[i], s.robot_objects[i], s.centers[i]);
  DistanceResult best;
  best.distance_m = std::numeric_limits<double>::infinity();
  const int nr = static_cast<int>(m.robot_geoms.size());
  // Bounding spheres give a lower bound on every pair's distance: skip pairs that cannot beat
  // the best so far (exact result, far fewer narrow-phase calls).
  auto consider = [&](fcl::CollisionObjectd& a, fcl::CollisionObjectd& b, int ia, int ib,
                      double lower_bound) {
    if (lower_bound >= best.distance_m) return;
    s.distance_result.clear();
    double d = fcl::distance(&a, &b, s.distance_request, s.distance_result);
    if (d < 0) d = std::min(d, 0.0);  // BVH pairs may only report "in collision" (-1)
    if (d < best.distance_m) {
      best.distance_m = d;
      best.body_a = ia;
      best.body_b = ib;
    }
  };
  for (int i = 0; i < nr; ++i) {
    const double ri = m.robot_geoms[static_cast<std::size_t>(i)].radius;
    for (std::size_t o = 0; o < m.obstacles.size(); ++o) {
      const auto& ob = m.obstacles[o];
      const double lb =
          (s.centers[static_cast<std::size_t>(i)] - ob.center).norm() - ri - ob.radius;
      consider(s.robot_objects[static_cast<std::size_t>(i)], s.obstacle_objects[o], i,
               nr + static_cast<int>(o), lb);
    }
  }
  for (const auto& [a, b] : m.self_pairs) {
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    const double lb = (s.centers[ua] - s.centers[ub]).norm() - m.robot_geoms[ua].radius -
                      m.robot_geoms[ub].radius;
    consider(s.robot_objects[ua], s.robot_objects[ub], a, b, lb);
  }
  return best;
}

}  // namespace recede::collision
