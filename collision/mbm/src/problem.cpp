#include <algorithm>
#include <cmath>

#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/mbm/problem.hpp>
#include <recede/robot_model.hpp>

namespace recede::mbm {

namespace fs = std::filesystem;

namespace {

Eigen::Vector3d vec3(const ConfigNode& n) {
  const std::vector<double> v = n.as_double_vector();
  if (v.size() != 3) n.fail("expected 3 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

JointVector joints(const ConfigNode& n, std::size_t dof) {
  const std::vector<double> v = n.as_double_vector();
  if (v.size() != dof)
    n.fail("expected " + std::to_string(dof) + " joint values (one per joint_names entry), got " +
           std::to_string(v.size()));
  JointVector q(static_cast<Eigen::Index>(dof));
  for (std::size_t i = 0; i < dof; ++i) q[static_cast<Eigen::Index>(i)] = v[i];
  return q;
}

Obstacle read_obstacle(const ConfigNode& o, const fs::path& mbm_dir, std::size_t k) {
  if (!o.is_map()) o.fail("an obstacle must be a map");
  o.require_keys_in(
      {"type", "name", "position", "orientation_xyzw", "size", "radius", "length", "mesh", "scale"},
      "an MBM obstacle");
  Obstacle ob;
  ob.name = o.has("name") ? o.at("name").scalar() : "obstacle" + std::to_string(k);
  const ConfigNode& t = o.at("type");
  const std::string type = t.scalar();
  const Eigen::Vector3d p = vec3(o.at("position"));
  const std::vector<double> r = o.at("orientation_xyzw").as_double_vector();
  if (r.size() != 4) o.at("orientation_xyzw").fail("expected a quaternion [x, y, z, w]");
  try {
    ob.X_WO = Pose::from_position_quaternion(p, r[0], r[1], r[2], r[3]);
  } catch (const std::exception& e) {
    o.at("orientation_xyzw").fail(e.what());
  }
  if (type == "box") {
    ob.shape.type = ShapeType::kBox;
    ob.shape.size = vec3(o.at("size"));  // full side lengths
  } else if (type == "cylinder") {
    ob.shape.type = ShapeType::kCylinder;
    ob.shape.radius = o.at("radius").as_double();
    ob.shape.length = o.at("length").as_double();
  } else if (type == "sphere") {
    ob.shape.type = ShapeType::kSphere;
    ob.shape.radius = o.at("radius").as_double();
  } else if (type == "mesh") {
    ob.shape.type = ShapeType::kMesh;
    const ConfigNode& m = o.at("mesh");
    const fs::path rel = m.scalar();
    std::vector<fs::path> tried;
    for (const fs::path& base : {mbm_dir, fs::path(o.mark().file).parent_path()}) {
      const fs::path c = (rel.is_absolute() ? rel : base / rel).lexically_normal();
      tried.push_back(c);
      std::error_code ec;
      if (fs::is_regular_file(c, ec)) {
        ob.shape.file = c.string();
        break;
      }
    }
    if (ob.shape.file.empty()) {
      std::string list;
      for (const auto& c : tried) list += (list.empty() ? "" : ", ") + c.string();
      m.fail("mesh file '" + rel.string() + "' not found (tried " + list + ")");
    }
    if (o.has("scale")) ob.shape.scale = vec3(o.at("scale"));
  } else {
    t.fail("unknown MBM obstacle type '" + type + "' (box, cylinder, sphere, mesh)");
  }
  try {
    ob.shape.check();
  } catch (const std::exception& e) {
    o.fail("obstacle '" + ob.name + "': " + e.what());
  }
  return ob;
}

Problem read_problem(const ConfigNode& doc, const fs::path& file) {
  if (!doc.is_map()) doc.fail("an MBM problem file must be a map");
  doc.require_keys_in({"family", "index", "robot", "source", "frame", "joint_names", "start",
                       "goal", "gripper_finger_joints", "notes", "obstacles"},
                      "an MBM problem");
  Problem p;
  p.file = file;
  if (const ConfigNode* f = doc.find("family")) p.family = f->scalar();
  if (const ConfigNode* i = doc.find("index")) p.index = static_cast<int>(i->as_int());
  if (const ConfigNode* fr = doc.find("frame"))
    if (fr->scalar() != "world") fr->fail("frame must be 'world' (= the robot base)");
  const ConfigNode& jn = doc.at("joint_names");
  p.joint_names = jn.as_string_vector();
  if (p.joint_names.empty() || p.joint_names.size() > static_cast<std::size_t>(kMaxDof))
    jn.fail("joint_names must list 1.." + std::to_string(kMaxDof) + " joints");
  p.start = joints(doc.at("start"), p.joint_names.size());
  p.goal = joints(doc.at("goal"), p.joint_names.size());
  if (const ConfigNode* n = doc.find("notes")) p.notes = n->as_string_vector();
  const ConfigNode& obs = doc.at("obstacles");
  if (!obs.is_sequence()) obs.fail("obstacles must be a list");
  const fs::path mbm_dir = file.parent_path().parent_path();
  for (std::size_t k = 0; k < obs.elements().size(); ++k)
    p.obstacles.push_back(read_obstacle(obs.elements()[k], mbm_dir, k));
  return p;
}

}  // namespace

Problem load_problem(const fs::path& file) {
  return read_problem(load_yaml_file(file), file);  // ConfigError on a missing or malformed file
}

std::vector<Problem> load_problems(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if (ext == ".yaml" || ext == ".yml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Problem> problems;
  for (const fs::path& f : files) {
    const ConfigNode doc = load_yaml_file(f);
    if (doc.is_map() && doc.has("family") && doc.has("start") && doc.has("goal"))
      problems.push_back(read_problem(doc, f));
  }
  return problems;
}

Scene problem_scene(const Problem& problem) { return Scene(problem.obstacles); }

JointVector to_robot_order(const Problem& problem, const JointVector& q, const RobotModel& robot) {
  JointVector out(robot.dof());
  for (int i = 0; i < robot.dof(); ++i) {
    const std::string& name = robot.joint_names()[static_cast<std::size_t>(i)];
    std::size_t k = 0;
    while (k < problem.joint_names.size() && problem.joint_names[k] != name) ++k;
    if (k == problem.joint_names.size())
      throw ConfigError("MBM problem has no value for robot joint '" + name + "'",
                        {problem.file.string(), 0, 0});
    out[i] = q[static_cast<Eigen::Index>(k)];
  }
  return out;
}

}  // namespace recede::mbm
