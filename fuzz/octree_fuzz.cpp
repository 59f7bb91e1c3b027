// OctoMap bytes -> OcTree (load_octree on a private temporary file; the format comes from the
// header, so one suffix serves .bt and .ot), then its occupied leaves. Only recede::Error may
// escape the reader.
#include <cstddef>
#include <cstdint>

#include <recede/error.hpp>
#include <recede/octomap/octree_io.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const recede::fuzz::TempFile file(data, size, ".bt");
  try {
    const auto tree = recede::collision::load_octree(file.path());
    (void)recede::collision::occupied_leaves(*tree, 0.5);
  } catch (const recede::Error&) {
  }
  return 0;
}
