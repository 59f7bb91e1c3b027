// ParamBinding: one declaration gives the schema entry (default from the options struct) and
// fills the field.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include <recede/config.hpp>
#include <recede/error.hpp>
#include <recede/param_binding.hpp>

namespace recede {
namespace {

struct Inner {
  double margin_m = 0.02;
};
struct Options {
  double step_size_rad = 0.3;
  std::uint64_t seed = 7;
  int iterations = 100;
  bool balance_trees = true;
  std::string mode = "fast";
  std::vector<double> weights = {1.0, 0.5};
  Inner inner;
};

ParamBinding<Inner> inner_binding() {
  return ParamBinding<Inner>().real("margin_m", &Inner::margin_m, "m", 0, 1, "margin");
}
ParamBinding<Options> binding() {
  return ParamBinding<Options>()
      .real("step_size_rad", &Options::step_size_rad, "rad", 1e-6, 10, "step")
      .integer("seed", &Options::seed, 0, 1e12, "seed")
      .integer("iterations", &Options::iterations, 1, 1e6, "iterations")
      .boolean("balance_trees", &Options::balance_trees, "balance")
      .choice("mode", &Options::mode, {"fast", "exact"}, "mode")
      .reals("weights", &Options::weights, "", 0, 10, "weights", 2)
      .nested(&Options::inner, inner_binding())
      .removed("stride", "it had no effect");
}

TEST(ParamBinding, SchemaDefaultsComeFromTheOptionsStruct) {
  const ParamSchema s = binding().schema();
  ASSERT_NE(s.find("step_size_rad"), nullptr);
  EXPECT_EQ(s.find("step_size_rad")->default_value, "0.3");
  EXPECT_EQ(s.find("step_size_rad")->unit, "rad");
  EXPECT_EQ(s.find("seed")->default_value, "7");
  EXPECT_EQ(s.find("balance_trees")->default_value, "true");
  EXPECT_EQ(s.find("mode")->default_value, "fast");
  EXPECT_EQ(s.find("weights")->default_value, "[1, 0.5]");
  EXPECT_EQ(s.find("margin_m")->default_value, "0.02");
  EXPECT_NE(s.removed_message("stride"), nullptr);
}

TEST(ParamBinding, BindFillsEveryFieldFromTheValidatedParams) {
  const ConfigNode yaml = parse_yaml(
      "step_size_rad: 0.5\nseed: 42\niterations: 3\nbalance_trees: false\nmode: exact\n"
      "weights: [2, 3]\nmargin_m: 0.1\n",
      "<test>");
  const auto b = binding();
  const Options o = b.bind(validate_params(b.schema(), yaml, "test.plugin"));
  EXPECT_EQ(o.step_size_rad, 0.5);
  EXPECT_EQ(o.seed, 42u);
  EXPECT_EQ(o.iterations, 3);
  EXPECT_FALSE(o.balance_trees);
  EXPECT_EQ(o.mode, "exact");
  EXPECT_EQ(o.weights, (std::vector<double>{2, 3}));
  EXPECT_EQ(o.inner.margin_m, 0.1);
}

TEST(ParamBinding, UnsetParametersKeepTheStructDefaults) {
  const auto b = binding();
  const Options o = b.bind(validate_params(b.schema(), parse_yaml("{}", "<test>"), "test.plugin"));
  EXPECT_EQ(o.step_size_rad, 0.3);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.weights, (std::vector<double>{1.0, 0.5}));
}

TEST(ParamBinding, GivenDefaultsAreTheSchemaDefaultsAndFillUnsetFields) {
  Options defaults;
  defaults.iterations = 8;
  defaults.mode = "exact";
  const auto b = ParamBinding<Options>(defaults)
                     .integer("iterations", &Options::iterations, 1, 1e6, "iterations")
                     .choice("mode", &Options::mode, {"fast", "exact"}, "mode");
  EXPECT_EQ(b.schema().find("iterations")->default_value, "8");
  EXPECT_EQ(b.schema().find("mode")->default_value, "exact");
  const Options o =
      b.bind(validate_params(b.schema(), parse_yaml("mode: fast", "<test>"), "test.plugin"));
  EXPECT_EQ(o.iterations, 8);
  EXPECT_EQ(o.mode, "fast");
  EXPECT_EQ(o.step_size_rad, 0.3);  // undeclared: the given defaults' value
}

TEST(ParamBinding, FieldsOfABaseOfTheOptionsStructBindToo) {
  struct Extended : Options {
    std::string file;
  };
  const auto b = ParamBinding<Extended>()
                     .integer("iterations", &Extended::iterations, 1, 1e6, "iterations")
                     .real("step_size_rad", &Extended::step_size_rad, "rad", 1e-6, 10, "step")
                     .string("file", &Extended::file, "file");
  EXPECT_EQ(b.schema().find("iterations")->default_value, "100");
  const Extended o = b.bind(validate_params(
      b.schema(), parse_yaml("iterations: 5\nstep_size_rad: 1\nfile: a", "<test>"), "test.plugin"));
  EXPECT_EQ(o.iterations, 5);
  EXPECT_EQ(o.step_size_rad, 1.0);
  EXPECT_EQ(o.file, "a");
}

TEST(ParamBinding, AChoiceBindsToAnEnumField) {
  enum class Solver { kIpm, kAdmm };
  struct WithEnum {
    Solver solver = Solver::kAdmm;
  };
  const auto b = ParamBinding<WithEnum>().choice(
      "solver", &WithEnum::solver, {{"ipm", Solver::kIpm}, {"admm", Solver::kAdmm}}, "solver");
  EXPECT_EQ(b.schema().find("solver")->default_value, "admm");
  EXPECT_EQ(b.schema().find("solver")->choices, (std::vector<std::string>{"ipm", "admm"}));
  const WithEnum o =
      b.bind(validate_params(b.schema(), parse_yaml("solver: ipm", "<test>"), "test.plugin"));
  EXPECT_EQ(o.solver, Solver::kIpm);
  EXPECT_THROW(validate_params(b.schema(), parse_yaml("solver: qp", "<test>"), "test.plugin"),
               ConfigError);
  EXPECT_THROW(ParamBinding<WithEnum>().choice("solver", &WithEnum::solver, {{"ipm", Solver::kIpm}},
                                               "solver"),
               std::logic_error);
}

TEST(ParamBinding, ARequiredNodeHasNoDefaultAndMustBeGiven) {
  struct WithNode {
    ConfigNode inner_params;
  };
  const auto b = ParamBinding<WithNode>().node("inner_params", &WithNode::inner_params, "inner",
                                               /*required=*/true);
  EXPECT_TRUE(b.schema().find("inner_params")->required);
  EXPECT_EQ(b.schema().find("inner_params")->default_value, "");
  EXPECT_THROW(validate_params(b.schema(), parse_yaml("{}", "<test>"), "test.plugin"), ConfigError);
  const WithNode o = b.bind(
      validate_params(b.schema(), parse_yaml("inner_params: {a: 1}", "<test>"), "test.plugin"));
  EXPECT_TRUE(o.inner_params.is_map());
}

TEST(ParamBinding, RangeChecksAndRemovedKeysStillApply) {
  const auto b = binding();
  EXPECT_THROW(validate_params(b.schema(), parse_yaml("iterations: 0", "<test>"), "test.plugin"),
               ConfigError);
  EXPECT_THROW(validate_params(b.schema(), parse_yaml("stride: 2", "<test>"), "test.plugin"),
               ConfigError);
}

TEST(ParamBinding, ARangeWiderThanTheFieldTypeIsAPluginBug) {
  struct Small {
    std::int8_t n = 0;
  };
  EXPECT_THROW(ParamBinding<Small>().integer("n", &Small::n, 0, 1000, "n"), std::logic_error);
}

}  // namespace
}  // namespace recede
