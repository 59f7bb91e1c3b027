// The only urdfdom and tinyxml2 includes in recede: URDF and SRDF parsing.
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <tinyxml2.h>

#include <urdf_parser/urdf_parser.h>

#include <recede/config.hpp>
#include <recede/robot_model.hpp>

namespace recede {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError("cannot open file (does it exist?)", {file.string(), 0, 0});
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// 1-based line of the first occurrence of `needle` in `text` (0 if absent).
/// 1-based line of the first `needle` at or after line `from_line` (0 when absent).
int line_of_from(const std::string& text, int from_line, const std::string& needle) {
  std::size_t start = 0;
  for (int l = 1; l < from_line && start != std::string::npos; ++l) {
    start = text.find('\n', start);
    if (start != std::string::npos) ++start;
  }
  if (start == std::string::npos) return 0;
  const auto pos = text.find(needle, start);
  if (pos == std::string::npos) return 0;
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  if (pos == std::string::npos) return 0;
  return 1 +
         static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

Pose to_pose(const urdf::Pose& p) {
  double r = 0, pi = 0, y = 0;
  p.rotation.getRPY(r, pi, y);
  double qx = 0, qy = 0, qz = 0, qw = 1;
  p.rotation.getQuaternion(qx, qy, qz, qw);
  return Pose::from_position_quaternion({p.position.x, p.position.y, p.position.z}, qx, qy, qz, qw);
}

}  // namespace

class UrdfLoader {
 public:
  static RobotModel parse(const std::string& text, const std::string& origin,
                          const std::vector<fs::path>& roots) {
    // urdfdom prints its own diagnostics; we turn a null result into a positioned error.
    urdf::ModelInterfaceSharedPtr model;
    try {
      model = urdf::parseURDF(text);
    } catch (const std::exception& e) {
      throw ConfigError(std::string("URDF does not parse: ") + e.what(), {origin, 0, 0});
    }
    if (!model) {
      // Locate XML errors with tinyxml2 for a line number.
      tinyxml2::XMLDocument doc;
      if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
        throw ConfigError(std::string("URDF is not well-formed XML: ") + doc.ErrorStr(),
                          {origin, doc.ErrorLineNum(), 0});
      throw ConfigError("URDF does not parse (urdfdom rejected it; see its message above)",
                        {origin, 0, 0});
    }
    const urdf::LinkConstSharedPtr root = model->getRoot();
    if (!root) throw ConfigError("URDF has no root link", {origin, 0, 0});

    RobotModel m;
    m.name_ = model->getName();
    std::vector<double> lower, upper, velocity, effort;
    std::function<void(const urdf::LinkConstSharedPtr&, int)> visit =
        [&](const urdf::LinkConstSharedPtr& l, int parent) {
          Link link;
          link.name = l->name;
          link.parent = parent;
          link.urdf_line = line_of(text, "name=\"" + l->name + "\"");
          if (parent >= 0) {
            const urdf::JointConstSharedPtr& j = l->parent_joint;
            link.joint_name = j->name;
            link.X_PJ = to_pose(j->parent_to_joint_origin_transform);
            const SourceMark jmark{origin, line_of(text, "<joint name=\"" + j->name + "\""), 0};
            switch (j->type) {
              case urdf::Joint::FIXED:
                link.joint_type = JointType::kFixed;
                break;
              case urdf::Joint::REVOLUTE:
              case urdf::Joint::CONTINUOUS:
                link.joint_type = JointType::kRevolute;
                break;
              case urdf::Joint::PRISMATIC:
                link.joint_type = JointType::kPrismatic;
                break;
              default:
                throw ConfigError(
                    "joint '" + j->name +
                        "': only fixed, revolute, continuous and prismatic joints are "
                        "supported",
                    jmark);
            }
            if (j->mimic && link.joint_type != JointType::kFixed)
              throw ConfigError("joint '" + j->name + "': mimic joints are not supported", jmark);
            if (link.joint_type != JointType::kFixed) {
              Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
              const double n = axis.norm();
              if (!(n > 1e-9)) throw ConfigError("joint '" + j->name + "' has a zero axis", jmark);
              link.axis = axis / n;
              link.dof_index = static_cast<int>(m.joint_names_.size());
              m.joint_names_.push_back(j->name);
              const bool has_limits = j->limits && j->type != urdf::Joint::CONTINUOUS;
              lower.push_back(has_limits ? j->limits->lower : -M_PI);
              upper.push_back(has_limits ? j->limits->upper : M_PI);
              velocity.push_back(j->limits && j->limits->velocity > 0 ? j->limits->velocity : 0.0);
              effort.push_back(j->limits && j->limits->effort > 0
                                   ? j->limits->effort
                                   : std::numeric_limits<double>::infinity());
            }
          }
          int index = 0;
          for (const auto& c : l->collision_array) {
            if (!c || !c->geometry) continue;
            CollisionGeometry g;
            g.name = c->name.empty() ? l->name + "/" + std::to_string(index) : c->name;
            ++index;
            g.X_LG = to_pose(c->origin);
            const SourceMark lmark{origin, link.urdf_line, 0};
            switch (c->geometry->type) {
              case urdf::Geometry::BOX: {
                const auto& b = static_cast<const urdf::Box&>(*c->geometry);
                g.shape.type = ShapeType::kBox;
                g.shape.size = {b.dim.x, b.dim.y, b.dim.z};
                break;
              }
              case urdf::Geometry::CYLINDER: {
                const auto& cy = static_cast<const urdf::Cylinder&>(*c->geometry);
                g.shape.type = ShapeType::kCylinder;
                g.shape.radius = cy.radius;
                g.shape.length = cy.length;
                break;
              }
              case urdf::Geometry::SPHERE: {
                g.shape.type = ShapeType::kSphere;
                g.shape.radius = static_cast<const urdf::Sphere&>(*c->geometry).radius;
                break;
              }
              case urdf::Geometry::MESH: {
                const auto& me = static_cast<const urdf::Mesh&>(*c->geometry);
                g.shape.type = ShapeType::kMesh;
                // The collision mesh's own line: the first <collision> after the link.
                const int cline = line_of_from(text, link.urdf_line, "<collision");
                const int mline = line_of_from(text, cline, me.filename);
                g.shape.file = resolve_mesh(me.filename, {origin, mline ? mline : link.urdf_line, 0},
                                            "link '" + l->name + "'", roots);
                g.shape.scale = {me.scale.x, me.scale.y, me.scale.z};
                break;
              }
              default:
                throw ConfigError("link '" + l->name + "': unsupported collision geometry", lmark);
            }
            try {
              g.shape.check();
            } catch (const std::exception& e) {
              throw ConfigError("link '" + l->name + "' collision '" + g.name + "': " + e.what(),
                                {origin, link.urdf_line, 0});
            }
            link.collision.push_back(std::move(g));
          }
          if (l->inertial) {
            const auto& in = *l->inertial;
            if (!(in.mass >= 0) || !std::isfinite(in.mass))
              throw ConfigError("link '" + l->name + "' has a negative or non-finite mass",
                                {origin, link.urdf_line, 0});
            link.inertial.present = true;
            link.inertial.mass_kg = in.mass;
            const Pose X_LC = to_pose(in.origin);
            link.inertial.com_L = X_LC.p;
            Eigen::Matrix3d I;
            I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
            link.inertial.inertia_com = X_LC.R * I * X_LC.R.transpose();
          }
          const int self = static_cast<int>(m.links_.size());
          m.links_.push_back(std::move(link));
          for (const auto& child : l->child_links) visit(child, self);
        };
    visit(root, -1);
    if (m.joint_names_.empty()) throw ConfigError("URDF has no movable joints", {origin, 0, 0});
    if (static_cast<int>(m.joint_names_.size()) > kMaxDof)
      throw ConfigError("URDF has " + std::to_string(m.joint_names_.size()) +
                            " movable joints; recede supports at most " + std::to_string(kMaxDof),
                        {origin, 0, 0});
    // Adjacent links (parent-child, and across chains of fixed joints) never count as collisions.
    for (int i = 0; i < m.num_links(); ++i) {
      const int p = m.links_[static_cast<std::size_t>(i)].parent;
      if (p >= 0) m.acm_.emplace_back(std::min(i, p), std::max(i, p));
    }
    // Links rigidly attached through fixed joints form one body: allow all pairs within it and
    // its neighbours' bodies.
    auto body_root = [&](int i) {
      while (m.links_[static_cast<std::size_t>(i)].parent >= 0 &&
             m.links_[static_cast<std::size_t>(i)].dof_index < 0)
        i = m.links_[static_cast<std::size_t>(i)].parent;
      return i;
    };
    for (int a = 0; a < m.num_links(); ++a)
      for (int b = a + 1; b < m.num_links(); ++b) {
        const int ra = body_root(a), rb = body_root(b);
        const int pa = m.links_[static_cast<std::size_t>(ra)].parent,
                  pb = m.links_[static_cast<std::size_t>(rb)].parent;
        const bool same = ra == rb;
        const bool neighbours =
            (pa >= 0 && body_root(pa) == rb) || (pb >= 0 && body_root(pb) == ra);
        if (same || neighbours) m.acm_.emplace_back(a, b);
      }
    std::sort(m.acm_.begin(), m.acm_.end());
    m.acm_.erase(std::unique(m.acm_.begin(), m.acm_.end()), m.acm_.end());
    m.urdf_lower_ = lower;
    m.urdf_upper_ = upper;
    m.urdf_velocity_ = velocity;
    m.urdf_effort_ = effort;
    return m;
  }

  /// The mesh file a collision URI names; a mesh that is not found is a ConfigError at the
  /// URDF line listing every path tried (visual meshes are never read).
  static std::string resolve_mesh(const std::string& uri, const SourceMark& mark,
                                  const std::string& what, const std::vector<fs::path>& roots) {
    const std::string& origin = mark.file;
    std::vector<fs::path> tried;
    std::string rest = uri;
    bool package = false;
    if (rest.rfind("package://", 0) == 0) {
      rest = rest.substr(10);
      package = true;
    } else if (rest.rfind("file://", 0) == 0) {
      rest = rest.substr(7);
    }
    std::vector<fs::path> bases;
    if (!package && fs::path(rest).is_absolute()) {
      bases.emplace_back("/");  // an absolute path is tried as it is
    } else {
      if (!origin.empty() && origin.front() != '<')
        bases.push_back(fs::path(origin).parent_path());
      for (const auto& r : roots) bases.push_back(r);
    }
    for (const auto& b : bases) {
      fs::path candidate = (b / rest).lexically_normal();
      tried.push_back(candidate);
      std::error_code ec;
      if (fs::exists(candidate, ec)) return candidate.string();
      if (package) {  // package://NAME/rest where the root *is* the package NAME
        const auto slash = rest.find('/');
        if (slash != std::string::npos && b.filename() == rest.substr(0, slash)) {
          candidate = (b / rest.substr(slash + 1)).lexically_normal();
          tried.push_back(candidate);
          if (fs::exists(candidate, ec)) return candidate.string();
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
};

namespace {
std::vector<fs::path> package_roots(const std::vector<fs::path>& given) {
  std::vector<fs::path> roots = given;
  if (const char* env = std::getenv("RECEDE_PACKAGE_PATH")) {
    std::string s(env);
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
}  // namespace

RobotModel RobotModel::from_urdf_string(const std::string& urdf, const std::string& origin,
                                        const JointLimits* limits) {
  RobotModel m = UrdfLoader::parse(urdf, origin, package_roots({}));
  if (limits != nullptr) {
    m.set_limits(*limits);
  } else {
    const int n = m.dof();
    JointVector lo(n), up(n), v(n), inf = JointVector::Constant(n, 1e9), e(n);
    for (int i = 0; i < n; ++i) {
      lo[i] = m.urdf_lower_[static_cast<std::size_t>(i)];
      up[i] = m.urdf_upper_[static_cast<std::size_t>(i)];
      v[i] = m.urdf_velocity_[static_cast<std::size_t>(i)] > 0
                 ? m.urdf_velocity_[static_cast<std::size_t>(i)]
                 : 1e9;
      e[i] = m.urdf_effort_[static_cast<std::size_t>(i)];
    }
    m.limits_ = JointLimits(lo, up, v, inf, inf, e);
  }
  return m;
}

RobotModel RobotModel::load(const RobotLoadOptions& options) {
  const std::string text = read_text(options.urdf);
  RobotModel m =
      UrdfLoader::parse(text, options.urdf.string(), package_roots(options.package_paths));
  m.urdf_path_ = options.urdf;
  if (!options.limits.empty()) {
    const ConfigNode doc = load_yaml_file(options.limits);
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
  } else {
    for (int i = 0; i < m.dof(); ++i)
      if (!(m.urdf_velocity_[static_cast<std::size_t>(i)] > 0))
        throw ConfigError("joint '" + m.joint_names_[static_cast<std::size_t>(i)] +
                              "' has no velocity limit and no limits file was given",
                          {options.urdf.string(), 0, 0});
    throw ConfigError(
        "no limits file given: URDF has no acceleration or jerk limits (robot.limits)",
        {options.urdf.string(), 0, 0});
  }
  if (!options.srdf.empty()) m.apply_srdf(options.srdf);
  return m;
}

void RobotModel::apply_srdf(const fs::path& srdf) {
  const std::string text = read_text(srdf);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
    throw ConfigError(std::string("SRDF is not well-formed XML: ") + doc.ErrorStr(),
                      {srdf.string(), doc.ErrorLineNum(), 0});
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw ConfigError("SRDF has no <robot> element", {srdf.string(), 1, 0});
  for (const auto* e = robot->FirstChildElement("disable_collisions"); e != nullptr;
       e = e->NextSiblingElement("disable_collisions")) {
    const char* l1 = e->Attribute("link1");
    const char* l2 = e->Attribute("link2");
    const SourceMark mark{srdf.string(), e->GetLineNum(), 0};
    if (l1 == nullptr || l2 == nullptr)
      throw ConfigError("disable_collisions needs link1 and link2", mark);
    const int a = link_index(l1), b = link_index(l2);
    if (a < 0 || b < 0)
      throw ConfigError(
          std::string("disable_collisions names unknown link '") + (a < 0 ? l1 : l2) + "'", mark);
    acm_.emplace_back(std::min(a, b), std::max(a, b));
  }
  for (const auto* g = robot->FirstChildElement("group"); g != nullptr; g = g->NextSiblingElement("group")) {
    const char* name = g->Attribute("name");
    const SourceMark mark{srdf.string(), g->GetLineNum(), 0};
    if (name == nullptr) throw ConfigError("<group> needs a name", mark);
    std::vector<int> links;
    auto need_link = [&](const char* link, const tinyxml2::XMLElement* at) {
      const int i = link == nullptr ? -1 : link_index(link);
      if (i < 0)
        throw ConfigError(std::string("group '") + name + "' names unknown link '" + (link ? link : "") + "'",
                          {srdf.string(), at->GetLineNum(), 0});
      return i;
    };
    for (const auto* c = g->FirstChildElement("chain"); c != nullptr; c = c->NextSiblingElement("chain")) {
      const int base = need_link(c->Attribute("base_link"), c);
      std::vector<int> chain;
      for (int i = need_link(c->Attribute("tip_link"), c); i >= 0 && i != base;
           i = links_[static_cast<std::size_t>(i)].parent)
        chain.push_back(i);
      chain.push_back(base);
      links.insert(links.end(), chain.rbegin(), chain.rend());
    }
    for (const auto* l = g->FirstChildElement("link"); l != nullptr; l = l->NextSiblingElement("link"))
      links.push_back(need_link(l->Attribute("name"), l));
    for (const auto* j = g->FirstChildElement("joint"); j != nullptr; j = j->NextSiblingElement("joint")) {
      const char* jn = j->Attribute("name");
      int found = -1;
      for (int i = 0; i < num_links(); ++i)
        if (jn != nullptr && links_[static_cast<std::size_t>(i)].joint_name == jn) found = i;
      if (found < 0)
        throw ConfigError(std::string("group '") + name + "' names unknown joint '" + (jn ? jn : "") + "'",
                          {srdf.string(), j->GetLineNum(), 0});
      links.push_back(found);
    }
    std::sort(links.begin(), links.end());
    links.erase(std::unique(links.begin(), links.end()), links.end());
    groups_.emplace_back(name, std::move(links));
  }
  for (const auto* e = robot->FirstChildElement("group_state"); e != nullptr;
       e = e->NextSiblingElement("group_state")) {
    const char* name = e->Attribute("name");
    if (name == nullptr) continue;
    JointVector q = JointVector::Zero(dof());
    int found = 0;
    for (const auto* j = e->FirstChildElement("joint"); j != nullptr;
         j = j->NextSiblingElement("joint")) {
      const char* jn = j->Attribute("name");
      double v = 0;
      if (jn == nullptr || j->QueryDoubleAttribute("value", &v) != tinyxml2::XML_SUCCESS) continue;
      const auto it = std::find(joint_names_.begin(), joint_names_.end(), jn);
      if (it == joint_names_.end()) continue;
      q[it - joint_names_.begin()] = v;
      ++found;
    }
    if (found == dof()) named_states_.emplace_back(name, q);
  }
  std::sort(acm_.begin(), acm_.end());
  acm_.erase(std::unique(acm_.begin(), acm_.end()), acm_.end());
}

}  // namespace recede
