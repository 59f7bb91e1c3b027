// The pipeline runner behind `recede run` and `recede validate`: a config read and checked once
// (setup.cpp), then a static run (static_run.cpp) or the online loop (online_run.cpp).
#include <exception>
#include <optional>
#include <string>

#include <recede/collision.hpp>
#include <recede/pipeline.hpp>
#include <recede/registry.hpp>
#include <recede/scene_stream.hpp>

#include "metrics.hpp"
#include "outputs.hpp"
#include "resolved_config.hpp"
#include "run.hpp"
#include "setup.hpp"

namespace recede {

namespace {

using pipeline::Instances;
using pipeline::Run;
using pipeline::Setup;
using pipeline::Stage;

/// The scene plugin's SceneUpdates feature when it updates the scene during the run, else null.
SceneUpdates* scene_stream(const ConfigNode& config, const pipeline::PreparedRun& prepared) {
  const Setup& s = prepared.setup();
  if (!s.scene_from_plugin) return nullptr;
  auto* stream = feature<SceneUpdates>(*prepared.scene_source());
  if (stream == nullptr) return nullptr;
  if (!s.validation_additional.empty())
    pipeline::fail_at(config, "validation", "additional",
                      "validation.additional is not supported with a streamed scene "
                      "(scene_updates)");
  return stream;
}

Instances create_instances(const Setup& s, Context& context) {
  Registry& registry = Registry::instance();
  Instances in;
  in.checker = registry.create<CollisionChecker>(Kind::kCollision, s.collision.plugin,
                                                 s.collision.params, context);
  in.planner =
      registry.create<Planner>(Kind::kPlanner, s.planner.plugin, s.planner.params, context);
  in.controller = registry.create<Controller>(Kind::kController, s.controller.plugin,
                                              s.controller.params, context);
  in.simulator =
      registry.create<Simulator>(Kind::kSimulator, s.simulator.plugin, s.simulator.params, context);
  in.dynamic_sim = registry.find(Kind::kSimulator, s.simulator.plugin).has(Property::kDynamic);
  in.validator = registry.create<CollisionChecker>(Kind::kCollision, s.validation_collision.plugin,
                                                   s.validation_collision.params, context);
  return in;
}

/// Every collision stage that sees moving obstacles needs the MovingObstacles feature.
void require_moving_obstacles(const Setup& s) {
  std::vector<const Stage*> stages = {&s.collision, &s.validation_collision};
  for (const Stage& st : s.validation_additional) stages.push_back(&st);
  for (const Stage* st : stages)
    if (!Registry::instance().find(Kind::kCollision, st->plugin).has(Feature::kMovingObstacles))
      throw PluginError("the scene has moving obstacles but collision plugin '" + st->plugin +
                            "' does not implement the feature 'moving_obstacles'",
                        st->plugin);
}

/// Start and goal must be collision-free, for the validator's independent checker and for the
/// planning one; the message names the first colliding pair.
std::optional<std::string> endpoint_collision(const Run& run) {
  const std::pair<const JointVector*, const char*> endpoints[] = {{&run.setup.start, "start"},
                                                                  {&run.setup.goal, "goal"}};
  for (const auto& [q, what] : endpoints)
    for (CollisionChecker* c : {run.plugins.validator.get(), run.plugins.checker.get()})
      if (c->in_collision(*q)) {
        const DistanceResult d = c->distance(*q);
        return std::string("the ") + what + " configuration is in collision (" +
               c->body_name(d.body_a) + " and " + c->body_name(d.body_b) + ")";
      }
  return std::nullopt;
}

RunOutcome run_pipeline_unguarded(const ConfigNode& config, const RunOptions& options) {
  pipeline::PreparedRun prepared(config, options.seed, options.quiet);
  const Setup& s = prepared.setup();
  SceneUpdates* const stream = scene_stream(config, prepared);
  pipeline::ResolvedConfig resolved = pipeline::resolve_config(config, s);
  Run run{.config = config,
          .setup = s,
          .context = prepared.context(),
          .logger = prepared.logger(),
          .out_dir = options.out_dir,
          .stream = stream,
          .plugins = {},
          .resolved = std::move(resolved.config),
          .metrics = pipeline::initial_metrics(s, std::move(resolved.validated_by)),
          .trajectory = {},
          .events_csv = {},
          .stream_validators = {}};
  run.plugins = create_instances(s, prepared.context());
  if (s.scene.dynamic()) require_moving_obstacles(s);
  if (const auto why = endpoint_collision(run)) return pipeline::finish(run, false, *why);
  return s.scene.dynamic() || stream != nullptr ? pipeline::run_online(run)
                                                : pipeline::run_static(run);
}

}  // namespace

void validate_pipeline_config(const ConfigNode& config) {
  // The run's own set-up, without a seed override; scene data is input too: it is loaded.
  const pipeline::PreparedRun prepared(config, std::nullopt, /*quiet=*/true);
}

RunOutcome run_pipeline(const ConfigNode& config, const RunOptions& options) {
  begin_run_output(options.out_dir);
  try {
    return run_pipeline_unguarded(config, options);
  } catch (const Error& e) {
    pipeline::record_failure(options.out_dir, e.what(), e.exit_code());
    throw;
  } catch (const std::exception& e) {
    pipeline::record_failure(options.out_dir, std::string("internal error: ") + e.what(),
                             ExitCode::kError);
    throw;
  }
}

}  // namespace recede
