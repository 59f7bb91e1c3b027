// controller: mpc.convex_regions — parameter schema and factory (see convex_mpc.hpp).
#include <recede/context.hpp>
#include <recede/plugin_export.hpp>
#include <recede/robot_model.hpp>

#include "convex_mpc.hpp"

namespace {

using recede::Params;
using recede::ParamSchema;

ParamSchema schema() {
  ParamSchema s;
  s.path("regions_file", "",
         "YAML file of convex regions (recede regions generate); the chain from the start's "
         "region to the goal's is found in its region graph",
         true);
  s.integer("horizon", 20, 3, 200, "N: knots of the shrinking horizon h = (T_F - t)/N");
  s.real("recalc_period_s", 0.02, "s", 1e-3, 1.0, "re-solve period (whole control periods)");
  s.real("final_solve_below_s", 0.05, "s", 0.0, 10.0,
         "the last re-solve is at most this long before T_F, then played out exactly");
  s.real("final_time_s", 0.0, "s", 0.0, 3600.0,
         "T_F; 0 = time_factor x the chain's stop-and-go duration (then x1.25 until the "
         "closed-loop check passes)");
  s.real("time_factor", 1.5, "", 0.1, 10.0, "T_F / stop-and-go duration of the region chain");
  s.integer("max_time_attempts", 5, 1, 50, "closed-loop checks (T_F x 1.25 after each failure)");
  s.boolean("check_closed_loop", true,
            "simulate the closed loop in start() on the exact kinematic model (every QP solved, "
            "limits, goal reached, every 1 kHz sample inside the chain's regions)");
  s.integer("substeps", 4, 1, 16,
            "constrained points per knot interval (the region tightening shrinks with its square)");
  s.real("region_margin_rad", 0.0, "rad", 0.0, 0.5, "extra tightening of every region face");
  s.boolean("use_region_margin", true,
            "credit the regions' growth margin (margin_rad of the region file) against the "
            "deviation of the motion between constrained points (docs/convex_regions.md)");
  s.real("region_tolerance_rad", 1e-3, "rad", 0.0, 0.1,
         "closed-loop check: accepted distance of a sample outside the chain's regions");
  s.real("interior_margin_rad", 0.01, "rad", 0.0, 0.5,
         "intersection points of the region graph keep this inside both regions");
  s.reals("q_weight", "[1.0, 1.0, 1.0]", "", 0.0, 1e12,
          "state weight per joint: q [1/rad^2], qd [s^2/rad^2], qdd [s^4/rad^2]", 3);
  s.real("r_weight", 1e-6, "s^6/rad^2", 1e-12, 1e6, "jerk weight (every joint)");
  s.real("limit_margin_rel", 1e-2, "", 0.0, 0.5,
         "QP velocity and acceleration bounds are the limits times (1 - this)");
  s.real("position_margin_rad", 1e-4, "rad", 0.0, 0.1, "QP joint-limit bounds tightened by this");
  s.choice("qp_solver", "ipm", {"ipm", "admm"},
           "QP solver for the region-constrained QP: ipm (sparse interior point, converges in "
           "tens of iterations) or admm (OSQP-style, the admm_* parameters)");
  s.real("admm_eps", 1e-5, "", 1e-12, 1e-2, "ADMM: eps_abs = eps_rel");
  s.integer("admm_max_iter", 4000, 10, 10000000, "ADMM: iteration cap");
  s.boolean("admm_polish", true, "ADMM: solution polishing");
  s.string("check_collision_plugin", "fcl",
           "collision plugin (default parameters) that checks the chain, the first plan and the "
           "closed loop in start() every check_resolution_rad; empty = off (the regions are only "
           "probabilistically free)");
  s.removed("collision_stride",
            "it had no effect: the collision checks step by check_resolution_rad (delete the key)");
  s.real("check_resolution_rad", 0.005, "rad", 1e-5, 0.5,
         "collision checks of the chain segments, the first plan and the closed loop in start() "
         "are at most this far apart (max-norm)");
  s.boolean("refine", true,
            "counterexample-guided refinement: a collision found by those checks cuts the chain "
            "region holding it (a separating face through the collision boundary) and the chain "
            "is re-derived and re-checked, instead of refusing the task");
  s.integer("refine_max_cuts", 60, 0, 100000, "refinement: cap on added faces");
  s.real("refine_time_limit_s", 60.0, "s", 0.0, 3600.0, "refinement: wall-time cap");
  s.integer("refine_max_regrow", 8, 0, 1000,
            "refinement: regions grown (IRIS-ZO growth) at the last free configuration before a "
            "collision when a cut loses the start-goal chain");
  s.real("goal_limit_margin_rad", 1e-5, "rad", 0.0, 1e-2,
         "the QP's goal is moved this far inside the position limits when it lies on one");
  s.integer("collision_fraction_samples", 200, 0, 1000000,
            "hit-and-run samples per chain region for the reported collision-fraction estimate");
  s.boolean("limits_between_knots", true,
            "velocity/acceleration rows at the exact extrema of the motion between knots (lazy)");
  s.real("terminal_tolerance", 5e-4, "", 1e-12, 1.0,
         "closed-loop check: accepted |x(T_F) - x_goal| (rad, rad/s, rad/s^2)");
  return s;
}

std::unique_ptr<recede::PluginObject> create(const Params& p, recede::Context& context) {
  recede::regions::ConvexMpcOptions o;
  o.horizon = static_cast<int>(p.get_int("horizon"));
  o.recalc_period_s = p.get_real("recalc_period_s");
  o.final_solve_below_s = p.get_real("final_solve_below_s");
  o.final_time_s = p.get_real("final_time_s");
  o.time_factor = p.get_real("time_factor");
  o.max_time_attempts = static_cast<int>(p.get_int("max_time_attempts"));
  o.check_closed_loop = p.get_bool("check_closed_loop");
  o.substeps = static_cast<int>(p.get_int("substeps"));
  o.region_margin_rad = p.get_real("region_margin_rad");
  o.interior_margin_rad = p.get_real("interior_margin_rad");
  o.use_region_margin = p.get_bool("use_region_margin");
  o.region_tolerance_rad = p.get_real("region_tolerance_rad");
  const auto& w = p.get_reals("q_weight");
  for (int i = 0; i < 3; ++i) o.q_weight[i] = w[static_cast<std::size_t>(i)];
  o.r_weight = p.get_real("r_weight");
  o.limit_margin_rel = p.get_real("limit_margin_rel");
  o.position_margin_rad = p.get_real("position_margin_rad");
  o.qp_solver = p.get_string("qp_solver");
  o.admm_eps = p.get_real("admm_eps");
  o.admm_max_iter = static_cast<int>(p.get_int("admm_max_iter"));
  o.admm_polish = p.get_bool("admm_polish");
  o.terminal_tolerance = p.get_real("terminal_tolerance");
  o.check_resolution_rad = p.get_real("check_resolution_rad");
  o.refine = p.get_bool("refine");
  o.refine_max_cuts = static_cast<int>(p.get_int("refine_max_cuts"));
  o.refine_time_limit_s = p.get_real("refine_time_limit_s");
  o.refine_max_regrow = static_cast<int>(p.get_int("refine_max_regrow"));
  o.goal_limit_margin_rad = p.get_real("goal_limit_margin_rad");
  o.collision_fraction_samples = static_cast<int>(p.get_int("collision_fraction_samples"));
  o.limits_between_knots = p.get_bool("limits_between_knots");
  const std::filesystem::path file = p.get_path("regions_file");
  if (file.empty()) p.fail("regions_file", "a region file is required");
  recede::regions::RegionSet set = recede::regions::load_regions(file, context.robot().dof());
  if (!set.joint_names.empty() && set.joint_names != context.robot().joint_names())
    p.fail("regions_file",
           "the regions in '" + file.string() + "' are for other joints than the robot's");
  auto c =
      std::make_unique<recede::regions::ConvexRegionMpc>(o, std::move(set), "mpc.convex_regions");
  const std::string& cp = p.get_string("check_collision_plugin");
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
