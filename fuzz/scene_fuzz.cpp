// Scene file text -> Scene (load_scene_file on a private temporary file: the map checks, then
// parse_obstacles), then every obstacle's pose and speed bound at a few times (moving obstacles'
// interpolation). Only recede::Error may escape the reader.
#include <cstddef>
#include <cstdint>

#include <recede/error.hpp>
#include <recede/scene.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const recede::fuzz::TempFile file(data, size, ".yaml");
  try {
    const recede::Scene scene = recede::load_scene_file(file.path());
    for (double t : {0.0, 0.37, 1.5, 1e3}) (void)scene.poses_at(t);
    for (const recede::Obstacle& o : scene.obstacles()) (void)o.max_speed_m_s();
  } catch (const recede::Error&) {
  }
  return 0;
}
