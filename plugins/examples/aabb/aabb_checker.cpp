// collision: aabb — axis-aligned bounding boxes (an example out-of-tree plugin).
//
// Each collision geometry of the robot is replaced, after forward kinematics, by the world-frame
// AABB of its local bounding box; each obstacle by its world-frame AABB. Two AABBs that overlap
// (after `padding_m`) are a collision. Because every AABB contains its geometry, the checker
// OVER-APPROXIMATES: it never reports "free" when the real geometry could touch, but it reports
// many configurations as colliding that are free (rotated links fill their boxes poorly).
// distance() is the smallest AABB-to-AABB distance: a lower bound of the true distance; when
// boxes overlap it is minus the smallest overlap depth. Meshes: Wavefront OBJ only (vertices).
// Threading: queries use per-object scratch space: one object per thread, clone() for another.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include <recede/collision.hpp>
#include <recede/context.hpp>
#include <recede/error.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>

namespace {

using Eigen::Vector3d;
using recede::Pose;
using recede::Shape;
using recede::ShapeType;

struct Box {  // an AABB: centre and half extents [m]
  Vector3d c = Vector3d::Zero();
  Vector3d e = Vector3d::Zero();
};

/// Bounding box of a shape in its own frame. Meshes: the extent of the OBJ vertices (scaled).
Box local_box(const Shape& s) {
  switch (s.type) {
    case ShapeType::kBox:
      return {Vector3d::Zero(), s.size / 2};
    case ShapeType::kSphere:
      return {Vector3d::Zero(), Vector3d::Constant(s.radius)};
    case ShapeType::kCylinder:
      return {Vector3d::Zero(), Vector3d(s.radius, s.radius, s.length / 2)};
    case ShapeType::kCapsule:
      return {Vector3d::Zero(), Vector3d(s.radius, s.radius, s.length / 2 + s.radius)};
    case ShapeType::kMesh: {
      std::ifstream in(s.file);
      if (!in) throw recede::ConfigError("aabb: cannot read mesh '" + s.file + "'", {s.file, 0, 0});
      Vector3d lo = Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
      std::string line;
      int count = 0;
      while (std::getline(in, line)) {
        if (line.size() < 2 || line[0] != 'v' || line[1] != ' ') continue;
        std::istringstream ls(line.substr(2));
        Vector3d v;
        ls >> v.x() >> v.y() >> v.z();
        v = v.cwiseProduct(s.scale);
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
        ++count;
      }
      if (count == 0)
        throw recede::ConfigError(
            "aabb: no vertices in mesh '" + s.file + "' (only Wavefront OBJ is supported)",
            {s.file, 0, 0});
      return {(lo + hi) / 2, (hi - lo) / 2};
    }
    case ShapeType::kOctree:
      break;
  }
  throw recede::ConfigError(
      std::string("aabb: unsupported shape type '") + recede::to_string(s.type) + "'", {});
}

/// The world AABB of a local box under X_WG (contains the rotated box).
Box world_box(const Box& b, const Pose& X_WG, double pad) {
  return {X_WG * b.c, X_WG.R.cwiseAbs() * b.e + Vector3d::Constant(pad)};
}

/// Signed gap between two AABBs: > 0 separation distance, <= 0 minus the smallest overlap.
double gap(const Box& a, const Box& b) {
  const Vector3d d = (a.c - b.c).cwiseAbs() - (a.e + b.e);
  if ((d.array() > 0).any()) return d.cwiseMax(0.0).norm();
  return d.maxCoeff();  // all <= 0: the least negative is the smallest overlap
}

struct Model {
  const recede::RobotModel* robot = nullptr;
  struct Geometry {
    int link;
    Pose X_LG;
    Box local;
    std::string name;
  };
  std::vector<Geometry> geometries;
  std::vector<std::pair<int, int>> self_pairs;  // geometry indices on non-allowed link pairs
  std::vector<Box> obstacles;
  std::vector<std::string> obstacle_names;
  double padding_m = 0.0;
};

class AabbChecker final : public recede::CollisionChecker {
 public:
  explicit AabbChecker(std::shared_ptr<const Model> m)
      : m_(std::move(m)),
        X_WL_(static_cast<std::size_t>(m_->robot->num_links())),
        boxes_(m_->geometries.size()) {}

  std::unique_ptr<recede::CollisionChecker> clone() const override {
    return std::make_unique<AabbChecker>(m_);
  }

  std::string body_name(int body) const override {
    const int ng = static_cast<int>(m_->geometries.size());
    if (body >= 0 && body < ng) return m_->geometries[body].name;
    if (body >= ng && body < ng + static_cast<int>(m_->obstacles.size()))
      return "obstacle:" + m_->obstacle_names[body - ng];
    return "?";
  }

 private:
  // The queries: the base class's in_collision / distance / motion_valid call these and count
  // the checks.
  bool do_in_collision(const recede::JointVector& q) override {
    update(q);
    for (const Box& g : boxes_)
      for (const Box& o : m_->obstacles)
        if (gap(g, o) <= 0) return true;
    for (const auto& [a, b] : m_->self_pairs)
      if (gap(boxes_[a], boxes_[b]) <= 0) return true;
    return false;
  }

  recede::DistanceResult do_distance(const recede::JointVector& q) override {
    update(q);
    recede::DistanceResult r;
    r.distance_m = std::numeric_limits<double>::infinity();
    const int ng = static_cast<int>(boxes_.size());
    for (int g = 0; g < ng; ++g)
      for (int o = 0; o < static_cast<int>(m_->obstacles.size()); ++o)
        if (const double d = gap(boxes_[g], m_->obstacles[o]); d < r.distance_m) r = {d, g, ng + o};
    for (const auto& [a, b] : m_->self_pairs)
      if (const double d = gap(boxes_[a], boxes_[b]); d < r.distance_m) r = {d, a, b};
    return r;
  }

  void update(const recede::JointVector& q) {
    m_->robot->forward_kinematics(q, X_WL_);
    for (std::size_t i = 0; i < boxes_.size(); ++i) {
      const auto& g = m_->geometries[i];
      boxes_[i] =
          world_box(g.local, X_WL_[static_cast<std::size_t>(g.link)] * g.X_LG, m_->padding_m);
    }
  }
  std::shared_ptr<const Model> m_;
  std::vector<Pose> X_WL_;  // scratch
  std::vector<Box> boxes_;  // scratch
};

struct AabbOptions {
  double padding_m = 0.0;      ///< inflates every robot box [m]
  bool self_collision = true;  ///< check the boxes of non-allowed link pairs
};

recede::ParamBinding<AabbOptions> binding() {
  return recede::ParamBinding<AabbOptions>()
      .real("padding_m", &AabbOptions::padding_m, "m", 0.0, 0.5,
            "inflate every robot box by this margin")
      .boolean("self_collision", &AabbOptions::self_collision,
               "check robot self-collision (boxes of non-allowed link pairs)");
}

recede::ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const recede::Params& p, recede::Context& context) {
  const AabbOptions o = binding().bind(p);
  auto m = std::make_shared<Model>();
  const recede::RobotModel& robot = context.robot();
  m->robot = &robot;  // the Context (and its robot) outlives the plugin
  m->padding_m = o.padding_m;
  for (int l = 0; l < robot.num_links(); ++l)
    for (const auto& g : robot.links()[static_cast<std::size_t>(l)].collision)
      m->geometries.push_back({l, g.X_LG, local_box(g.shape),
                               robot.links()[static_cast<std::size_t>(l)].name + "/" + g.name});
  if (o.self_collision) {
    const int n = static_cast<int>(m->geometries.size());
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) {
        const int la = m->geometries[a].link, lb = m->geometries[b].link;
        if (la != lb && !robot.collision_allowed(std::min(la, lb), std::max(la, lb)))
          m->self_pairs.emplace_back(a, b);
      }
  }
  for (const auto& o : context.scene().obstacles()) {
    m->obstacles.push_back(world_box(local_box(o.shape), o.X_WO, 0.0));
    m->obstacle_names.push_back(o.name);
  }
  return std::make_unique<AabbChecker>(std::move(m));
}

}  // namespace

RECEDE_PLUGIN(aabb,
              (recede::PluginInfo{
                  .kind = recede::Kind::kCollision,
                  .name = "aabb",
                  .version = "1.0.0",
                  .description = "axis-aligned boxes around every link and obstacle (conservative)",
                  .properties = recede::Property::kSelfCollision | recede::Property::kConservative,
                  .features = recede::features_of<AabbChecker>(),
                  .schema = &schema,
                  .create = &create}))
