// The core's own config sections: declared once (no schema defects), validated like plugin
// parameters, every error a ConfigError naming the file, line, section and key.
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include <recede/config.hpp>
#include <recede/core_sections.hpp>
#include <recede/error.hpp>
#include <recede/pipeline.hpp>
#include <recede/registry.hpp>

#include "../src/pipeline/sections.hpp"

namespace recede {
namespace {

namespace fs = std::filesystem;

/// The ConfigError `f` throws (a test failure when it throws none).
template <class F>
ConfigError config_error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError";
  return ConfigError("<no error>", {});
}

/// `section`'s node of a parsed "cfg.yaml", validated against `schema`.
Params validate_text(const ParamSchema& schema, const std::string& section,
                     const std::string& yaml) {
  return pipeline::validate_section(schema, parse_yaml(yaml, "cfg.yaml").at(section), section);
}

TEST(CoreSections, EverySchemaIsFreeOfDefects) {
  for (const CoreSection& s : core_sections()) {
    EXPECT_FALSE(s.description.empty()) << s.name;
    EXPECT_FALSE(s.schema.specs().empty()) << s.name;
    for (const std::string& d : schema_defects(s.schema, s.name)) ADD_FAILURE() << s.name << d;
  }
}

TEST(CoreSections, DefaultsComeFromTheOptionsStructs) {
  const ParamSchema e = pipeline::execution_binding().schema();
  EXPECT_EQ(e.find("control_period_s")->default_value, "0.001");
  EXPECT_EQ(e.find("control_period_s")->unit, "s");
  EXPECT_EQ(pipeline::top_binding().schema().find("seed")->default_value, "1");
  EXPECT_EQ(pipeline::online_binding().schema().find("stop_policy")->default_value, "brake");
  const pipeline::ExecutionSection bound = pipeline::execution_binding().bind(
      validate_text(e, "execution", "execution: {max_duration_s: 5}\n"));
  EXPECT_EQ(bound.max_duration_s, 5.0);
  EXPECT_EQ(bound.preflight_replans, 2);
}

TEST(CoreSections, AnUnknownKeyNamesFileLineKeyAndTheClosestKey) {
  const ConfigError e = config_error_of([] {
    (void)validate_text(pipeline::execution_binding().schema(), "execution",
                        "execution:\n  control_period_s: 0.001\n  max_duraton_s: 5\n");
  });
  EXPECT_EQ(e.mark().file, "cfg.yaml");
  EXPECT_EQ(e.mark().line, 3);
  EXPECT_EQ(e.key_path(), "execution.max_duraton_s");
  const std::string what = e.what();
  EXPECT_NE(what.find("cfg.yaml:3:"), std::string::npos) << what;
  EXPECT_NE(what.find("section 'execution' has no parameter 'max_duraton_s'; did you mean "
                      "'max_duration_s'?"),
            std::string::npos)
      << what;
}

TEST(CoreSections, AValueOutOfRangeNamesTheSectionKeyAndRange) {
  const ConfigError e = config_error_of([] {
    (void)validate_text(pipeline::validation_binding().schema(), "validation",
                        "validation:\n  resolution_rad: 0.5\n");
  });
  EXPECT_EQ(e.mark().line, 2);
  EXPECT_EQ(e.key_path(), "validation.resolution_rad");
  const std::string what = e.what();
  EXPECT_NE(what.find("section 'validation', parameter 'resolution_rad': value 0.5 is out of "
                      "range [1e-05, 0.1] rad"),
            std::string::npos)
      << what;
}

TEST(CoreSections, AWrongTypeNamesTheSectionAndKey) {
  const ConfigError e = config_error_of([] {
    (void)validate_text(pipeline::online_binding().schema(), "online",
                        "online:\n  lookahead_s: soon\n");
  });
  EXPECT_EQ(e.mark().line, 2);
  EXPECT_EQ(e.key_path(), "online.lookahead_s");
  EXPECT_NE(std::string(e.what()).find("section 'online', parameter 'lookahead_s'"),
            std::string::npos)
      << e.what();
}

TEST(CoreSections, OpenLowerBoundsRefuseZero) {
  const ConfigError e = config_error_of([] {
    (void)validate_text(pipeline::planner_binding().schema(), "planner",
                        "planner:\n  time_limit_s: 0\n");
  });
  EXPECT_EQ(e.key_path(), "planner.time_limit_s");
  EXPECT_NO_THROW((void)validate_text(pipeline::planner_binding().schema(), "planner",
                                      "planner:\n  time_limit_s: 1e-300\n"));
}

/// A config file extending configs/default.yaml with `extra` below it.
fs::path config_with(const std::string& name, const std::string& extra) {
  const fs::path d =
      fs::temp_directory_path() / ("recede_core_sections_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const fs::path file = d / (name + ".yaml");
  std::ofstream(file) << "extends: " << RECEDE_SOURCE_DIR << "/configs/default.yaml\n" << extra;
  return file;
}

TEST(CoreSections, APipelineConfigWithABadCoreKeyIsAConfigErrorAtTheKey) {
  const fs::path file = config_with("bad_stride", "validation:\n  clearance_stride: 0\n");
  const ConfigError e = config_error_of([&] { validate_pipeline_config(load_config(file)); });
  EXPECT_EQ(fs::path(e.mark().file).filename(), "bad_stride.yaml");
  EXPECT_EQ(e.mark().line, 3);
  EXPECT_EQ(e.key_path(), "validation.clearance_stride");
  EXPECT_EQ(e.exit_code(), ExitCode::kUsage);
  const fs::path typo = config_with("typo", "online:\n  lookahed_s: 1\n");
  const ConfigError t = config_error_of([&] { validate_pipeline_config(load_config(typo)); });
  EXPECT_EQ(t.mark().line, 3);
  EXPECT_EQ(t.key_path(), "online.lookahed_s");
  EXPECT_NE(std::string(t.what()).find("did you mean 'lookahead_s'?"), std::string::npos)
      << t.what();
}

TEST(CoreSections, AMovingReplanBudgetOfZeroIsRefusedOnlyWhenGiven) {
  const fs::path given = config_with("budget_zero", "online:\n  moving_replan_budget_s: 0\n");
  const ConfigError e = config_error_of([&] { validate_pipeline_config(load_config(given)); });
  EXPECT_EQ(e.key_path(), "online.moving_replan_budget_s");
  EXPECT_EQ(e.mark().line, 3);
  EXPECT_NO_THROW(
      validate_pipeline_config(load_config(config_with("budget_unset", "online: {}\n"))));
}

}  // namespace
}  // namespace recede
