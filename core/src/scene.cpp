#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include <recede/config.hpp>
#include <recede/scene.hpp>

namespace recede {

Scene::Scene(std::vector<Obstacle> obstacles) : obstacles_(std::move(obstacles)) {}
void Scene::add(Obstacle obstacle) { obstacles_.push_back(std::move(obstacle)); }

bool Scene::dynamic() const noexcept {
  return std::any_of(obstacles_.begin(), obstacles_.end(), [](const Obstacle& o) {
    return o.motion.type != ObstacleMotion::Type::kStatic;
  });
}

std::vector<Pose> Scene::poses_at(double t_s) const {
  std::vector<Pose> out;
  out.reserve(obstacles_.size());
  for (const auto& o : obstacles_) out.push_back(o.pose_at(t_s));
  return out;
}

Pose Obstacle::pose_at(double t_s) const {
  switch (motion.type) {
    case ObstacleMotion::Type::kStatic:
      return X_WO;
    case ObstacleMotion::Type::kConstantVelocity:
      return {X_WO.R, X_WO.p + motion.velocity_m_s * t_s};
    case ObstacleMotion::Type::kWaypoints: {
      const auto& w = motion.waypoints;
      if (w.size() == 1) return w.front().X_WO;
      const double t0 = w.front().t_s, t1 = w.back().t_s;
      double t = t_s;
      if (motion.cyclic && t1 > t0)
        t = t0 + std::fmod(std::fmod(t - t0, t1 - t0) + (t1 - t0), t1 - t0);
      if (t <= t0) return w.front().X_WO;
      if (t >= t1) return w.back().X_WO;
      const auto it = std::upper_bound(w.begin(), w.end(), t,
                                       [](double v, const TimedPose& p) { return v < p.t_s; });
      const TimedPose& b = *it;
      const TimedPose& a = *(it - 1);
      const double u = (t - a.t_s) / (b.t_s - a.t_s);
      const Eigen::Quaterniond qa(a.X_WO.R), qb(b.X_WO.R);
      return {qa.slerp(u, qb).toRotationMatrix(), a.X_WO.p + u * (b.X_WO.p - a.X_WO.p)};
    }
  }
  return X_WO;
}

double Obstacle::max_speed_m_s() const {
  // Translation speed plus rotation rate times the bounding radius of the shape.
  double radius = 0.5 * shape.size.norm() + shape.radius + 0.5 * shape.length;
  if (shape.type == ShapeType::kMesh || shape.type == ShapeType::kOctree) radius = 10.0;
  switch (motion.type) {
    case ObstacleMotion::Type::kStatic:
      return 0.0;
    case ObstacleMotion::Type::kConstantVelocity:
      return motion.velocity_m_s.norm();
    case ObstacleMotion::Type::kWaypoints: {
      double v = 0.0;
      const auto& w = motion.waypoints;
      for (std::size_t i = 1; i < w.size(); ++i) {
        const double dt = w[i].t_s - w[i - 1].t_s;
        const double angle = Eigen::AngleAxisd(w[i - 1].X_WO.R.transpose() * w[i].X_WO.R).angle();
        v = std::max(v, ((w[i].X_WO.p - w[i - 1].X_WO.p).norm() + angle * radius) / dt);
      }
      return v;
    }
  }
  return 0.0;
}

namespace {

std::string number_text(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

Eigen::Vector3d vec3(const ConfigNode& n) {
  const std::vector<double> v = n.as_double_vector();
  if (v.size() != 3) n.fail("expected 3 numbers [x, y, z], got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

/// A position: each coordinate within +-kMaxObstaclePositionM.
Eigen::Vector3d position3(const ConfigNode& n) {
  const Eigen::Vector3d p = vec3(n);
  if (p.cwiseAbs().maxCoeff() > kMaxObstaclePositionM)
    n.fail("position coordinates must be within +-" + number_text(kMaxObstaclePositionM) + " m");
  return p;
}

/// A length (box side, radius, length) at most kMaxObstacleExtentM; positivity is Shape::check's.
double extent(const ConfigNode& n) {
  const double v = n.as_double();
  if (v > kMaxObstacleExtentM)
    n.fail("obstacle dimensions must be at most " + number_text(kMaxObstacleExtentM) + " m (got " +
           number_text(v) + ")");
  return v;
}

Eigen::Vector3d extent3(const ConfigNode& n, double max, const char* unit) {
  const Eigen::Vector3d v = vec3(n);
  if (v.maxCoeff() > max)
    n.fail("each value must be at most " + number_text(max) + unit + " (got " +
           number_text(v.maxCoeff()) + ")");
  return v;
}

Pose parse_orientation(const ConfigNode& q, const Eigen::Vector3d& p) {
  const std::vector<double> v = q.as_double_vector();
  if (v.size() != 4) q.fail("expected a quaternion [x, y, z, w]");
  try {
    return Pose::from_position_quaternion(p, v[0], v[1], v[2], v[3]);
  } catch (const std::invalid_argument& e) {
    q.fail(e.what());
  }
}

void parse_shape(const ConfigNode& o, Obstacle& ob) {
  const std::string type = o.at("type").scalar();
  if (type == "box") {
    ob.shape.type = ShapeType::kBox;
    ob.shape.size = extent3(o.at("size"), kMaxObstacleExtentM, " m");
  } else if (type == "sphere") {
    ob.shape.type = ShapeType::kSphere;
    ob.shape.radius = extent(o.at("radius"));
  } else if (type == "cylinder" || type == "capsule") {
    ob.shape.type = type == "cylinder" ? ShapeType::kCylinder : ShapeType::kCapsule;
    ob.shape.radius = extent(o.at("radius"));
    ob.shape.length = extent(o.at("length"));
  } else if (type == "mesh") {
    ob.shape.type = ShapeType::kMesh;
    ob.shape.file = (o.has("mesh") ? o.at("mesh") : o.at("file")).as_path().string();
    if (o.has("scale")) ob.shape.scale = extent3(o.at("scale"), kMaxObstacleScale, "");
  } else {
    const std::string guess = closest_match(type, {"box", "sphere", "cylinder", "capsule", "mesh"});
    o.at("type").fail("unknown obstacle type '" + type +
                      "' (box, sphere, cylinder, capsule, mesh)" +
                      (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
  }
  try {
    ob.shape.check();
  } catch (const std::invalid_argument& e) {
    o.fail(std::string("obstacle '") + ob.name + "': " + e.what());
  }
}

TimedPose parse_waypoint(const ConfigNode& w, const Pose& initial) {
  if (!w.is_map()) w.fail("each waypoint must be a map {t_s, position, orientation_xyzw}");
  w.require_keys_in({"t_s", "position", "orientation_xyzw"}, "a waypoint");
  TimedPose tp;
  tp.t_s = w.at("t_s").as_double();
  if (std::abs(tp.t_s) > kMaxWaypointTimeS)
    w.at("t_s").fail("waypoint times must be within +-" + number_text(kMaxWaypointTimeS) + " s");
  tp.X_WO = initial;
  if (const ConfigNode* wp = w.find("position")) tp.X_WO.p = position3(*wp);
  if (const ConfigNode* q = w.find("orientation_xyzw")) tp.X_WO = parse_orientation(*q, tp.X_WO.p);
  return tp;
}

void parse_waypoints(const ConfigNode& o, const ConfigNode& ws, Obstacle& ob) {
  if (!ws.is_sequence() || ws.size() == 0)
    ws.fail("waypoints must be a non-empty sequence of {t_s, position, orientation_xyzw}");
  ob.motion.type = ObstacleMotion::Type::kWaypoints;
  for (const ConfigNode& w : ws.elements()) {
    const TimedPose tp = parse_waypoint(w, ob.X_WO);
    if (!ob.motion.waypoints.empty() && !(tp.t_s > ob.motion.waypoints.back().t_s))
      w.at("t_s").fail("waypoint times must be strictly increasing (" + std::to_string(tp.t_s) +
                       " after " + std::to_string(ob.motion.waypoints.back().t_s) + ")");
    ob.motion.waypoints.push_back(tp);
  }
  if (o.has("position"))
    o.at("position").fail("a waypoint obstacle takes its positions from `waypoints`");
  const auto& w = ob.motion.waypoints;
  if (ob.motion.cyclic && ((w.back().X_WO.p - w.front().X_WO.p).norm() > 1e-9 ||
                           (w.back().X_WO.R - w.front().X_WO.R).norm() > 1e-9))
    ws.fail(
        "cyclic waypoints must end at the pose they start from (list A, B, A for a "
        "back-and-forth motion)");
  ob.X_WO = ob.pose_at(0.0);
}

void parse_motion(const ConfigNode& o, Obstacle& ob) {
  if (o.has("velocity_m_s") && o.has("waypoints"))
    o.at("waypoints").fail("an obstacle moves either with velocity_m_s or along waypoints");
  if (const ConfigNode* v = o.find("velocity_m_s")) {
    ob.motion.type = ObstacleMotion::Type::kConstantVelocity;
    ob.motion.velocity_m_s = vec3(*v);
  }
  if (const ConfigNode* c = o.find("cyclic")) {
    if (!o.has("waypoints")) c->fail("cyclic needs waypoints");
    ob.motion.cyclic = c->as_bool();
  }
  if (const ConfigNode* ws = o.find("waypoints")) parse_waypoints(o, *ws, ob);
  const double speed = ob.max_speed_m_s();
  if (speed > kMaxObstacleSpeedMS)
    (o.has("waypoints") ? o.at("waypoints") : o.at("velocity_m_s"))
        .fail("obstacle '" + ob.name + "' moves at up to " + number_text(speed) +
              " m/s; obstacle speeds must be at most " + number_text(kMaxObstacleSpeedMS) + " m/s");
}

Obstacle parse_obstacle(const ConfigNode& o, std::size_t index) {
  if (!o.is_map()) o.fail("each obstacle must be a map");
  o.require_keys_in(
      {"name", "type", "size", "radius", "length", "position", "orientation_xyzw", "mesh", "file",
       "scale", "source_aabb", "note", "velocity_m_s", "waypoints", "cyclic"},
      "an obstacle");
  Obstacle ob;
  ob.name = o.has("name") ? o.at("name").scalar() : "obstacle_" + std::to_string(index);
  parse_shape(o, ob);
  const Eigen::Vector3d p =
      o.has("position") ? position3(o.at("position")) : Eigen::Vector3d::Zero();
  if (const ConfigNode* q = o.find("orientation_xyzw")) {
    ob.X_WO = parse_orientation(*q, p);
  } else {
    ob.X_WO.p = p;
  }
  parse_motion(o, ob);
  return ob;
}

}  // namespace

std::string obstacle_bounds_error(const Obstacle& o) {
  const Shape& s = o.shape;
  const std::string what = "obstacle '" + o.name + "': ";
  if (s.size.maxCoeff() > kMaxObstacleExtentM || s.radius > kMaxObstacleExtentM ||
      s.length > kMaxObstacleExtentM)
    return what + "dimensions must be at most " + number_text(kMaxObstacleExtentM) + " m";
  if (s.scale.maxCoeff() > kMaxObstacleScale)
    return what + "scale must be at most " + number_text(kMaxObstacleScale);
  auto far = [](const Pose& X) {
    return !X.p.allFinite() || X.p.cwiseAbs().maxCoeff() > kMaxObstaclePositionM;
  };
  if (far(o.X_WO)) return what + "position beyond +-" + number_text(kMaxObstaclePositionM) + " m";
  for (const TimedPose& w : o.motion.waypoints)
    if (far(w.X_WO) || !(std::abs(w.t_s) <= kMaxWaypointTimeS))
      return what + "a waypoint beyond +-" + number_text(kMaxObstaclePositionM) + " m or +-" +
             number_text(kMaxWaypointTimeS) + " s";
  const double v = o.max_speed_m_s();
  if (!(v <= kMaxObstacleSpeedMS))
    return what + "speed " + number_text(v) + " m/s above " + number_text(kMaxObstacleSpeedMS) +
           " m/s";
  return {};
}

std::vector<Obstacle> parse_obstacles(const ConfigNode& sequence) {
  std::vector<Obstacle> out;
  if (sequence.is_null()) return out;
  if (!sequence.is_sequence()) sequence.fail("obstacles must be a sequence");
  for (const ConfigNode& o : sequence.elements()) out.push_back(parse_obstacle(o, out.size()));
  return out;
}

Scene load_scene_file(const std::filesystem::path& file) {
  const ConfigNode doc = load_yaml_file(file);
  if (!doc.is_map()) doc.fail("a scene file must be a map with 'obstacles:'");
  doc.require_keys_in(
      {"schema", "frame", "obstacles", "name", "description", "source", "start", "goal", "tasks"},
      "a scene file");
  if (const ConfigNode* f = doc.find("frame"))
    if (f->scalar() != "base" && f->scalar() != "world")
      f->fail("frame must be 'base' (the robot base frame)");
  return Scene(parse_obstacles(doc.at("obstacles")));
}

}  // namespace recede
