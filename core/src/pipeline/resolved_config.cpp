// config.resolved.yaml: the config with what the run filled in.
#include "resolved_config.hpp"

#include <string>

#include <recede/params.hpp>
#include <recede/pipeline.hpp>
#include <recede/registry.hpp>

#include "metrics.hpp"

namespace recede::pipeline {

namespace {

/// A plugin section with every parameter (defaults filled in); its other keys kept.
void record_params(ConfigNode& resolved, const std::string& section, const Stage& st, Kind kind) {
  const Params p =
      validate_params(Registry::instance().schema(kind, st.plugin), st.params, st.plugin);
  ConfigNode sec = ConfigNode::make_map({}, "");
  sec.set("plugin", ConfigNode::make_scalar(st.plugin, {}, ""));
  sec.set("params", p.to_node());
  if (const ConfigNode* old = resolved.find(section))
    for (const auto& [k, v] : old->items())
      if (k != "plugin" && k != "params") sec.set(k, v);
  resolved.set(section, std::move(sec));
}

/// The validator's collision stage with every parameter into the resolved config (e.g. fcl's
/// narrow_phase: fcl); returns metrics.json's `validated_by`.
nlohmann::json record_validator(ConfigNode& resolved, const Setup& s) {
  const Stage& st = s.validation_collision;
  const Params p = validate_params(Registry::instance().schema(Kind::kCollision, st.plugin),
                                   st.params, st.plugin);
  ConfigNode val = ConfigNode::make_map({}, "");
  if (const ConfigNode* old = resolved.find("validation")) val = *old;
  ConfigNode c = ConfigNode::make_map({}, "");
  c.set("plugin", ConfigNode::make_scalar(st.plugin, {}, ""));
  c.set("params", p.to_node());
  const nlohmann::json params = node_json(c.at("params"));
  val.set("collision", std::move(c));
  resolved.set("validation", std::move(val));
  return {{"plugin", st.plugin},
          {"params", params},
          {"exact", is_exact_collision_backend(st.plugin)},
          {"resolution_rad", s.validation.resolution_rad}};
}

ConfigNode absolute_list(const ConfigNode& list) {
  ConfigNode out = ConfigNode::make_sequence({}, "");
  for (const auto& e : list.elements())
    out.push_back(ConfigNode::make_scalar(e.as_path().string(), {}, ""));
  return out;
}

/// Absolute paths, so the resolved config runs from anywhere.
void record_absolute_paths(ConfigNode& resolved, const ConfigNode& config) {
  ConfigNode r = config.at("robot");
  for (const char* key : {"urdf", "limits", "srdf"})
    if (const ConfigNode* v = r.find(key))
      r.set(key, ConfigNode::make_scalar(v->as_path().string(), {}, ""));
  if (const ConfigNode* v = r.find("package_paths")) r.set("package_paths", absolute_list(*v));
  resolved.set("robot", std::move(r));
  if (const ConfigNode* v = config.find("plugin_paths"))
    resolved.set("plugin_paths", absolute_list(*v));
}

}  // namespace

ResolvedConfig resolve_config(const ConfigNode& config, const Setup& s) {
  ResolvedConfig out{config, nullptr};
  if (s.scene_from_plugin) record_params(out.config, "scene", s.scene_stage, Kind::kScene);
  record_params(out.config, "collision", s.collision, Kind::kCollision);
  record_params(out.config, "planner", s.planner, Kind::kPlanner);
  record_params(out.config, "controller", s.controller, Kind::kController);
  record_params(out.config, "simulator", s.simulator, Kind::kSimulator);
  out.validated_by = record_validator(out.config, s);
  out.config.set("seed", ConfigNode::make_scalar(std::to_string(s.seed), {}, ""));
  record_absolute_paths(out.config, config);
  return out;
}

}  // namespace recede::pipeline
