// SRDF text applied to the project's Panda (RobotModel::apply_srdf on a private temporary file):
// disabled collision pairs, groups and named states. Only recede::Error may escape the reader.
#include <cstddef>
#include <cstdint>

#include <recede/error.hpp>
#include <recede/robot_model.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const recede::fuzz::TempFile file(data, size, ".srdf");
  recede::RobotModel model = recede::fuzz::panda();
  try {
    model.apply_srdf(file.path());
    for (int a = 0; a < model.num_links(); ++a)
      for (int b = 0; b < model.num_links(); ++b) (void)model.collision_allowed(a, b);
    for (const auto& [name, q] : model.named_states()) (void)q.size();
  } catch (const recede::Error&) {
  }
  return 0;
}
