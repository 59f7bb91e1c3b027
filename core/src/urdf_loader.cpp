// The only urdfdom and tinyxml2 includes in recede: URDF and SRDF parsing. A URDF is first
// scanned with tinyxml2 (urdf_scan.cpp: ceilings, lines, strict <collision> checks), then parsed
// by urdfdom with its console_bridge messages captured: any urdfdom error is a ConfigError.
#include <algorithm>
#include <cmath>
#include <console_bridge/console.h>
#include <cstdlib>
#include <mutex>
#include <tinyxml2.h>
#include <unordered_map>

#include <urdf_parser/urdf_parser.h>

#include <recede/config.hpp>
#include <recede/robot_model.hpp>

#include "model_input.hpp"
#include "urdf_scan.hpp"

namespace recede {

namespace fs = std::filesystem;
using detail::UrdfLinkScan;
using detail::UrdfScan;

namespace {

Pose to_pose(const urdf::Pose& p) {
  double qx = 0, qy = 0, qz = 0, qw = 1;
  p.rotation.getQuaternion(qx, qy, qz, qw);
  return Pose::from_position_quaternion({p.position.x, p.position.y, p.position.z}, qx, qy, qz, qw);
}

/// Collects urdfdom's console_bridge messages while installed; puts the previous handler back.
class UrdfdomCapture final : public console_bridge::OutputHandler {
 public:
  UrdfdomCapture() : previous_(console_bridge::getOutputHandler()) {
    console_bridge::useOutputHandler(this);
  }
  ~UrdfdomCapture() override {
    // Twice, so that console_bridge's "previous handler" does not keep a pointer to this one.
    console_bridge::useOutputHandler(previous_);
    console_bridge::useOutputHandler(previous_);
  }
  UrdfdomCapture(const UrdfdomCapture&) = delete;
  UrdfdomCapture& operator=(const UrdfdomCapture&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char* filename,
           int line) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      errors.push_back(text);
    else if (previous_ != nullptr)  // warnings and notes reach the user as before
      previous_->log(text, level, filename, line);
  }
  std::vector<std::string> errors;

 private:
  console_bridge::OutputHandler* previous_;
};

/// The line of the first link or joint named in brackets ("... for Link [NAME]") in `messages`.
int line_named_in(const std::vector<std::string>& messages, const UrdfScan& scan) {
  for (const std::string& m : messages)
    for (std::size_t open = m.find('['); open != std::string::npos; open = m.find('[', open + 1)) {
      const std::size_t close = m.find(']', open);
      if (close == std::string::npos) break;
      const std::string name = m.substr(open + 1, close - open - 1);
      if (const int l = scan.link_line(name)) return l;
      if (const int j = scan.joint_line_of(name)) return j;
    }
  return 0;
}

/// urdfdom's model; any error it reports (it drops elements that fail to parse) is a ConfigError.
urdf::ModelInterfaceSharedPtr parse_with_urdfdom(const std::string& text, const std::string& origin,
                                                 const UrdfScan& scan) {
  // console_bridge's handler is process-wide: one capture at a time.
  static std::mutex capture_mutex;
  urdf::ModelInterfaceSharedPtr model;
  std::vector<std::string> errors;
  {
    const std::lock_guard<std::mutex> lock(capture_mutex);
    UrdfdomCapture capture;
    try {
      model = urdf::parseURDF(text);
    } catch (const std::exception& e) {
      capture.errors.emplace_back(e.what());
    }
    errors = std::move(capture.errors);
  }
  if (!errors.empty()) {
    std::string joined;
    for (const auto& e : errors) joined += (joined.empty() ? "" : "; ") + e;
    throw ConfigError("URDF rejected by urdfdom: " + joined,
                      {origin, line_named_in(errors, scan), 0});
  }
  if (!model) throw ConfigError("URDF does not parse (urdfdom returned no model)", {origin, 0, 0});
  return model;
}

std::vector<fs::path> package_roots(const std::vector<fs::path>& given) {
  std::vector<fs::path> roots = given;
  if (const char* env = std::getenv("RECEDE_PACKAGE_PATH")) {
    const std::string s(env);
    std::size_t start = 0;
    while (true) {
      const auto colon = s.find(':', start);
      const std::string part =
          s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      if (!part.empty()) roots.emplace_back(part);
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
  }
  return roots;
}

/// Which links may lack collision geometry, and whether the robot needs any at all.
struct CollisionPolicy {
  const std::vector<ConfiguredLink>& allowed;
  bool require_geometry = true;
};

bool is_listed(const std::vector<ConfiguredLink>& list, const std::string& name) {
  return std::any_of(list.begin(), list.end(),
                     [&](const ConfiguredLink& l) { return l.name == name; });
}

/// The joint's value of a group_state <joint>, finite, else a ConfigError naming state and joint.
double state_value(const tinyxml2::XMLElement& j, const std::string& state,
                   const std::string& joint, const std::string& file) {
  const char* text = j.Attribute("value");
  const std::vector<double> v = detail::parse_finite_numbers(text == nullptr ? "" : text);
  if (v.size() != 1)
    throw ConfigError("SRDF group_state '" + state + "' joint '" + joint + "': value '" +
                          (text == nullptr ? "" : text) + "' is not one finite number [rad or m]",
                      {file, j.GetLineNum(), 0});
  return v.front();
}

}  // namespace

class UrdfLoader {
 public:
  static RobotModel parse(const std::string& text, const std::string& origin,
                          const std::vector<fs::path>& roots, const CollisionPolicy& policy) {
    const UrdfScan scan = detail::scan_urdf(text, origin);
    const urdf::ModelInterfaceSharedPtr model = parse_with_urdfdom(text, origin, scan);
    const urdf::LinkConstSharedPtr root = model->getRoot();
    if (!root) throw ConfigError("URDF has no root link", {origin, 0, 0});
    RobotModel m;
    m.name_ = model->getName();
    walk_links(m, root, scan, origin, roots);
    if (m.joint_names_.empty()) throw ConfigError("URDF has no movable joints", {origin, 0, 0});
    if (static_cast<int>(m.joint_names_.size()) > kMaxDof)
      throw ConfigError("URDF has " + std::to_string(m.joint_names_.size()) +
                            " movable joints; recede supports at most " + std::to_string(kMaxDof),
                        {origin, 0, 0});
    m.index_links();
    check_integrity(m, scan, origin, policy);
    allow_adjacent(m);
    return m;
  }

  /// The URDF of options.urdf with the integrity policy of options.
  static RobotModel from_file(const RobotLoadOptions& options) {
    const std::string text = detail::read_model_file(options.urdf, "URDF");
    RobotModel m = parse(text, options.urdf.string(), package_roots(options.package_paths),
                         {options.allow_links_without_collision, true});
    m.urdf_path_ = options.urdf;
    return m;
  }

  /// Limits from the URDF alone: unbounded (1e9) acceleration and jerk, and velocity when absent.
  static void use_urdf_limits(RobotModel& m) {
    const int n = m.dof();
    JointVector lo(n), up(n), v(n), e(n);
    const JointVector inf = JointVector::Constant(n, 1e9);
    for (int i = 0; i < n; ++i) {
      const auto si = static_cast<std::size_t>(i);
      lo[i] = m.urdf_lower_[si];
      up[i] = m.urdf_upper_[si];
      v[i] = m.urdf_velocity_[si] > 0 ? m.urdf_velocity_[si] : 1e9;
      e[i] = m.urdf_effort_[si];
    }
    m.limits_ = JointLimits(lo, up, v, inf, inf, e);
  }

  static void apply_limits_file(RobotModel& m, const fs::path& file) {
    check_model_file(file, "limits");
    const ConfigNode doc = load_yaml_file(file);
    try {
      JointLimits lim = JointLimits::from_config(doc, m.joint_names_);
      // The URDF position range must contain the configured one (a limits file cannot widen it).
      for (int i = 0; i < m.dof(); ++i) {
        const auto si = static_cast<std::size_t>(i);
        if (lim.lower()[i] < m.urdf_lower_[si] - 1e-12 ||
            lim.upper()[i] > m.urdf_upper_[si] + 1e-12)
          doc.at("joints")
              .at(m.joint_names_[si])
              .fail("position limits wider than the URDF's [" + std::to_string(m.urdf_lower_[si]) +
                    ", " + std::to_string(m.urdf_upper_[si]) + "]");
      }
      m.limits_ = std::move(lim);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what(), doc.mark());
    }
  }

  static void srdf_disabled_pairs(RobotModel& m, const tinyxml2::XMLElement& robot,
                                  const std::string& file) {
    for (const auto* e = robot.FirstChildElement("disable_collisions"); e != nullptr;
         e = e->NextSiblingElement("disable_collisions")) {
      const char* l1 = e->Attribute("link1");
      const char* l2 = e->Attribute("link2");
      const SourceMark mark{file, e->GetLineNum(), 0};
      if (l1 == nullptr || l2 == nullptr)
        throw ConfigError("disable_collisions needs link1 and link2", mark);
      const int a = m.link_index(l1), b = m.link_index(l2);
      if (a < 0 || b < 0)
        throw ConfigError(
            std::string("disable_collisions names unknown link '") + (a < 0 ? l1 : l2) + "'", mark);
      m.acm_.emplace_back(std::min(a, b), std::max(a, b));
    }
  }

  static void srdf_groups(RobotModel& m, const tinyxml2::XMLElement& robot,
                          const std::string& file) {
    std::unordered_map<std::string, int> link_of_joint;
    for (int i = 0; i < m.num_links(); ++i)
      link_of_joint.emplace(m.links_[static_cast<std::size_t>(i)].joint_name, i);
    for (const auto* g = robot.FirstChildElement("group"); g != nullptr;
         g = g->NextSiblingElement("group")) {
      const char* name = g->Attribute("name");
      if (name == nullptr) throw ConfigError("<group> needs a name", {file, g->GetLineNum(), 0});
      m.groups_.emplace_back(name, group_links(m, *g, name, link_of_joint, file));
    }
  }

  static void srdf_named_states(RobotModel& m, const tinyxml2::XMLElement& robot,
                                const std::string& file) {
    for (const auto* e = robot.FirstChildElement("group_state"); e != nullptr;
         e = e->NextSiblingElement("group_state")) {
      const char* name = e->Attribute("name");
      if (name == nullptr)
        throw ConfigError("<group_state> needs a name", {file, e->GetLineNum(), 0});
      JointVector q = JointVector::Zero(m.dof());
      std::vector<bool> set(static_cast<std::size_t>(m.dof()), false);
      for (const auto* j = e->FirstChildElement("joint"); j != nullptr;
           j = j->NextSiblingElement("joint")) {
        const char* jn = j->Attribute("name");
        if (jn == nullptr)
          throw ConfigError(std::string("SRDF group_state '") + name + "': <joint> needs a name",
                            {file, j->GetLineNum(), 0});
        const double v = state_value(*j, name, jn, file);
        const auto it = std::find(m.joint_names_.begin(), m.joint_names_.end(), jn);
        if (it == m.joint_names_.end()) continue;  // a joint the model does not move
        const auto i = static_cast<std::size_t>(it - m.joint_names_.begin());
        if (!(v >= m.urdf_lower_[i] - 1e-9 && v <= m.urdf_upper_[i] + 1e-9))
          throw ConfigError(
              std::string("SRDF group_state '") + name + "' joint '" + jn +
                  "' = " + std::to_string(v) + " is outside the URDF position limits [" +
                  std::to_string(m.urdf_lower_[i]) + ", " + std::to_string(m.urdf_upper_[i]) + "]",
              {file, j->GetLineNum(), 0});
        q[static_cast<Eigen::Index>(i)] = v;
        set[i] = true;
      }
      if (std::all_of(set.begin(), set.end(), [](bool b) { return b; }))
        m.named_states_.emplace_back(name, q);
    }
  }

 private:
  /// Pre-order walk with an explicit stack (parents precede children; no recursion, so the
  /// depth of the tree is not bounded by the call stack).
  static void walk_links(RobotModel& m, const urdf::LinkConstSharedPtr& root, const UrdfScan& scan,
                         const std::string& origin, const std::vector<fs::path>& roots) {
    std::vector<std::pair<urdf::LinkConstSharedPtr, int>> stack{{root, -1}};
    while (!stack.empty()) {
      const auto [l, parent] = stack.back();
      stack.pop_back();
      if (m.links_.size() >= scan.links.size())
        throw ConfigError("URDF link tree revisits a link (a cycle?)", {origin, 0, 0});
      const int self = static_cast<int>(m.links_.size());
      m.links_.push_back(read_link(m, *l, parent, scan, origin, roots));
      for (auto c = l->child_links.rbegin(); c != l->child_links.rend(); ++c)
        stack.emplace_back(*c, self);
    }
  }

  static Link read_link(RobotModel& m, const urdf::Link& l, int parent, const UrdfScan& scan,
                        const std::string& origin, const std::vector<fs::path>& roots) {
    const UrdfLinkScan* ls = scan.link(l.name);
    if (ls == nullptr)
      throw ConfigError("link '" + l.name + "' is not a <link> element of the URDF",
                        {origin, 0, 0});
    Link link;
    link.name = l.name;
    link.parent = parent;
    link.urdf_line = ls->line;
    if (parent >= 0)
      read_joint(m, link, *l.parent_joint, {origin, scan.joint_line_of(l.parent_joint->name), 0});
    read_collisions(link, l, *ls, origin, roots);
    read_inertial(link, l, origin);
    return link;
  }

  static void read_joint(RobotModel& m, Link& link, const urdf::Joint& j, const SourceMark& jmark) {
    link.joint_name = j.name;
    link.X_PJ = to_pose(j.parent_to_joint_origin_transform);
    switch (j.type) {
      case urdf::Joint::FIXED:
        link.joint_type = JointType::kFixed;
        return;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        link.joint_type = JointType::kRevolute;
        break;
      case urdf::Joint::PRISMATIC:
        link.joint_type = JointType::kPrismatic;
        break;
      default:
        throw ConfigError("joint '" + j.name +
                              "': only fixed, revolute, continuous and prismatic joints are "
                              "supported",
                          jmark);
    }
    if (j.mimic) throw ConfigError("joint '" + j.name + "': mimic joints are not supported", jmark);
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    const double n = axis.norm();
    if (!(n > 1e-9) || !std::isfinite(n))
      throw ConfigError("joint '" + j.name + "' has a zero axis", jmark);
    link.axis = axis / n;
    link.dof_index = static_cast<int>(m.joint_names_.size());
    m.joint_names_.push_back(j.name);
    const bool has_limits = j.limits && j.type != urdf::Joint::CONTINUOUS;
    if (has_limits && !(j.limits->lower < j.limits->upper))
      throw ConfigError("joint '" + j.name + "': <limit lower> must be below upper", jmark);
    m.urdf_lower_.push_back(has_limits ? j.limits->lower : -M_PI);
    m.urdf_upper_.push_back(has_limits ? j.limits->upper : M_PI);
    m.urdf_velocity_.push_back(j.limits && j.limits->velocity > 0 ? j.limits->velocity : 0.0);
    m.urdf_effort_.push_back(j.limits && j.limits->effort > 0
                                 ? j.limits->effort
                                 : std::numeric_limits<double>::infinity());
  }

  static void read_collisions(Link& link, const urdf::Link& l, const UrdfLinkScan& ls,
                              const std::string& origin, const std::vector<fs::path>& roots) {
    const SourceMark lmark{origin, ls.line, 0};
    if (l.collision_array.size() != ls.collisions.size())
      throw ConfigError("link '" + l.name + "': urdfdom kept " +
                            std::to_string(l.collision_array.size()) + " of " +
                            std::to_string(ls.collisions.size()) + " <collision> elements",
                        lmark);
    for (std::size_t k = 0; k < l.collision_array.size(); ++k) {
      const auto& c = l.collision_array[k];
      const detail::UrdfCollisionElement& e = ls.collisions[k];
      const std::string what = "link '" + l.name + "' " + e.label;
      if (!c || !c->geometry)
        throw ConfigError(what + ": urdfdom kept no geometry", {origin, e.line, 0});
      CollisionGeometry g;
      g.name = c->name.empty() ? l.name + "/" + std::to_string(k) : c->name;
      g.X_LG = to_pose(c->origin);
      g.shape = read_shape(*c->geometry, what, {origin, e.shape_line, 0}, roots);
      try {
        g.shape.check();
      } catch (const std::exception& ex) {
        throw ConfigError(what + ": " + ex.what(), {origin, e.line, 0});
      }
      link.collision.push_back(std::move(g));
    }
  }

  static Shape read_shape(const urdf::Geometry& geometry, const std::string& what,
                          const SourceMark& mark, const std::vector<fs::path>& roots) {
    Shape s;
    switch (geometry.type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(geometry);
        s.type = ShapeType::kBox;
        s.size = {b.dim.x, b.dim.y, b.dim.z};
        return s;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cy = static_cast<const urdf::Cylinder&>(geometry);
        s.type = ShapeType::kCylinder;
        s.radius = cy.radius;
        s.length = cy.length;
        return s;
      }
      case urdf::Geometry::SPHERE:
        s.type = ShapeType::kSphere;
        s.radius = static_cast<const urdf::Sphere&>(geometry).radius;
        return s;
      case urdf::Geometry::MESH: {
        const auto& me = static_cast<const urdf::Mesh&>(geometry);
        s.type = ShapeType::kMesh;
        s.file = resolve_mesh(me.filename, mark, what, roots);
        s.scale = {me.scale.x, me.scale.y, me.scale.z};
        return s;
      }
    }
    throw ConfigError(what + ": unsupported collision geometry", mark);
  }

  static void read_inertial(Link& link, const urdf::Link& l, const std::string& origin) {
    if (!l.inertial) return;
    const auto& in = *l.inertial;
    if (!(in.mass >= 0) || !std::isfinite(in.mass))
      throw ConfigError("link '" + l.name + "' has a negative or non-finite mass",
                        {origin, link.urdf_line, 0});
    link.inertial.present = true;
    link.inertial.mass_kg = in.mass;
    const Pose X_LC = to_pose(in.origin);
    link.inertial.com_L = X_LC.p;
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    link.inertial.inertia_com = X_LC.R * I * X_LC.R.transpose();
  }

  /// Links with <visual> need <collision> unless listed; listed names must be links without
  /// collision geometry; a robot without any collision geometry needs every link listed.
  static void check_integrity(const RobotModel& m, const UrdfScan& scan, const std::string& origin,
                              const CollisionPolicy& policy) {
    for (const ConfiguredLink& a : policy.allowed) {
      const int i = m.link_index(a.name);
      if (i < 0)
        throw ConfigError("'" + a.name + "' is not a link of " + origin, a.mark, a.key_path);
      if (!m.links_[static_cast<std::size_t>(i)].collision.empty())
        throw ConfigError("link '" + a.name + "' has collision geometry: remove it from the list",
                          a.mark, a.key_path);
    }
    for (const Link& l : m.links_) {
      const UrdfLinkScan* ls = scan.link(l.name);
      if (l.collision.empty() && ls->visual_line > 0 && !is_listed(policy.allowed, l.name))
        throw ConfigError("link '" + l.name +
                              "' has <visual> but no <collision> geometry, so collision checking "
                              "would not see it; add a <collision> element, or list the link in "
                              "robot.allow_links_without_collision if that is intended",
                          {origin, ls->visual_line, 0});
    }
    if (!policy.require_geometry || m.num_collision_bodies() > 0) return;
    for (const Link& l : m.links_)
      if (!is_listed(policy.allowed, l.name))
        throw ConfigError("robot '" + m.name_ +
                              "' has no collision geometry at all, so every motion would be "
                              "collision-free; add <collision> elements, or list every link (" +
                              std::to_string(m.num_links()) +
                              ") in robot.allow_links_without_collision if that is intended",
                          {origin, 0, 0});
  }

  /// Adjacent links never count as collisions: links rigidly attached through fixed joints form
  /// one body; all pairs within a body and between a body and its parent body are allowed.
  /// O(n^2) pairs with O(1) tests (parents precede children, so bodies are found in one pass).
  static void allow_adjacent(RobotModel& m) {
    const auto n = m.links_.size();
    std::vector<int> body(n), body_parent(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      const Link& l = m.links_[i];
      body[i] = l.parent >= 0 && l.dof_index < 0 ? body[static_cast<std::size_t>(l.parent)]
                                                 : static_cast<int>(i);
      if (l.parent >= 0 && l.dof_index >= 0)
        body_parent[i] = body[static_cast<std::size_t>(l.parent)];
    }
    m.acm_.clear();
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b) {
        const int ra = body[a], rb = body[b];
        if (ra == rb || body_parent[static_cast<std::size_t>(ra)] == rb ||
            body_parent[static_cast<std::size_t>(rb)] == ra)
          m.acm_.emplace_back(static_cast<int>(a), static_cast<int>(b));
      }
  }

  static std::vector<int> group_links(const RobotModel& m, const tinyxml2::XMLElement& g,
                                      const char* name,
                                      const std::unordered_map<std::string, int>& link_of_joint,
                                      const std::string& file) {
    std::vector<int> links;
    auto need_link = [&](const char* link, const tinyxml2::XMLElement* at) {
      const int i = link == nullptr ? -1 : m.link_index(link);
      if (i < 0)
        throw ConfigError(
            std::string("group '") + name + "' names unknown link '" + (link ? link : "") + "'",
            {file, at->GetLineNum(), 0});
      return i;
    };
    for (const auto* c = g.FirstChildElement("chain"); c != nullptr;
         c = c->NextSiblingElement("chain")) {
      const int base = need_link(c->Attribute("base_link"), c);
      std::vector<int> chain;
      for (int i = need_link(c->Attribute("tip_link"), c); i >= 0 && i != base;
           i = m.links_[static_cast<std::size_t>(i)].parent)
        chain.push_back(i);
      chain.push_back(base);
      links.insert(links.end(), chain.rbegin(), chain.rend());
    }
    for (const auto* l = g.FirstChildElement("link"); l != nullptr;
         l = l->NextSiblingElement("link"))
      links.push_back(need_link(l->Attribute("name"), l));
    for (const auto* j = g.FirstChildElement("joint"); j != nullptr;
         j = j->NextSiblingElement("joint")) {
      const char* jn = j->Attribute("name");
      const auto it = jn == nullptr ? link_of_joint.end() : link_of_joint.find(jn);
      if (it == link_of_joint.end() || jn[0] == '\0')
        throw ConfigError(
            std::string("group '") + name + "' names unknown joint '" + (jn ? jn : "") + "'",
            {file, j->GetLineNum(), 0});
      links.push_back(it->second);
    }
    std::sort(links.begin(), links.end());
    links.erase(std::unique(links.begin(), links.end()), links.end());
    return links;
  }

  /// The mesh file a collision URI names; a mesh that is not found, or is not a readable regular
  /// file, is a ConfigError at the URDF line listing every path tried (visual meshes are never
  /// read).
  static std::string resolve_mesh(const std::string& uri, const SourceMark& mark,
                                  const std::string& what, const std::vector<fs::path>& roots) {
    std::vector<fs::path> tried;
    std::string rest = uri;
    bool package = false;
    if (rest.rfind("package://", 0) == 0) {
      rest = rest.substr(10);
      package = true;
    } else if (rest.rfind("file://", 0) == 0) {
      rest = rest.substr(7);
    }
    auto found = [&](const fs::path& candidate) {
      tried.push_back(candidate);
      std::error_code ec;
      if (!fs::exists(candidate, ec)) return false;
      try {
        check_model_file(candidate, "collision mesh");
      } catch (const ConfigError& e) {
        throw ConfigError(what + ": " + e.detail() + ": " + candidate.string(), mark);
      }
      return true;
    };
    for (const auto& b : mesh_bases(rest, package, mark.file, roots)) {
      fs::path candidate = (b / rest).lexically_normal();
      if (found(candidate)) return candidate.string();
      if (package) {  // package://NAME/rest where the root *is* the package NAME
        const auto slash = rest.find('/');
        if (slash != std::string::npos && b.filename() == rest.substr(0, slash)) {
          candidate = (b / rest.substr(slash + 1)).lexically_normal();
          if (found(candidate)) return candidate.string();
        }
      }
    }
    std::string list;
    for (const auto& t : tried) list += "\n  " + t.string();
    if (tried.empty()) list = " (none: give robot.package_paths or RECEDE_PACKAGE_PATH)";
    throw ConfigError(what + ": collision mesh '" + uri + "' not found; paths tried:" + list +
                          "\n(set robot.package_paths or RECEDE_PACKAGE_PATH)",
                      mark);
  }

  static std::vector<fs::path> mesh_bases(const std::string& rest, bool package,
                                          const std::string& origin,
                                          const std::vector<fs::path>& roots) {
    std::vector<fs::path> bases;
    if (!package && fs::path(rest).is_absolute()) {
      bases.emplace_back("/");  // an absolute path is tried as it is
      return bases;
    }
    if (!origin.empty() && origin.front() != '<') bases.push_back(fs::path(origin).parent_path());
    for (const auto& r : roots) bases.push_back(r);
    return bases;
  }
};

RobotModel RobotModel::from_urdf_string(const std::string& urdf, const std::string& origin,
                                        const JointLimits* limits) {
  const std::vector<ConfiguredLink> none;
  RobotModel m = UrdfLoader::parse(urdf, origin, package_roots({}), {none, false});
  if (limits != nullptr) {
    m.set_limits(*limits);
  } else {
    UrdfLoader::use_urdf_limits(m);
  }
  return m;
}

RobotModel RobotModel::load(const RobotLoadOptions& options) {
  if (options.limits.empty()) {
    const RobotModel m = UrdfLoader::from_file(options);
    for (int i = 0; i < m.dof(); ++i)
      if (!(m.urdf_velocity_[static_cast<std::size_t>(i)] > 0))
        throw ConfigError("joint '" + m.joint_names_[static_cast<std::size_t>(i)] +
                              "' has no velocity limit and no limits file was given",
                          {options.urdf.string(), 0, 0});
    throw ConfigError(
        "no limits file given: URDF has no acceleration or jerk limits (robot.limits)",
        {options.urdf.string(), 0, 0});
  }
  return load_geometry(options);
}

RobotModel RobotModel::load_geometry(const RobotLoadOptions& options) {
  RobotModel m = UrdfLoader::from_file(options);
  if (options.limits.empty()) {
    UrdfLoader::use_urdf_limits(m);
  } else {
    UrdfLoader::apply_limits_file(m, options.limits);
  }
  if (!options.srdf.empty()) m.apply_srdf(options.srdf);
  return m;
}

void RobotModel::apply_srdf(const fs::path& srdf) {
  const std::string text = detail::read_model_file(srdf, "SRDF");
  const std::string file = srdf.string();
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
    throw ConfigError(std::string("SRDF is not well-formed XML: ") + doc.ErrorStr(),
                      {file, doc.ErrorLineNum(), 0});
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw ConfigError("SRDF has no <robot> element", {file, 1, 0});
  UrdfLoader::srdf_disabled_pairs(*this, *robot, file);
  UrdfLoader::srdf_groups(*this, *robot, file);
  UrdfLoader::srdf_named_states(*this, *robot, file);
  std::sort(acm_.begin(), acm_.end());
  acm_.erase(std::unique(acm_.begin(), acm_.end()), acm_.end());
}

}  // namespace recede
