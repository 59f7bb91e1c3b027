#pragma once
// The parameters the OctoMap scene sources share (octomap, pointcloud_octomap, pointcloud_stream):
// the pose of the octree / cloud frame in the robot base frame, and the point-cloud-to-octree
// options. One binding and one conversion each, so the three plugins name and check them alike.
#include <filesystem>
#include <string>
#include <vector>

#include <recede/octomap/octree_io.hpp>
#include <recede/param_binding.hpp>
#include <recede/params.hpp>
#include <recede/registry.hpp>
#include <recede/types.hpp>

namespace recede::collision {

/// `position` [m] and `orientation_xyzw` (unit quaternion) of a frame in the robot base frame.
struct FramePoseParams {
  std::vector<double> position = {0, 0, 0};
  std::vector<double> orientation_xyzw = {0, 0, 0, 1};
};
/// Their declarations, documented for `frame` ("octree frame", "cloud frame").
ParamBinding<FramePoseParams> frame_pose_binding(const std::string& frame);
/// The pose; Params::fail (ConfigError) on a bad quaternion.
Pose frame_pose(const FramePoseParams& pose, const Params& params);

/// `resolution_m`, `sensor_origin` [m, cloud frame] and `max_range_m`.
struct CloudOctreeParams {
  double resolution_m = 0.02;
  std::vector<double> sensor_origin = {0, 0, 0};
  double max_range_m = -1.0;
};
ParamBinding<CloudOctreeParams> cloud_octree_binding();
/// The octree options; Params::fail when resolution_m <= 0.
PointCloudOctreeOptions cloud_octree_options(const CloudOctreeParams& cloud, const Params& params);

/// The output path parameter `key` with value `text` (a file ending in .bt/.ot when `file`, else a
/// folder), normalized; Params::fail when it leads out of the run's output folder ("..") or is
/// absolute without the user's permission (OutputPolicy::allow_absolute).
std::filesystem::path checked_output_param(const Params& params, const std::string& key,
                                           const std::string& text, bool file);

/// Where a plugin writes, after the Registry's OutputPolicy: an absolute `requested` as is; else
/// `requested` (`fallback` when empty) under the run's output folder, refused (ConfigError) when a
/// symlink leads it out; without an output folder, under a new private temporary folder
/// (`<temp>/<temp_prefix>XXXXXX`, `fallback`'s file name only); empty in a dry run without an
/// output folder.
std::filesystem::path resolve_output(const OutputPolicy& policy,
                                     const std::filesystem::path& requested,
                                     const std::filesystem::path& fallback,
                                     const std::string& temp_prefix);

}  // namespace recede::collision
