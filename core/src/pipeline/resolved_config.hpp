#pragma once
// Internal to the pipeline: config.resolved.yaml, the config as it runs.
#include <nlohmann/json.hpp>

#include <recede/config.hpp>

#include "setup.hpp"

namespace recede::pipeline {

struct ResolvedConfig {
  ConfigNode config;            ///< config.resolved.yaml
  nlohmann::json validated_by;  ///< metrics.json's `validated_by`
};

/// The config with every plugin's parameters complete (defaults filled in), the validator's
/// collision stage, the seed in force and absolute paths, so it runs again from anywhere.
ResolvedConfig resolve_config(const ConfigNode& config, const Setup& s);

}  // namespace recede::pipeline
