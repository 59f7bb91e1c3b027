// Out-of-line destructors (key functions: the interfaces' type information lives in the core, so
// dynamic_cast works across plugin libraries) and enum names.
#include <cmath>
#include <stdexcept>

#include <recede/collision.hpp>
#include <recede/context.hpp>
#include <recede/controller.hpp>
#include <recede/error.hpp>
#include <recede/features.hpp>
#include <recede/planner.hpp>
#include <recede/plugin.hpp>
#include <recede/registry.hpp>
#include <recede/scene_source.hpp>
#include <recede/scene_stream.hpp>
#include <recede/simulator.hpp>

namespace recede {

PluginObject::~PluginObject() = default;
CollisionChecker::~CollisionChecker() = default;
MovingObstacles::~MovingObstacles() = default;
PathCost::~PathCost() = default;
SceneUpdates::~SceneUpdates() = default;
Planner::~Planner() = default;
Controller::~Controller() = default;
Simulator::~Simulator() = default;
SceneSource::~SceneSource() = default;
Logger::~Logger() = default;
Context::~Context() = default;

const char* to_string(Kind kind) noexcept {
  switch (kind) {
    case Kind::kPlanner:
      return "planner";
    case Kind::kController:
      return "controller";
    case Kind::kCollision:
      return "collision";
    case Kind::kScene:
      return "scene";
    case Kind::kSimulator:
      return "simulator";
  }
  return "?";
}

Kind kind_from_string(std::string_view text) {
  for (Kind k :
       {Kind::kPlanner, Kind::kController, Kind::kCollision, Kind::kScene, Kind::kSimulator})
    if (text == to_string(k)) return k;
  throw std::invalid_argument("unknown plugin kind '" + std::string(text) +
                              "' (planner, controller, collision, scene, simulator)");
}

const char* to_string(Feature feature) noexcept {
  switch (feature) {
    case Feature::kSceneUpdates:
      return "scene_updates";
    case Feature::kMovingObstacles:
      return "moving_obstacles";
    case Feature::kPathCost:
      return "path_cost";
  }
  return "?";
}

const char* to_string(Property property) noexcept {
  switch (property) {
    case Property::kDeterministic:
      return "deterministic";
    case Property::kSeeded:
      return "seeded";
    case Property::kThreads:
      return "threads";
    case Property::kProbabilisticallyComplete:
      return "probabilistically_complete";
    case Property::kAnytime:
      return "anytime";
    case Property::kOptimizing:
      return "optimizing";
    case Property::kThreadSafe:
      return "thread_safe";
    case Property::kSelfCollision:
      return "self_collision";
    case Property::kMeshes:
      return "meshes";
    case Property::kOctree:
      return "octree";
    case Property::kPadding:
      return "padding";
    case Property::kBatch:
      return "batch";
    case Property::kConservative:
      return "conservative";
    case Property::kPathTracking:
      return "path_tracking";
    case Property::kDynamic:
      return "dynamic";
    case Property::kKinematic:
      return "kinematic";
  }
  return "?";
}

std::string capability_list(FeatureSet features, Properties properties) {
  std::string out;
  auto add = [&out](const char* name) {
    if (!out.empty()) out += ',';
    out += name;
  };
  for (Feature f : kAllFeatures)
    if (features.has(f)) add(to_string(f));
  for (Property p : kAllProperties)
    if (properties.has(p)) add(to_string(p));
  return out;
}

FeatureSet features_in(const PluginObject& object) noexcept {
  std::uint32_t bits = 0;
  auto add = [&bits](bool present, Feature f) {
    if (present) bits |= static_cast<std::uint32_t>(f);
  };
  add(feature<SceneUpdates>(object) != nullptr, Feature::kSceneUpdates);
  add(feature<MovingObstacles>(object) != nullptr, Feature::kMovingObstacles);
  add(feature<PathCost>(object) != nullptr, Feature::kPathCost);
  return detail::FeatureAccess::make(bits);
}

const char* to_string(PlanStatus status) noexcept {
  switch (status) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kApproximate:
      return "approximate";
    case PlanStatus::kTimeout:
      return "timeout";
    case PlanStatus::kInvalidStart:
      return "invalid_start";
    case PlanStatus::kInvalidGoal:
      return "invalid_goal";
    case PlanStatus::kInfeasible:
      return "infeasible";
  }
  return "?";
}

const char* to_string(ControlStatus status) noexcept {
  switch (status) {
    case ControlStatus::kRunning:
      return "running";
    case ControlStatus::kFinished:
      return "finished";
    case ControlStatus::kFailed:
      return "failed";
  }
  return "?";
}

PluginPtr<Planner> Context::make_planner(std::string_view name, const ConfigNode& params) {
  return Registry::instance().create<Planner>(Kind::kPlanner, name, params, *this);
}
PluginPtr<Controller> Context::make_controller(std::string_view name, const ConfigNode& params) {
  return Registry::instance().create<Controller>(Kind::kController, name, params, *this);
}
PluginPtr<CollisionChecker> Context::make_collision(std::string_view name,
                                                    const ConfigNode& params) {
  return Registry::instance().create<CollisionChecker>(Kind::kCollision, name, params, *this);
}

std::mt19937_64 Context::make_rng(std::string_view stream) const {
  // FNV-1a of the stream name mixed with the seed (splitmix64 finaliser).
  std::uint64_t h = 1469598103934665603ULL;
  for (char c : stream) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  std::uint64_t z = seed() + 0x9E3779B97F4A7C15ULL + h;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return std::mt19937_64(z ^ (z >> 31));
}

bool motion_valid_discrete(CollisionChecker& checker, const JointVector& q0, const JointVector& q1,
                           double resolution_rad) {
  if (!(resolution_rad > 0.0))
    throw std::invalid_argument("motion_valid: resolution_rad must be > 0");
  if (checker.in_collision(q0) || checker.in_collision(q1)) return false;
  const double span = (q1 - q0).cwiseAbs().maxCoeff();
  const auto segments = static_cast<long>(std::ceil(span / resolution_rad));
  if (segments <= 1) return true;
  // Bisection (van der Corput) order: every index i in [1, segments) is an odd multiple of one
  // power of two, visited once, coarse levels first, so collisions are usually found early.
  long top = 1;
  while (top * 2 < segments) top *= 2;
  JointVector q(q0.size());
  for (long step = top; step >= 1; step /= 2) {
    for (long i = step; i < segments; i += 2 * step) {
      q = q0 + (q1 - q0) * (static_cast<double>(i) / static_cast<double>(segments));
      if (checker.in_collision(q)) return false;
    }
  }
  return true;
}

bool CollisionChecker::do_motion_valid(const JointVector& q0, const JointVector& q1,
                                       double resolution_rad) {
  return motion_valid_discrete(*this, q0, q1, resolution_rad);
}

}  // namespace recede
