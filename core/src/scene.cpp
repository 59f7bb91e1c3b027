#include <stdexcept>

#include <recede/config.hpp>
#include <recede/scene.hpp>

namespace recede {

Scene::Scene(std::vector<Obstacle> obstacles) : obstacles_(std::move(obstacles)) {}
void Scene::add(Obstacle obstacle) { obstacles_.push_back(std::move(obstacle)); }

namespace {
Eigen::Vector3d vec3(const ConfigNode& n) {
  const std::vector<double> v = n.as_double_vector();
  if (v.size() != 3) n.fail("expected 3 numbers [x, y, z], got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}
}  // namespace

std::vector<Obstacle> parse_obstacles(const ConfigNode& sequence) {
  std::vector<Obstacle> out;
  if (sequence.is_null()) return out;
  if (!sequence.is_sequence()) sequence.fail("obstacles must be a sequence");
  for (const ConfigNode& o : sequence.elements()) {
    if (!o.is_map()) o.fail("each obstacle must be a map");
    o.require_keys_in({"name", "type", "size", "radius", "length", "position", "orientation_xyzw",
                       "mesh", "file", "scale", "source_aabb", "note"},
                      "an obstacle");
    Obstacle ob;
    ob.name = o.has("name") ? o.at("name").scalar() : "obstacle_" + std::to_string(out.size());
    const std::string type = o.at("type").scalar();
    const ConfigNode& t = o.at("type");
    if (type == "box") {
      ob.shape.type = ShapeType::kBox;
      ob.shape.size = vec3(o.at("size"));
    } else if (type == "sphere") {
      ob.shape.type = ShapeType::kSphere;
      ob.shape.radius = o.at("radius").as_double();
    } else if (type == "cylinder" || type == "capsule") {
      ob.shape.type = type == "cylinder" ? ShapeType::kCylinder : ShapeType::kCapsule;
      ob.shape.radius = o.at("radius").as_double();
      ob.shape.length = o.at("length").as_double();
    } else if (type == "mesh") {
      ob.shape.type = ShapeType::kMesh;
      ob.shape.file = (o.has("mesh") ? o.at("mesh") : o.at("file")).as_path().string();
      if (o.has("scale")) ob.shape.scale = vec3(o.at("scale"));
    } else {
      const std::string guess =
          closest_match(type, {"box", "sphere", "cylinder", "capsule", "mesh"});
      t.fail("unknown obstacle type '" + type + "' (box, sphere, cylinder, capsule, mesh)" +
             (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    }
    try {
      ob.shape.check();
    } catch (const std::invalid_argument& e) {
      o.fail(std::string("obstacle '") + ob.name + "': " + e.what());
    }
    const Eigen::Vector3d p = o.has("position") ? vec3(o.at("position")) : Eigen::Vector3d::Zero();
    if (const ConfigNode* q = o.find("orientation_xyzw")) {
      const std::vector<double> v = q->as_double_vector();
      if (v.size() != 4) q->fail("expected a quaternion [x, y, z, w]");
      try {
        ob.X_WO = Pose::from_position_quaternion(p, v[0], v[1], v[2], v[3]);
      } catch (const std::invalid_argument& e) {
        q->fail(e.what());
      }
    } else {
      ob.X_WO.p = p;
    }
    out.push_back(std::move(ob));
  }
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
