// controller: mpc.convex_regions — parameter schema and factory (see convex_mpc.hpp).
#include <filesystem>
#include <string>

#include <recede/context.hpp>
#include <recede/param_binding.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>

#include "convex_mpc.hpp"

namespace {

using recede::ParamBinding;
using recede::Params;
using recede::ParamSchema;

/// The controller's options plus what the plugin itself uses: the region file it loads and the
/// collision plugin it hands the controller.
struct ConvexMpcParams : recede::regions::ConvexMpcOptions {
  std::filesystem::path regions_file;
  std::string check_collision_plugin = "fcl";
};

ParamBinding<ConvexMpcParams> binding() {
  using O = ConvexMpcParams;
  return ParamBinding<O>()
      .path("regions_file", &O::regions_file,
            "YAML file of convex regions (recede regions generate); the chain from the start's "
            "region to the goal's is found in its region graph",
            true)
      .integer("horizon", &O::horizon, 3, 200, "N: knots of the shrinking horizon h = (T_F - t)/N")
      .real("recalc_period_s", &O::recalc_period_s, "s", 1e-3, 1.0,
            "re-solve period (whole control periods)")
      .real("final_solve_below_s", &O::final_solve_below_s, "s", 0.0, 10.0,
            "the last re-solve is at most this long before T_F, then played out exactly")
      .real("final_time_s", &O::final_time_s, "s", 0.0, 3600.0,
            "T_F; 0 = time_factor x the chain's stop-and-go duration (then x1.25 until the "
            "closed-loop check passes)")
      .real("time_factor", &O::time_factor, "", 0.1, 10.0,
            "T_F / stop-and-go duration of the region chain")
      .integer("max_time_attempts", &O::max_time_attempts, 1, 50,
               "closed-loop checks (T_F x 1.25 after each failure)")
      .boolean("check_closed_loop", &O::check_closed_loop,
               "simulate the closed loop in start() on the exact kinematic model (every QP "
               "solved, limits, goal reached, every 1 kHz sample inside the chain's regions)")
      .integer("substeps", &O::substeps, 1, 16,
               "constrained points per knot interval (the region tightening shrinks with its "
               "square)")
      .real("region_margin_rad", &O::region_margin_rad, "rad", 0.0, 0.5,
            "extra tightening of every region face")
      .boolean("use_region_margin", &O::use_region_margin,
               "credit the regions' growth margin (margin_rad of the region file) against the "
               "deviation of the motion between constrained points (docs/convex_regions.md)")
      .real("region_tolerance_rad", &O::region_tolerance_rad, "rad", 0.0, 0.1,
            "closed-loop check: accepted distance of a sample outside the chain's regions")
      .real("interior_margin_rad", &O::interior_margin_rad, "rad", 0.0, 0.5,
            "intersection points of the region graph keep this inside both regions")
      .reals("q_weight", &O::q_weight, "", 0.0, 1e12,
             "state weight per joint: q [1/rad^2], qd [s^2/rad^2], qdd [s^4/rad^2]", 3)
      .real("r_weight", &O::r_weight, "s^6/rad^2", 1e-12, 1e6, "jerk weight (every joint)")
      .real("limit_margin_rel", &O::limit_margin_rel, "", 0.0, 0.5,
            "QP velocity and acceleration bounds are the limits times (1 - this)")
      .real("position_margin_rad", &O::position_margin_rad, "rad", 0.0, 0.1,
            "QP joint-limit bounds tightened by this")
      .choice("qp_solver", &O::qp_solver, {"ipm", "admm"},
              "QP solver for the region-constrained QP: ipm (sparse interior point, converges in "
              "tens of iterations) or admm (OSQP-style, the admm_* parameters)")
      .real("admm_eps", &O::admm_eps, "", 1e-12, 1e-2, "ADMM: eps_abs = eps_rel")
      .integer("admm_max_iter", &O::admm_max_iter, 10, 10000000, "ADMM: iteration cap")
      .boolean("admm_polish", &O::admm_polish, "ADMM: solution polishing")
      .string("check_collision_plugin", &O::check_collision_plugin,
              "collision plugin (default parameters) that checks the chain, the first plan and "
              "the closed loop in start() every check_resolution_rad; empty = off (the regions "
              "are only probabilistically free)")
      .removed("collision_stride",
               "it had no effect: the collision checks step by check_resolution_rad (delete the "
               "key)")
      .real("check_resolution_rad", &O::check_resolution_rad, "rad", 1e-5, 0.5,
            "collision checks of the chain segments, the first plan and the closed loop in "
            "start() are at most this far apart (max-norm)")
      .boolean("refine", &O::refine,
               "counterexample-guided refinement: a collision found by those checks cuts the "
               "chain region holding it (a separating face through the collision boundary) and "
               "the chain is re-derived and re-checked, instead of refusing the task")
      .integer("refine_max_cuts", &O::refine_max_cuts, 0, 100000, "refinement: cap on added faces")
      .real("refine_time_limit_s", &O::refine_time_limit_s, "s", 0.0, 3600.0,
            "refinement: wall-time cap")
      .integer("refine_max_regrow", &O::refine_max_regrow, 0, 1000,
               "refinement: regions grown (IRIS-ZO growth) at the last free configuration before "
               "a collision when a cut loses the start-goal chain")
      .real("goal_limit_margin_rad", &O::goal_limit_margin_rad, "rad", 0.0, 1e-2,
            "the QP's goal is moved this far inside the position limits when it lies on one")
      .integer("collision_fraction_samples", &O::collision_fraction_samples, 0, 1000000,
               "hit-and-run samples per chain region for the reported collision-fraction "
               "estimate")
      .boolean("limits_between_knots", &O::limits_between_knots,
               "velocity/acceleration rows at the exact extrema of the motion between knots "
               "(lazy)")
      .real("terminal_tolerance", &O::terminal_tolerance, "", 1e-12, 1.0,
            "closed-loop check: accepted |x(T_F) - x_goal| (rad, rad/s, rad/s^2)");
}

ParamSchema schema() { return binding().schema(); }

std::unique_ptr<recede::PluginObject> create(const Params& p, recede::Context& context) {
  const ConvexMpcParams o = binding().bind(p);
  const std::filesystem::path& file = o.regions_file;
  if (file.empty()) p.fail("regions_file", "a region file is required");
  recede::regions::RegionSet set = recede::regions::load_regions(file, context.robot().dof());
  if (!set.joint_names.empty() && set.joint_names != context.robot().joint_names())
    p.fail("regions_file",
           "the regions in '" + file.string() + "' are for other joints than the robot's");
  auto c = std::make_unique<recede::regions::ConvexRegionMpc>(
      static_cast<const recede::regions::ConvexMpcOptions&>(o), std::move(set),
      "mpc.convex_regions");
  const std::string& cp = o.check_collision_plugin;
  if (!cp.empty())
    c->set_collision_check(
        context.make_collision(cp, recede::ConfigNode::make_map({}, "check_collision_params")));
  return c;
}

}  // namespace

RECEDE_PLUGIN(mpc_convex_regions,
              (recede::PluginInfo{.kind = recede::Kind::kController,
                                  .name = "mpc.convex_regions",
                                  .version = "0.1.0",
                                  .description = "jerk-model MPC through a chain of convex "
                                                 "joint-space regions (region constraints at "
                                                 "every knot, ADMM)",
                                  .properties = recede::Property::kDeterministic,
                                  .schema = &schema,
                                  .create = &create}))
