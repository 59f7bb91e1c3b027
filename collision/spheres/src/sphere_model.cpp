#include "recede/collision/sphere_model.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include <recede/config.hpp>
#include <recede/robot_model.hpp>

namespace recede::collision {

int SphereModel::sphere_count() const {
  int n = 0;
  for (const auto& l : links) n += static_cast<int>(l.spheres.size());
  return n;
}

SphereModel load_sphere_model(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file))
    throw ConfigError("sphere model file not found: " + file.string(), {file.string(), 0, 0});
  const ConfigNode doc = load_yaml_file(file);
  if (!doc.is_map()) doc.fail("a sphere model must be a map with 'links:'");
  doc.require_keys_in({"schema", "source", "sphere_count", "links", "note"}, "a sphere model");
  const ConfigNode& links = doc.at("links");
  if (!links.is_map()) links.fail("'links' must be a map: link name -> list of spheres");
  SphereModel m;
  for (const auto& [name, list] : links.items()) {
    LinkSphereSet set;
    set.link = name;
    set.mark = list.mark();
    if (!list.is_sequence()) list.fail("link '" + name + "': expected a list of spheres");
    for (const ConfigNode& s : list.elements()) {
      if (!s.is_map()) s.fail("a sphere must be {center: [x, y, z], radius: r}");
      s.require_keys_in({"center", "radius"}, "a sphere");
      const std::vector<double> c = s.at("center").as_double_vector();
      if (c.size() != 3) s.at("center").fail("center must have 3 entries [m]");
      const double r = s.at("radius").as_double();
      if (!(r > 0.0))
        s.at("radius").fail("radius must be > 0 m (link '" + name + "', got " + std::to_string(r) +
                            ")");
      set.spheres.push_back({Eigen::Vector3d(c[0], c[1], c[2]), r});
    }
    m.links.push_back(std::move(set));
  }
  return m;
}

void check_sphere_model(const SphereModel& model, const RobotModel& robot) {
  std::set<std::string> seen;
  for (const auto& l : model.links) {
    if (robot.link_index(l.link) < 0) {
      std::vector<std::string> names;
      for (const auto& rl : robot.links()) names.push_back(rl.name);
      const std::string near = closest_match(l.link, names);
      throw ConfigError("sphere model names link '" + l.link + "' which robot '" + robot.name() +
                            "' does not have" +
                            (near.empty() ? "" : " (did you mean '" + near + "'?)"),
                        l.mark, "links." + l.link);
    }
    if (!seen.insert(l.link).second)
      throw ConfigError("sphere model names link '" + l.link + "' twice", l.mark,
                        "links." + l.link);
  }
}

std::string to_yaml(const SphereModel& model, const std::vector<std::string>& header) {
  std::ostringstream out;
  for (const auto& h : header) out << "# " << h << "\n";
  out << "schema: 1\n";
  out << "sphere_count: " << model.sphere_count() << "\n";
  out << "links:\n";
  char buf[256];
  for (const auto& l : model.links) {
    out << "  " << l.link << ":";
    if (l.spheres.empty()) {
      out << " []\n";
      continue;
    }
    out << "\n";
    for (const auto& s : l.spheres) {
      // Centre rounded to 1e-6 (moves it by <= 0.87e-6 m); radius rounded up with that slack.
      const double r = std::ceil((s.radius_m + 1e-6) * 1e6) / 1e6;
      std::snprintf(buf, sizeof(buf), "    - {center: [%.6f, %.6f, %.6f], radius: %.6f}\n",
                    s.center_L.x(), s.center_L.y(), s.center_L.z(), r);
      out << buf;
    }
  }
  return out.str();
}

}  // namespace recede::collision
