#include "urdf_scan.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <tinyxml2.h>

#include <recede/error.hpp>
#include <recede/robot_model.hpp>

namespace recede::detail {

namespace {

using tinyxml2::XMLElement;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

int count_children(const XMLElement& parent, const char* name) {
  int n = 0;
  for (const XMLElement* e = parent.FirstChildElement(name); e != nullptr;
       e = e->NextSiblingElement(name))
    ++n;
  return n;
}

/// Throws unless attribute `attr` of `e` holds exactly `count` finite numbers, each > 0 when
/// `positive`; a missing attribute is an error only when `required`.
void check_numbers(const XMLElement& e, const char* attr, std::size_t count, bool positive,
                   bool required, const std::string& what, const std::string& origin) {
  const char* value = e.Attribute(attr);
  const SourceMark mark{origin, e.GetLineNum(), 0};
  if (value == nullptr) {
    if (!required) return;
    throw ConfigError(what + ": <" + e.Name() + "> has no '" + attr + "' attribute", mark);
  }
  const std::vector<double> v = parse_finite_numbers(value);
  bool ok = v.size() == count;
  for (double x : v) ok = ok && (!positive || x > 0.0);
  if (!ok)
    throw ConfigError(what + ": <" + e.Name() + " " + attr + "=\"" + value + "\"> must be " +
                          std::to_string(count) + (positive ? " positive" : "") + " finite number" +
                          (count == 1 ? "" : "s"),
                      mark);
}

/// The one shape element of a <geometry>, checked as urdfdom would read it (and stricter: NaN,
/// infinite, zero or negative sizes, and extra shapes are errors).
const XMLElement& check_shape(const XMLElement& geometry, const std::string& what,
                              const std::string& origin) {
  const XMLElement* shape = geometry.FirstChildElement();
  const SourceMark mark{origin, geometry.GetLineNum(), 0};
  if (shape == nullptr) throw ConfigError(what + ": <geometry> has no shape element", mark);
  if (shape->NextSiblingElement() != nullptr)
    throw ConfigError(what + ": <geometry> has more than one shape (urdfdom reads only the first)",
                      {origin, shape->NextSiblingElement()->GetLineNum(), 0});
  const std::string type = shape->Name();
  if (type == "box") {
    check_numbers(*shape, "size", 3, true, true, what, origin);
  } else if (type == "cylinder") {
    check_numbers(*shape, "radius", 1, true, true, what, origin);
    check_numbers(*shape, "length", 1, true, true, what, origin);
  } else if (type == "sphere") {
    check_numbers(*shape, "radius", 1, true, true, what, origin);
  } else if (type == "mesh") {
    const char* file = shape->Attribute("filename");
    if (file == nullptr || *file == '\0')
      throw ConfigError(what + ": <mesh> needs a non-empty 'filename'",
                        {origin, shape->GetLineNum(), 0});
    check_numbers(*shape, "scale", 3, true, false, what, origin);
  } else {
    throw ConfigError(what + ": unknown shape <" + type +
                          "> (URDF collision shapes: box, cylinder, sphere, mesh)",
                      {origin, shape->GetLineNum(), 0});
  }
  return *shape;
}

UrdfCollisionElement check_collision(const XMLElement& c, const std::string& link, int index,
                                     const std::string& origin) {
  UrdfCollisionElement out;
  const char* name = c.Attribute("name");
  out.label = name != nullptr && *name != '\0' ? "collision '" + std::string(name) + "'"
                                               : "collision #" + std::to_string(index);
  out.line = c.GetLineNum();
  const std::string what = "link '" + link + "' " + out.label;
  const SourceMark mark{origin, out.line, 0};
  if (count_children(c, "origin") > 1) throw ConfigError(what + ": more than one <origin>", mark);
  if (const XMLElement* o = c.FirstChildElement("origin")) {
    check_numbers(*o, "xyz", 3, false, false, what, origin);
    check_numbers(*o, "rpy", 3, false, false, what, origin);
  }
  const int geometries = count_children(c, "geometry");
  if (geometries != 1)
    throw ConfigError(what + (geometries == 0 ? ": no <geometry>" : ": more than one <geometry>"),
                      mark);
  out.shape_line = check_shape(*c.FirstChildElement("geometry"), what, origin).GetLineNum();
  return out;
}

UrdfLinkScan scan_link(const XMLElement& e, const std::string& origin) {
  UrdfLinkScan link;
  const char* name = e.Attribute("name");
  if (name == nullptr || *name == '\0')
    throw ConfigError("<link> without a name", {origin, e.GetLineNum(), 0});
  link.name = name;
  link.line = e.GetLineNum();
  if (const XMLElement* v = e.FirstChildElement("visual")) link.visual_line = v->GetLineNum();
  int index = 0;
  for (const XMLElement* c = e.FirstChildElement("collision"); c != nullptr;
       c = c->NextSiblingElement("collision"))
    link.collisions.push_back(check_collision(*c, link.name, ++index, origin));
  return link;
}

void check_counts(const XMLElement& robot, const std::string& origin) {
  const int links = count_children(robot, "link"), joints = count_children(robot, "joint");
  const SourceMark mark{origin, robot.GetLineNum(), 0};
  if (links > kMaxLinks)
    throw ConfigError("URDF has " + std::to_string(links) + " links; recede reads at most " +
                          std::to_string(kMaxLinks),
                      mark);
  if (joints > kMaxJoints)
    throw ConfigError("URDF has " + std::to_string(joints) + " joints; recede reads at most " +
                          std::to_string(kMaxJoints),
                      mark);
}

const char* link_attribute(const XMLElement& joint, const char* element) {
  const XMLElement* e = joint.FirstChildElement(element);
  return e == nullptr ? nullptr : e->Attribute("link");
}

// The joints must form a tree over the links: no joint whose child is its own parent, no link
// with two parent joints, no cycle. urdfdom builds shared_ptr cycles for such input and leaks them
// when it then rejects the tree, so they are refused here with the joint's line.
void check_joint_tree(const XMLElement& robot, const UrdfScan& scan, const std::string& origin) {
  std::unordered_map<std::string, std::string> parent_of;  // child link -> parent link
  for (const XMLElement* e = robot.FirstChildElement("joint"); e != nullptr;
       e = e->NextSiblingElement("joint")) {
    const char* parent = link_attribute(*e, "parent");
    const char* child = link_attribute(*e, "child");
    if (parent == nullptr || child == nullptr) continue;  // urdfdom reports these without leaking
    const char* name = e->Attribute("name");
    const std::string joint = name == nullptr ? "joint" : "joint '" + std::string(name) + "'";
    const SourceMark mark{origin, e->GetLineNum(), 0};
    if (std::string_view(parent) == child)
      throw ConfigError(joint + ": its child link '" + child + "' is also its parent", mark);
    if (!parent_of.emplace(child, parent).second)
      throw ConfigError(joint + ": link '" + std::string(child) +
                            "' already has a parent joint; the joints must form a tree",
                        mark);
  }
  // Each link's chain of parents must end at a root; a chain longer than the link count loops.
  std::unordered_map<std::string, int> state;  // 1: on the current chain, 2: reaches a root
  for (const auto& [start, unused] : parent_of) {
    std::vector<std::string> chain;
    std::string link = start;
    while (true) {
      const int s = state[link];
      if (s == 2) break;
      if (s == 1)
        throw ConfigError("the joints form a cycle through link '" + link + "'",
                          {origin, scan.link_line(link), 0});
      state[link] = 1;
      chain.push_back(link);
      const auto it = parent_of.find(link);
      if (it == parent_of.end()) break;
      link = it->second;
    }
    for (const std::string& l : chain) state[l] = 2;
  }
}

}  // namespace

std::vector<double> parse_finite_numbers(std::string_view text) {
  std::vector<double> out;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && is_space(text[i])) ++i;
    if (i == text.size()) break;
    std::size_t end = i;
    while (end < text.size() && !is_space(text[end])) ++end;
    std::string_view token = text.substr(i, end - i);
    if (token.size() > 1 && token.front() == '+') token.remove_prefix(1);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(v)) return {};
    out.push_back(v);
    i = end;
  }
  return out;
}

const UrdfLinkScan* UrdfScan::link(std::string_view name) const {
  const auto it = link_index.find(std::string(name));
  return it == link_index.end() ? nullptr : &links[static_cast<std::size_t>(it->second)];
}

int UrdfScan::link_line(std::string_view name) const {
  const UrdfLinkScan* l = link(name);
  return l == nullptr ? 0 : l->line;
}

int UrdfScan::joint_line_of(std::string_view name) const {
  const auto it = joint_line.find(std::string(name));
  return it == joint_line.end() ? 0 : it->second;
}

UrdfScan scan_urdf(const std::string& text, const std::string& origin) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
    throw ConfigError(std::string("URDF is not well-formed XML: ") + doc.ErrorStr(),
                      {origin, doc.ErrorLineNum(), 0});
  const XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) throw ConfigError("URDF has no <robot> element", {origin, 1, 0});
  check_counts(*robot, origin);
  UrdfScan scan;
  for (const XMLElement* e = robot->FirstChildElement("link"); e != nullptr;
       e = e->NextSiblingElement("link")) {
    UrdfLinkScan link = scan_link(*e, origin);
    const int index = static_cast<int>(scan.links.size());
    if (!scan.link_index.emplace(link.name, index).second)
      throw ConfigError("link '" + link.name + "' is defined twice (first at line " +
                            std::to_string(scan.link_line(link.name)) + ")",
                        {origin, link.line, 0});
    scan.links.push_back(std::move(link));
  }
  for (const XMLElement* e = robot->FirstChildElement("joint"); e != nullptr;
       e = e->NextSiblingElement("joint"))
    if (const char* name = e->Attribute("name")) scan.joint_line.emplace(name, e->GetLineNum());
  check_joint_tree(*robot, scan, origin);
  return scan;
}

}  // namespace recede::detail
