// MotionBenchMaker problem text -> mbm::Problem (load_problem on a private temporary file), its
// Scene and the start and goal reordered into the Panda's joint order. Only recede::Error may
// escape the reader.
#include <cstddef>
#include <cstdint>

#include <recede/error.hpp>
#include <recede/mbm/problem.hpp>
#include <recede/robot_model.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const recede::fuzz::TempFile file(data, size, ".yaml");
  try {
    const recede::mbm::Problem p = recede::mbm::load_problem(file.path());
    const recede::Scene scene = recede::mbm::problem_scene(p);
    (void)scene.poses_at(0.0);
    (void)recede::mbm::to_robot_order(p, p.start, recede::fuzz::panda());
    (void)recede::mbm::to_robot_order(p, p.goal, recede::fuzz::panda());
  } catch (const recede::Error&) {
  }
  return 0;
}
