// Trajectory CSV bytes -> Trajectory (read_trajectory_csv on a private temporary file, as
// `recede validate-trajectory` reads it for the 7-joint Panda), then the limit check of every
// sample against the Panda's limits. Only recede::Error may escape the reader.
#include <cstddef>
#include <cstdint>
#include <string>

#include <recede/error.hpp>
#include <recede/robot_model.hpp>
#include <recede/trajectory.hpp>
#include <recede/validator.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const recede::fuzz::TempFile file(data, size, ".csv");
  try {
    const recede::Trajectory traj =
        recede::read_trajectory_csv(file.path(), recede::fuzz::panda().dof());
    std::string what;
    for (const recede::TrajectorySample& s : traj)
      (void)recede::limit_violation(s, recede::fuzz::panda().limits(), &what);
  } catch (const recede::Error&) {
  }
  return 0;
}
