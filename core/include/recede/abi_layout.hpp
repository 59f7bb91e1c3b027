#pragma once
// The layout fingerprint of every type that crosses the core/plugin boundary, and the descriptor
// builder RECEDE_PLUGIN uses. A plugin built against headers whose types have another size (an
// older or newer recede, another standard library) is refused by the registry before anything of
// it runs, instead of crashing later.
#include <cstdint>
#include <string>

#include <recede/collision.hpp>
#include <recede/config.hpp>
#include <recede/controller.hpp>
#include <recede/features.hpp>
#include <recede/params.hpp>
#include <recede/planner.hpp>
#include <recede/plugin.hpp>
#include <recede/robot_model.hpp>
#include <recede/scene.hpp>
#include <recede/simulator.hpp>

namespace recede {

namespace detail {
inline constexpr std::uint64_t mix(std::uint64_t h, std::uint64_t v) noexcept {
  return (h ^ v) * 1099511628211ULL;
}
}  // namespace detail

/// sizeof of the boundary types, folded into one number (FNV-1a style).
inline constexpr std::uint64_t layout_tag() noexcept {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::uint64_t v :
       {sizeof(std::string), sizeof(ConfigNode),     sizeof(ParamSpec),       sizeof(ParamSchema),
        sizeof(Params),      sizeof(Descriptor),     sizeof(Properties),      sizeof(FeatureSet),
        sizeof(JointVector), sizeof(Pose),           sizeof(JointState),      sizeof(Shape),
        sizeof(Obstacle),    sizeof(Scene),          sizeof(JointLimits),     sizeof(Link),
        sizeof(RobotModel),  sizeof(DistanceResult), sizeof(PlanningProblem), sizeof(PlanResult),
        sizeof(Command),     sizeof(ControlTask),    sizeof(SimEvent)})
    h = detail::mix(h, v);
  return h;
}

inline constexpr Descriptor make_descriptor(const PluginInfo& info) noexcept {
  Descriptor d;
  d.abi_version = RECEDE_ABI_VERSION;
  d.descriptor_size = sizeof(Descriptor);
  d.layout = layout_tag();
  d.kind = info.kind;
  d.name = info.name;
  d.version = info.version;
  d.description = info.description;
  d.properties = info.properties;
  d.features = info.features;
  d.schema = info.schema;
  d.create = info.create;
  return d;
}

}  // namespace recede
