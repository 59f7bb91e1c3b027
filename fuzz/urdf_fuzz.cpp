// URDF text -> RobotModel (RobotModel::from_urdf_string), then forward kinematics of the model it
// accepts at zero and at random-ish joint values. Only recede::Error may escape the reader.
#include <console_bridge/console.h>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <recede/error.hpp>
#include <recede/robot_model.hpp>

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);  // urdfdom's chatter
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = recede::fuzz::as_text(data, size);
  try {
    const recede::RobotModel model = recede::RobotModel::from_urdf_string(text, "<fuzz>.urdf");
    std::vector<recede::Pose> X(static_cast<std::size_t>(model.num_links()));
    recede::JointVector q = recede::JointVector::Zero(model.dof());
    model.forward_kinematics(q, X);
    for (int i = 0; i < model.dof(); ++i) q[i] = 0.1 * (i + 1);
    model.forward_kinematics(q, X);
    for (int a = 0; a < model.num_links(); ++a) (void)model.collision_allowed(a, 0);
  } catch (const recede::Error&) {
  }
  return 0;
}
