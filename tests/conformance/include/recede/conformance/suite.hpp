#pragma once
// The whole conformance suite: every case with the kind it applies to. `recede conformance` runs
// each applicable case in its own child process; an out-of-tree test may call the bodies directly.
#include <recede/conformance/collision_suite.hpp>
#include <recede/conformance/common_suite.hpp>
#include <recede/conformance/controller_suite.hpp>
#include <recede/conformance/planner_suite.hpp>
#include <recede/conformance/scene_suite.hpp>
#include <recede/conformance/simulator_suite.hpp>

namespace recede::conformance {

inline const std::vector<Case>& all_cases() {
  static const std::vector<Case> cases = {
      {"common.metadata", true, Kind::kPlanner, &case_metadata},
      {"common.abi", true, Kind::kPlanner, &case_abi},
      {"common.default_construct", true, Kind::kPlanner, &case_default_construct},
      {"common.invalid_params", true, Kind::kPlanner, &case_invalid_params},
      {"common.lifecycle_memory", true, Kind::kPlanner, &case_lifecycle_memory},
      {"planner.free", false, Kind::kPlanner, &case_planner_free},
      {"planner.wall", false, Kind::kPlanner, &case_planner_wall},
      {"planner.narrow_passage", false, Kind::kPlanner, &case_planner_narrow},
      {"planner.start_in_collision", false, Kind::kPlanner, &case_planner_start_collision},
      {"planner.goal_in_collision", false, Kind::kPlanner, &case_planner_goal_collision},
      {"planner.goal_outside_limits", false, Kind::kPlanner, &case_planner_goal_limits},
      {"planner.unreachable", false, Kind::kPlanner, &case_planner_unreachable},
      {"planner.time_limit", false, Kind::kPlanner, &case_planner_time_limit},
      {"planner.solve_clear_solve", false, Kind::kPlanner, &case_planner_solve_clear_solve},
      {"planner.determinism", false, Kind::kPlanner, &case_planner_determinism},
      {"controller.point_to_point", false, Kind::kController, &case_controller_point_to_point},
      {"controller.path_tracking", false, Kind::kController, &case_controller_path_tracking},
      {"controller.goal_outside_limits", false, Kind::kController,
       &case_controller_goal_outside_limits},
      {"controller.zero_period", false, Kind::kController, &case_controller_zero_period},
      {"controller.determinism", false, Kind::kController, &case_controller_determinism},
      {"collision.agree_empty", false, Kind::kCollision, &case_collision_empty},
      {"collision.agree_boxes", false, Kind::kCollision, &case_collision_boxes},
      {"collision.agree_shelf", false, Kind::kCollision, &case_collision_shelf},
      {"collision.distance_sign", false, Kind::kCollision, &case_collision_distance_sign},
      {"collision.thread_safe", false, Kind::kCollision, &case_collision_thread_safe},
      {"collision.clone", false, Kind::kCollision, &case_collision_clone},
      {"collision.moving_obstacles", false, Kind::kCollision, &case_collision_moving_obstacles},
      {"collision.determinism", false, Kind::kCollision, &case_collision_determinism},
      {"scene.reference_files", false, Kind::kScene, &case_scene_reference_files},
      {"scene.malformed", false, Kind::kScene, &case_scene_malformed},
      {"scene.determinism", false, Kind::kScene, &case_scene_determinism},
      {"simulator.determinism", false, Kind::kSimulator, &case_simulator_determinism},
      {"simulator.rest", false, Kind::kSimulator, &case_simulator_rest},
      {"simulator.limit_events", false, Kind::kSimulator, &case_simulator_limit_events},
  };
  return cases;
}

/// Runs one case body, turning CaseEnd and exceptions into results (crashes are the runner's job).
inline CaseResult run_case(const Case& c, Harness& h) {
  try {
    return c.run(h);
  } catch (const CaseEnd& e) {
    return e.result;
  } catch (const std::exception& e) {
    return fail(std::string("exception: ") + e.what());
  } catch (...) {
    return fail("a non-standard exception");
  }
}

}  // namespace recede::conformance
