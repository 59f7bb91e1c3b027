#pragma once
// The parameters the OctoMap scene sources share (octomap, pointcloud_octomap, pointcloud_stream):
// the pose of the octree / cloud frame in the robot base frame, and the point-cloud-to-octree
// options. One schema and one reader each, so the three plugins name and check them alike.
#include <string>

#include <recede/octomap/octree_io.hpp>
#include <recede/params.hpp>
#include <recede/registry.hpp>
#include <recede/types.hpp>

namespace recede::collision {

/// Adds `position` [m] and `orientation_xyzw` (unit quaternion) of `frame` ("octree frame",
/// "cloud frame") in the robot base frame.
void add_frame_pose_params(ParamSchema& schema, const std::string& frame);
/// The pose from those parameters; Params::fail (ConfigError) on a bad quaternion.
Pose read_frame_pose(const Params& params);

/// Adds `resolution_m`, `sensor_origin` [m, cloud frame] and `max_range_m`.
void add_cloud_octree_params(ParamSchema& schema);
/// The options from those parameters; Params::fail when resolution_m <= 0.
PointCloudOctreeOptions read_cloud_octree_options(const Params& params);

/// The output path parameter `key` (a file ending in .bt/.ot when `file`, else a folder),
/// normalized; Params::fail when it leads out of the run's output folder ("..") or is absolute
/// without the user's permission (OutputPolicy::allow_absolute).
std::filesystem::path checked_output_param(const Params& params, const std::string& key, bool file);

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
