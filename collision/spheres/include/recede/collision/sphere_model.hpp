#pragma once
// SphereModel: a robot approximated by spheres per link, centres in the LINK frame [m]. File
// format (YAML, written by `recede spherize`):
//   links: {panda_link1: [{center: [x, y, z], radius: r}, ...], ...}
// (optional keys: schema, source, sphere_count). Values only; no FCL/Eigen-Dense types.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <recede/error.hpp>

namespace recede {
class RobotModel;
}

namespace recede::collision {

struct Sphere {
  Eigen::Vector3d center_L = Eigen::Vector3d::Zero();  ///< in the link frame [m]
  double radius_m = 0.0;
};

struct LinkSphereSet {
  std::string link;
  std::vector<Sphere> spheres;
  SourceMark mark;  ///< where the link's entry is in the file (for errors)
};

struct SphereModel {
  std::vector<LinkSphereSet> links;
  int sphere_count() const;
};

/// Reads a sphere model. Throws ConfigError (file:line, key) on a missing or malformed file, a
/// non-finite value or a radius <= 0.
SphereModel load_sphere_model(const std::filesystem::path& file);

/// Throws ConfigError naming the link (and its position in the file) when the model names a link
/// the robot does not have, or names a link twice.
void check_sphere_model(const SphereModel& model, const RobotModel& robot);

/// YAML text of the model; `header` lines are written as comments first. Centres are written
/// rounded to 1e-6 m and radii rounded UP (plus 1e-6 m), so the written model still covers what
/// the in-memory one covers.
std::string to_yaml(const SphereModel& model, const std::vector<std::string>& header = {});

}  // namespace recede::collision
