#include "recede/octomap/scene_params.hpp"

#include <algorithm>
#include <exception>

#include <recede/error.hpp>

namespace recede::collision {

ParamBinding<FramePoseParams> frame_pose_binding(const std::string& frame) {
  return ParamBinding<FramePoseParams>()
      .reals("position", &FramePoseParams::position, "m", -1e3, 1e3,
             frame + " origin in the robot base frame", 3)
      .reals("orientation_xyzw", &FramePoseParams::orientation_xyzw, "", -1, 1,
             frame + " orientation (quaternion)", 4);
}

Pose frame_pose(const FramePoseParams& pose, const Params& params) {
  const auto& x = pose.position;
  const auto& r = pose.orientation_xyzw;
  try {
    return Pose::from_position_quaternion({x[0], x[1], x[2]}, r[0], r[1], r[2], r[3]);
  } catch (const std::exception& e) {
    params.fail("orientation_xyzw", e.what());
  }
}

ParamBinding<CloudOctreeParams> cloud_octree_binding() {
  using O = CloudOctreeParams;
  return ParamBinding<O>()
      .real("resolution_m", &O::resolution_m, "m", 1e-4, 10.0, "octree leaf size (must be > 0)")
      .reals("sensor_origin", &O::sensor_origin, "m", -1e3, 1e3,
             "ray start for free-space carving, in the cloud frame", 3)
      .real("max_range_m", &O::max_range_m, "m", -1.0, 1e3,
            "truncate rays longer than this (<= 0: unlimited)");
}

PointCloudOctreeOptions cloud_octree_options(const CloudOctreeParams& cloud, const Params& params) {
  PointCloudOctreeOptions o;
  o.resolution_m = cloud.resolution_m;
  if (!(o.resolution_m > 0)) params.fail("resolution_m", "resolution_m must be > 0");
  const auto& so = cloud.sensor_origin;
  o.sensor_origin = {so[0], so[1], so[2]};
  o.max_range_m = cloud.max_range_m;
  return o;
}

namespace {

namespace fs = std::filesystem;

/// True when `p` lies inside `dir`, both made canonical as far as they exist (a symlink out of
/// the folder counts as outside).
bool inside(const fs::path& p, const fs::path& dir) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(p, ec);
  const fs::path b = fs::weakly_canonical(dir, ec);
  const auto mismatch = std::mismatch(b.begin(), b.end(), a.begin(), a.end());
  return mismatch.first == b.end();
}

}  // namespace

fs::path checked_output_param(const Params& params, const std::string& key, const std::string& text,
                              bool file) {
  const fs::path output = fs::path(text).lexically_normal();
  if (output.empty()) return output;
  if (file && output.extension() != ".bt" && output.extension() != ".ot")
    params.fail(key, key + " must end in .bt or .ot");
  if (output.is_absolute()) {
    if (!Registry::instance().output_policy().allow_absolute)
      params.fail(key, "'" + output.string() +
                           "' is an absolute path: plugins write under the run's output folder "
                           "(give a relative path), or anywhere with --allow-absolute-output or "
                           "RECEDE_ALLOW_ABSOLUTE_OUTPUT=1");
    return output;
  }
  if (*output.begin() == "..")
    params.fail(key, "'" + text +
                         "' leads out of the run's output folder (relative paths are resolved "
                         "under it)");
  return output;
}

fs::path resolve_output(const OutputPolicy& policy, const fs::path& requested,
                        const fs::path& fallback, const std::string& temp_prefix) {
  if (requested.is_absolute()) return requested;
  const fs::path rel = requested.empty() ? fallback : requested;
  if (!policy.out_dir.empty()) {
    const fs::path p = (policy.out_dir / rel).lexically_normal();
    // The folder it goes into must be inside (a file there is replaced, never followed).
    if (!inside(p.parent_path(), policy.out_dir))
      throw ConfigError(
          "output '" + rel.string() + "' leads out of the run's output folder (a symlink?)",
          {p.string(), 0, 0});
    return p;
  }
  if (policy.dry_run) return {};
  // Directly in the private folder (mode 0700), not in a subfolder of the default's.
  return make_private_dir(temp_prefix) / (requested.empty() ? fallback.filename() : requested);
}

}  // namespace recede::collision
