// Point cloud bytes -> points (read_point_cloud on a private temporary file: .ply when the input
// starts with "ply", .xyz otherwise), then a coarse octree from a small cloud as the
// pointcloud_octomap source builds it. recede::Error may escape the reader, and
// std::invalid_argument (documented) octree_from_point_cloud.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <recede/error.hpp>
#include <recede/octomap/octree_io.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool ply = size >= 3 && std::memcmp(data, "ply", 3) == 0;
  const recede::fuzz::TempFile file(data, size, ply ? ".ply" : ".xyz");
  try {
    const auto points = recede::collision::read_point_cloud(file.path());
    if (points.size() <= 64) {
      recede::collision::PointCloudOctreeOptions o;
      o.resolution_m = 0.1;
      o.max_range_m = 2.0;
      (void)recede::collision::octree_from_point_cloud(points, o);
    }
  } catch (const recede::Error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
