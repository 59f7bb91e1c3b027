// The only FCL include of the fcl backend.
#include "fcl_backend.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fcl/fcl.h>

#include <recede/collision/mesh.hpp>
#include <recede/error.hpp>
#include <recede/octomap/octree_io.hpp>

#include "convex.hpp"

namespace recede::collision {

namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

/// An FCL geometry with a bounding sphere (centre in the shape frame, radius incl. padding) and
/// the part of the padding not built into the geometry (meshes: checked by distance).
struct Built {
  Geometry geometry;
  std::optional<convex::Convex> convex;  ///< primitives: the same shape for the GJK narrow phase
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;  ///< < 0: the shape is empty (an octree without occupied cells)
  double margin = 0.0;
};

Built make_geometry(const Shape& shape, double padding, double occupancy_threshold,
                    const std::string& what) {
  Built b;
  switch (shape.type) {
    case ShapeType::kBox:
      b.geometry = std::make_shared<fcl::Boxd>(
          shape.size.x() + 2 * padding, shape.size.y() + 2 * padding, shape.size.z() + 2 * padding);
      b.radius = 0.5 * shape.size.norm() + std::sqrt(3.0) * padding;
      b.convex = convex::Convex::box(shape.size + Eigen::Vector3d::Constant(2 * padding));
      return b;
    case ShapeType::kSphere:
      b.geometry = std::make_shared<fcl::Sphered>(shape.radius + padding);
      b.radius = shape.radius + padding;
      b.convex = convex::Convex::sphere(shape.radius + padding);
      return b;
    case ShapeType::kCylinder:
      b.geometry =
          std::make_shared<fcl::Cylinderd>(shape.radius + padding, shape.length + 2 * padding);
      b.radius = std::hypot(shape.radius + padding, 0.5 * shape.length + padding);
      b.convex = convex::Convex::cylinder(shape.radius + padding, shape.length + 2 * padding);
      return b;
    case ShapeType::kCapsule:
      b.geometry = std::make_shared<fcl::Capsuled>(shape.radius + padding, shape.length);
      b.radius = 0.5 * shape.length + shape.radius + padding;
      b.convex = convex::Convex::capsule(shape.radius + padding, shape.length);
      return b;
    case ShapeType::kMesh: {
      const TriangleMesh mesh = load_mesh(shape.file, shape.scale);
      auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Vector3d> v(mesh.vertices.begin(), mesh.vertices.end());
      std::vector<fcl::Triangle> t;
      t.reserve(mesh.triangles.size());
      for (const auto& tri : mesh.triangles) t.emplace_back(tri[0], tri[1], tri[2]);
      bvh->beginModel();
      bvh->addSubModel(v, t);
      bvh->endModel();
      Eigen::Vector3d lo = v.front(), hi = v.front();
      for (const auto& p : v) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      b.center = 0.5 * (lo + hi);
      for (const auto& p : v) b.radius = std::max(b.radius, (p - b.center).norm());
      b.radius += padding;
      b.margin = padding;
      b.geometry = bvh;
      return b;
    }
    case ShapeType::kOctree: {
      if (padding > 0)
        throw ConfigError(what + ": octrees cannot be robot geometry", {shape.file, 0, 0});
      std::shared_ptr<const octomap::OcTree> tree = load_octree(shape.file);
      auto oc = std::make_shared<fcl::OcTreed>(tree);
      // FCL prunes an inner node as free when its log-odds <= the free threshold, and counts a
      // leaf as occupied when >= the occupancy threshold; keep free strictly below occupied.
      oc->setOccupancyThres(occupancy_threshold);
      oc->setFreeThres(std::min(occupancy_threshold, 0.5) - 1e-6);
      const auto leaves = occupied_leaves(*tree, occupancy_threshold);
      if (leaves.empty()) {
        b.radius = -1.0;
      } else {
        Eigen::Vector3d lo = leaves.front().center, hi = lo;
        for (const auto& l : leaves) {
          lo = lo.cwiseMin(l.center - Eigen::Vector3d::Constant(0.5 * l.size_m));
          hi = hi.cwiseMax(l.center + Eigen::Vector3d::Constant(0.5 * l.size_m));
        }
        b.center = 0.5 * (lo + hi);
        b.radius = 0.5 * (hi - lo).norm();
      }
      b.geometry = oc;
      return b;
    }
  }
  throw ConfigError(
      what + ": shape type '" + to_string(shape.type) + "' is not supported by the fcl backend",
      {shape.file, 0, 0});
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
    Eigen::Vector3d center_G;  // bounding-sphere centre in the geometry frame
    double radius;             // bounding-sphere radius incl. padding
    double margin;             // padding not built into the geometry (meshes)
    std::string name;
    std::optional<convex::Convex> convex;  // primitives with the GJK narrow phase
  };
  struct ObstacleGeom {
    Geometry geometry;
    fcl::Transform3d X_WO;
    Eigen::Vector3d center;  // bounding-sphere centre, world frame
    double radius;           // < 0: nothing to hit
    std::string name;
    std::optional<convex::Convex> convex;  // primitives with the GJK narrow phase
    Pose X_WO_pose;
    Eigen::Vector3d center_O;  // bounding-sphere centre, obstacle frame
  };
  std::vector<RobotGeom> robot_geoms;
  std::vector<ObstacleGeom> obstacles;
  std::vector<std::pair<int, int>> self_pairs;  // indices into self_geoms()
  // Unpadded copies for self-collision when padding applies to obstacles only (empty otherwise).
  std::vector<RobotGeom> unpadded_geoms;
  const std::vector<RobotGeom>& self_geoms() const {
    return unpadded_geoms.empty() ? robot_geoms : unpadded_geoms;
  }
  JointVector joint_reach;  // r_i, see joint_reach_m()
  double max_step_m = 0.0;
  explicit Model(const RobotModel& r) : robot(r) {}
};

struct FclChecker::Scratch {
  std::vector<Pose> X_WL;
  std::vector<Pose> X_WG;       // robot geometries' poses (GJK pairs)
  std::vector<Pose> X_WG_self;  // unpadded self-collision copies' poses
  std::vector<fcl::CollisionObjectd> robot_objects;
  std::vector<fcl::CollisionObjectd> obstacle_objects;
  std::vector<Pose> X_WO;                         // obstacles' current poses (moving obstacles)
  std::vector<Eigen::Vector3d> obstacle_centers;  // their bounding-sphere centres, world frame
  std::vector<Eigen::Vector3d> centers;
  std::vector<fcl::CollisionObjectd> self_objects;  // only with separate unpadded geometry
  std::vector<Eigen::Vector3d> self_centers;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::DistanceRequestd distance_request{false, true};
  fcl::DistanceResultd distance_result;

  explicit Scratch(const Model& m) {
    X_WL.resize(static_cast<std::size_t>(m.robot.num_links()));
    robot_objects.reserve(m.robot_geoms.size());
    for (const auto& g : m.robot_geoms) robot_objects.emplace_back(g.geometry);
    obstacle_objects.reserve(m.obstacles.size());
    for (const auto& o : m.obstacles) {
      obstacle_objects.emplace_back(o.geometry, o.X_WO);
      X_WO.push_back(o.X_WO_pose);
      obstacle_centers.push_back(o.center);
    }
    centers.resize(m.robot_geoms.size());
    X_WG.resize(m.robot_geoms.size());
    X_WG_self.resize(m.unpadded_geoms.size());
    self_objects.reserve(m.unpadded_geoms.size());
    for (const auto& g : m.unpadded_geoms) self_objects.emplace_back(g.geometry);
    self_centers.resize(m.unpadded_geoms.size());
    request.num_max_contacts = 1;
    request.enable_contact = false;
  }
};

FclChecker::FclChecker(const RobotModel& robot, const Scene& scene, const FclOptions& options) {
  if (!(options.occupancy_threshold >= 0.5 && options.occupancy_threshold < 1.0))
    throw ConfigError("fcl: occupancy_threshold must be in [0.5, 1)", {});
  if (!(options.padding_m >= 0) || !std::isfinite(options.padding_m))
    throw ConfigError("fcl: padding_m must be >= 0", {});
  if (!(options.max_step_m >= 0) || !std::isfinite(options.max_step_m))
    throw ConfigError("fcl: max_step_m must be >= 0", {});
  auto model = std::make_shared<Model>(robot);
  const RobotModel& r = model->robot;
  model->max_step_m = options.max_step_m;
  const bool gjk = options.narrow_phase == FclOptions::NarrowPhase::kGjk;
  for (const auto& [name, pad] : options.link_padding_m) {
    if (r.link_index(name) < 0)
      throw ConfigError("fcl: link_padding_m names link '" + name + "', which the robot lacks",
                        {r.urdf_path().string(), 0, 0});
    if (!(pad >= 0) || !std::isfinite(pad))
      throw ConfigError("fcl: link_padding_m['" + name + "'] must be >= 0", {});
  }
  for (int l = 0; l < r.num_links(); ++l) {
    const Link& link = r.links()[static_cast<std::size_t>(l)];
    double pad = options.padding_m;
    if (auto it = options.link_padding_m.find(link.name); it != options.link_padding_m.end())
      pad += it->second;
    for (const auto& g : link.collision) {
      const std::string what = "link '" + link.name + "' geometry '" + g.name + "'";
      if (g.shape.type == ShapeType::kMesh && !options.use_meshes)
        throw ConfigError(what + " is a mesh and use_meshes is false",
                          {r.urdf_path().string(), link.urdf_line, 0});
      if (g.shape.type == ShapeType::kMesh && !std::filesystem::exists(g.shape.file))
        throw ConfigError(what + ": mesh '" + g.shape.file +
                              "' not found (set robot.package_paths or RECEDE_PACKAGE_PATH)",
                          {r.urdf_path().string(), link.urdf_line, 0});
      Built b = make_geometry(g.shape, pad, options.occupancy_threshold, what);
      model->robot_geoms.push_back({l, std::move(b.geometry), g.X_LG, b.center, b.radius, b.margin,
                                    g.name, gjk ? b.convex : std::nullopt});
      if (!options.self_padding && options.self_collision) {
        Built u = make_geometry(g.shape, 0.0, options.occupancy_threshold, what);
        model->unpadded_geoms.push_back({l, std::move(u.geometry), g.X_LG, u.center, u.radius,
                                         u.margin, g.name, gjk ? u.convex : std::nullopt});
      }
    }
  }
  bool padded = false;
  for (const auto& g : model->robot_geoms) padded = padded || g.margin > 0;
  if (options.padding_m > 0) padded = true;
  for (const auto& [name, pad] : options.link_padding_m) padded = padded || pad > 0;
  if (!padded) model->unpadded_geoms.clear();
  for (const auto& o : scene.obstacles()) {
    Built b = make_geometry(o.shape, 0.0, options.occupancy_threshold, "obstacle '" + o.name + "'");
    model->obstacles.push_back({std::move(b.geometry), to_fcl(o.X_WO), o.X_WO * b.center, b.radius,
                                o.name, gjk ? b.convex : std::nullopt, o.X_WO, b.center});
  }
  if (options.self_collision) {
    const auto& sg = model->self_geoms();
    for (std::size_t i = 0; i < sg.size(); ++i)
      for (std::size_t j = i + 1; j < sg.size(); ++j) {
        const int a = sg[i].link, b = sg[j].link;
        if (a != b && !r.collision_allowed(a, b))
          model->self_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
  }
  // Conservative-advancement reach: for joint i, every point of a geometry on a link below it is
  // at most (sum of joint-origin offsets on the chain + prismatic travel + the geometry's
  // bounding sphere) from the joint origin, which lies on the joint axis.
  model->joint_reach = JointVector::Zero(r.dof());
  for (int l = 0; l < r.num_links(); ++l) {
    const Link& lj = r.links()[static_cast<std::size_t>(l)];
    if (lj.dof_index < 0) continue;
    if (lj.joint_type == JointType::kPrismatic) {
      model->joint_reach[lj.dof_index] = 1.0;
      continue;
    }
    double reach = 0.0;
    for (const auto& g : model->robot_geoms) {
      double chain = 0.0;
      int k = g.link;
      while (k >= 0 && k != l) {
        const Link& lk = r.links()[static_cast<std::size_t>(k)];
        chain += lk.X_PJ.p.norm();
        if (lk.joint_type == JointType::kPrismatic && lk.dof_index >= 0)
          chain += std::max(std::abs(r.limits().lower()[lk.dof_index]),
                            std::abs(r.limits().upper()[lk.dof_index]));
        k = lk.parent;
      }
      if (k != l) continue;  // not below joint l
      reach = std::max(reach, chain + (g.X_LG * g.center_G).norm() + g.radius);
    }
    model->joint_reach[lj.dof_index] = reach;
  }
  model_ = std::move(model);
  scratch_ = std::make_unique<Scratch>(*model_);
}

FclChecker::FclChecker(std::shared_ptr<const Model> model)
    : model_(std::move(model)), scratch_(std::make_unique<Scratch>(*model_)) {}

FclChecker::~FclChecker() = default;

std::unique_ptr<CollisionChecker> FclChecker::clone() const {
  std::unique_ptr<FclChecker> c(new FclChecker(model_));  // private constructor
  c->set_obstacle_poses(scratch_->X_WO);                  // a clone sees the current poses
  return c;
}

void FclChecker::set_obstacle_poses(const std::vector<Pose>& X_WO) {
  const Model& m = *model_;
  Scratch& s = *scratch_;
  if (X_WO.size() != m.obstacles.size())
    throw PluginError("fcl: set_obstacle_poses got " + std::to_string(X_WO.size()) + " poses for " +
                      std::to_string(m.obstacles.size()) + " obstacles");
  for (std::size_t o = 0; o < X_WO.size(); ++o) {
    s.X_WO[o] = X_WO[o];
    s.obstacle_objects[o].setTransform(X_WO[o].R, X_WO[o].p);
    s.obstacle_centers[o] = X_WO[o] * m.obstacles[o].center_O;
  }
}

int FclChecker::num_robot_geometries() const {
  return static_cast<int>(model_->robot_geoms.size());
}
int FclChecker::num_self_pairs() const { return static_cast<int>(model_->self_pairs.size()); }
const JointVector& FclChecker::joint_reach_m() const { return model_->joint_reach; }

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
           Eigen::Vector3d& center, Pose& X_WG) {
  X_WG = X_WL[static_cast<std::size_t>(g.link)] * g.X_LG;
  obj.setTransform(X_WG.R, X_WG.p);  // cheap; used when the other body is a mesh/octree
  center = X_WG * g.center_G;
}

convex::Placed placed(const convex::Convex& c, const Pose& X) { return {&c, X.R, X.p}; }

// Collision of one pair, with `margin` of padding that is not in the geometry.
template <class S>
bool pair_collides(S& s, fcl::CollisionObjectd& a, fcl::CollisionObjectd& b, double margin) {
  s.result.clear();
  if (fcl::collide(&a, &b, s.request, s.result) > 0) return true;
  if (margin <= 0) return false;
  s.distance_result.clear();
  return fcl::distance(&a, &b, s.distance_request, s.distance_result) < margin;
}
}  // namespace

bool FclChecker::do_in_collision(const JointVector& q) {
  const Model& m = *model_;
  Scratch& s = *scratch_;
  m.robot.forward_kinematics(q, s.X_WL);
  for (std::size_t i = 0; i < m.robot_geoms.size(); ++i)
    place(s.X_WL, m.robot_geoms[i], s.robot_objects[i], s.centers[i], s.X_WG[i]);
  for (std::size_t i = 0; i < m.robot_geoms.size(); ++i) {
    const auto& g = m.robot_geoms[i];
    for (std::size_t o = 0; o < m.obstacles.size(); ++o) {
      const auto& ob = m.obstacles[o];
      if (ob.radius < 0) continue;
      const double r = g.radius + ob.radius;
      if ((s.centers[i] - s.obstacle_centers[o]).squaredNorm() > r * r) continue;
      if (g.convex && ob.convex) {
        if (convex::intersect(placed(*g.convex, s.X_WG[i]), placed(*ob.convex, s.X_WO[o])))
          return true;
      } else if (pair_collides(s, s.robot_objects[i], s.obstacle_objects[o], g.margin)) {
        return true;
      }
    }
  }
  const auto& sg = m.self_geoms();
  auto& so = m.unpadded_geoms.empty() ? s.robot_objects : s.self_objects;
  auto& sc = m.unpadded_geoms.empty() ? s.centers : s.self_centers;
  auto& sx = m.unpadded_geoms.empty() ? s.X_WG : s.X_WG_self;
  if (!m.unpadded_geoms.empty())
    for (std::size_t i = 0; i < sg.size(); ++i) place(s.X_WL, sg[i], so[i], sc[i], sx[i]);
  for (const auto& [a, b] : m.self_pairs) {
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    const double r = sg[ua].radius + sg[ub].radius;
    if ((sc[ua] - sc[ub]).squaredNorm() > r * r) continue;
    if (sg[ua].convex && sg[ub].convex) {
      if (convex::intersect(placed(*sg[ua].convex, sx[ua]), placed(*sg[ub].convex, sx[ub])))
        return true;
    } else if (pair_collides(s, so[ua], so[ub], sg[ua].margin + sg[ub].margin)) {
      return true;
    }
  }
  return false;
}

DistanceResult FclChecker::do_distance(const JointVector& q) {
  const Model& m = *model_;
  Scratch& s = *scratch_;
  m.robot.forward_kinematics(q, s.X_WL);
  for (std::size_t i = 0; i < m.robot_geoms.size(); ++i)
    place(s.X_WL, m.robot_geoms[i], s.robot_objects[i], s.centers[i], s.X_WG[i]);
  DistanceResult best;
  best.distance_m = std::numeric_limits<double>::infinity();
  const int nr = static_cast<int>(m.robot_geoms.size());
  // Bounding spheres (radii include padding) give a lower bound on every pair's padded distance:
  // skip pairs that cannot beat the best so far (exact result, far fewer narrow-phase calls).
  auto consider = [&](fcl::CollisionObjectd& a, fcl::CollisionObjectd& b, int ia, int ib,
                      double lower_bound, double margin, const std::optional<convex::Convex>& ca,
                      const Pose& Xa, const std::optional<convex::Convex>& cb, const Pose& Xb) {
    if (lower_bound >= best.distance_m) return;
    double d = 0.0;
    if (ca && cb) {
      d = convex::signed_distance(placed(*ca, Xa), placed(*cb, Xb));
    } else {
      s.distance_result.clear();
      d = fcl::distance(&a, &b, s.distance_request, s.distance_result);
      if (d < 0) d = std::min(d, 0.0);  // BVH and octree pairs may only report "in collision" (-1)
    }
    d -= margin;
    if (d < best.distance_m) {
      best.distance_m = d;
      best.body_a = ia;
      best.body_b = ib;
    }
  };
  for (int i = 0; i < nr; ++i) {
    const auto& g = m.robot_geoms[static_cast<std::size_t>(i)];
    for (std::size_t o = 0; o < m.obstacles.size(); ++o) {
      const auto& ob = m.obstacles[o];
      if (ob.radius < 0) continue;
      const double lb = (s.centers[static_cast<std::size_t>(i)] - s.obstacle_centers[o]).norm() -
                        g.radius - ob.radius;
      consider(s.robot_objects[static_cast<std::size_t>(i)], s.obstacle_objects[o], i,
               nr + static_cast<int>(o), lb, g.margin, g.convex,
               s.X_WG[static_cast<std::size_t>(i)], ob.convex, s.X_WO[o]);
    }
  }
  const auto& sg = m.self_geoms();
  auto& so = m.unpadded_geoms.empty() ? s.robot_objects : s.self_objects;
  auto& sc = m.unpadded_geoms.empty() ? s.centers : s.self_centers;
  auto& sx = m.unpadded_geoms.empty() ? s.X_WG : s.X_WG_self;
  if (!m.unpadded_geoms.empty())
    for (std::size_t i = 0; i < sg.size(); ++i) place(s.X_WL, sg[i], so[i], sc[i], sx[i]);
  for (const auto& [a, b] : m.self_pairs) {
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    const double lb = (sc[ua] - sc[ub]).norm() - sg[ua].radius - sg[ub].radius;
    consider(so[ua], so[ub], a, b, lb, sg[ua].margin + sg[ub].margin, sg[ua].convex, sx[ua],
             sg[ub].convex, sx[ub]);
  }
  return best;
}

int FclChecker::motion_segments(const JointVector& q0, const JointVector& q1,
                                double resolution_rad) const {
  const JointVector dq = (q1 - q0).cwiseAbs();
  const double span = dq.size() > 0 ? dq.maxCoeff() : 0.0;
  double segments = std::ceil(span / resolution_rad);
  if (model_->max_step_m > 0)
    segments = std::max(segments, std::ceil(model_->joint_reach.dot(dq) / model_->max_step_m));
  return static_cast<int>(std::clamp(segments, 1.0, 1e9));
}

bool FclChecker::do_motion_valid(const JointVector& q0, const JointVector& q1,
                                 double resolution_rad) {
  if (model_->max_step_m <= 0 || !(resolution_rad > 0))
    return motion_valid_discrete(*this, q0, q1, resolution_rad);
  const double span = (q1 - q0).cwiseAbs().maxCoeff();
  if (!(span > 0)) return motion_valid_discrete(*this, q0, q1, resolution_rad);
  // A joint resolution that gives at least motion_segments() segments (ceil(span / (span / n))
  // is n or n + 1 in floating point: never fewer).
  const int n = motion_segments(q0, q1, resolution_rad);
  return motion_valid_discrete(*this, q0, q1, span / n);
}

}  // namespace recede::collision
