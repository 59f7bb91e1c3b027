#pragma once
// Planner cases: reference problems on the Panda. A solved path must start and end exactly at the
// start and goal, stay within the limits, and be collision-free under an independent `fcl`
// instance checking every edge at SuiteOptions::fine_resolution_rad. Where no path exists the
// planner must return the right failure status (never throw or crash), and it must respect its
// time limit. Planners with the property probabilistically_complete must also solve the
// wall and narrow-passage problems (within SuiteOptions::complete_time_limit_s); for the others
// an unsolved problem is a PASS with a note.
#include <chrono>

#include <recede/conformance/common_suite.hpp>

namespace recede::conformance {

enum class Expect { kSolvable, kMaybeSolvable, kInvalidStart, kInvalidGoal, kNoPath };

struct PlannerProblem {
  std::string name;
  Scene scene;
  JointVector start, goal;
  Expect expect = Expect::kSolvable;
};

inline PlannerProblem planner_problem(const Harness& h, const std::string& which) {
  const JointVector ready = jv({0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785});
  const JointVector free_goal = jv({1.0, 0.3, 0.3, -1.8, 0.2, 2.0, 0.5});
  const JointVector right = jv({-1.2, 0.5, 0.0, -1.6, 0.0, 2.1, 0.785});
  const JointVector left = jv({1.2, 0.5, 0.0, -1.6, 0.0, 2.1, 0.785});
  PlannerProblem p;
  p.name = which;
  if (which == "free") {
    p = {which, reference_scene(SceneId::kEmpty), ready, free_goal, Expect::kSolvable};
  } else if (which == "wall") {
    p = {which, reference_scene(SceneId::kWall), right, left, Expect::kMaybeSolvable};
  } else if (which == "narrow_passage") {
    p = {which, reference_scene(SceneId::kNarrow), right, left, Expect::kMaybeSolvable};
  } else if (which == "start_in_collision") {
    Scene s;
    s.add(sphere("on_start", 0.08, h.link_position(ready, "panda_link5")));
    p = {which, s, ready, free_goal, Expect::kInvalidStart};
  } else if (which == "goal_in_collision") {
    Scene s;
    s.add(sphere("on_goal", 0.08, h.link_position(free_goal, "panda_link5")));
    p = {which, s, ready, free_goal, Expect::kInvalidGoal};
  } else if (which == "goal_outside_limits") {
    JointVector g = free_goal;
    g[3] = h.limits().upper()[3] + 0.3;
    p = {which, reference_scene(SceneId::kEmpty), ready, g, Expect::kInvalidGoal};
  } else if (which == "unreachable") {
    // Elbow in the -y window at the start, in the +y window at the goal (see SceneId::kClosed).
    p = {which, reference_scene(SceneId::kClosed), jv({-1.5708, 1.2, 0.0, -1.2, 0.0, 2.2, 0.785}),
         jv({1.5708, 1.2, 0.0, -1.2, 0.0, 2.2, 0.785}), Expect::kNoPath};
  }
  return p;
}

/// Empty when `path` is a valid solution of `p`; else what is wrong.
inline std::string check_path(Harness& h, CollisionChecker& reference, const PlannerProblem& p,
                              const Path& path) {
  if (path.size() < 2)
    return "a solved path needs at least 2 waypoints, got " + std::to_string(path.size());
  for (std::size_t i = 0; i < path.size(); ++i)
    if (path[i].size() != h.dof() || !path[i].allFinite())
      return "waypoint " + std::to_string(i) + " is malformed (size or non-finite)";
  if (path.front() != p.start)
    return "the path does not start exactly at the start: " + str(path.front());
  if (path.back() != p.goal)
    return "the path does not end exactly at the goal: " + str(path.back());
  for (std::size_t i = 0; i < path.size(); ++i)
    if (!h.limits().contains(path[i], 1e-9))
      return "waypoint " + std::to_string(i) + " is outside the joint limits: " + str(path[i]);
  const double res = h.options().fine_resolution_rad;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const JointVector& a = path[i - 1];
    const JointVector& b = path[i];
    const double span = (b - a).cwiseAbs().maxCoeff();
    const int n = std::max(1, static_cast<int>(std::ceil(span / res)));
    for (int k = 0; k <= n; ++k) {
      const JointVector q = a + (b - a) * (static_cast<double>(k) / n);
      if (reference.in_collision(q))
        return "edge " + std::to_string(i - 1) + "->" + std::to_string(i) +
               " collides (independent fcl check at " + std::to_string(res) + " rad) at " + str(q);
    }
  }
  return {};
}

struct PlanRun {
  PlanResult result;
  double wall_s = 0.0;
};

inline PlanRun run_plan(Planner& planner, CollisionChecker& checker, const Harness& h,
                        const PlannerProblem& p, double time_limit_s, std::uint64_t seed) {
  PlanningProblem problem{p.start, p.goal, &checker, &h.limits(), seed};
  const auto t0 = std::chrono::steady_clock::now();
  PlanRun r;
  r.result = planner.plan(problem, Termination(time_limit_s));
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

inline bool plan_solved(PlanStatus s) { return s == PlanStatus::kSolved; }

/// The planner's own timing stats (keys starting with "time_"), for an overrun message.
inline std::string timing_stats(const PlanResult& r) {
  std::string out;
  char buf[96];
  for (const auto& [key, value] : r.stats)
    if (key.rfind("time_", 0) == 0) {
      std::snprintf(buf, sizeof buf, "%s%s=%.3f", out.empty() ? "" : ", ", key.c_str(), value);
      out += buf;
    }
  return out.empty() ? out : " (" + out + ")";
}

/// Runs the subject on one reference problem and judges the outcome.
inline CaseResult planner_case(Harness& h, const std::string& which) {
  const PlannerProblem p = planner_problem(h, which);
  auto reference = h.reference_checker(p.scene);
  // Sanity of the problem itself (a suite bug otherwise).
  const bool start_free = h.limits().contains(p.start) && !reference->in_collision(p.start);
  const bool goal_free = h.limits().contains(p.goal) && !reference->in_collision(p.goal);
  if (p.expect != Expect::kInvalidStart && !start_free)
    return fail("suite problem: the start is not valid");
  if (p.expect == Expect::kInvalidStart && start_free)
    return fail("suite problem: the start is valid");
  if ((p.expect == Expect::kSolvable || p.expect == Expect::kMaybeSolvable ||
       p.expect == Expect::kNoPath) &&
      !goal_free)
    return fail("suite problem: the goal is not valid");
  auto planner = h.make<Planner>(h.default_params(), p.scene, h.options().seed);
  auto checker = h.make_named<CollisionChecker>(Kind::kCollision, "fcl",
                                                ConfigNode::make_map({}, "params"), p.scene, 1);
  const bool complete = h.subject().has(Property::kProbabilisticallyComplete);
  const double limit = complete && p.expect == Expect::kMaybeSolvable
                           ? h.options().complete_time_limit_s
                           : h.options().planner_time_limit_s;
  PlanRun run;
  try {
    run = run_plan(*planner, *checker, h, p, limit, h.options().seed);
  } catch (const std::exception& e) {
    return fail(std::string("plan() threw (must return a status): ") + e.what());
  }
  const PlanStatus st = run.result.status;
  char timing[96];
  std::snprintf(timing, sizeof timing, " in %.3f s", run.wall_s);
  const double allowed =
      limit * (1 + h.options().time_limit_rel_slack) + h.options().time_limit_abs_slack_s;
  if (run.wall_s > allowed)
    return fail(std::string("plan() overran its time limit:") + timing + " for a " +
                std::to_string(limit) + " s limit" + timing_stats(run.result));
  if (plan_solved(st) || st == PlanStatus::kApproximate) {
    if (st == PlanStatus::kSolved) {
      const std::string bad = check_path(h, *reference, p, run.result.path);
      if (!bad.empty()) return fail("returned solved, but " + bad);
    }
    switch (p.expect) {
      case Expect::kInvalidStart:
        return fail(std::string("returned ") + to_string(st) + " for a start in collision");
      case Expect::kInvalidGoal:
        return fail(std::string("returned ") + to_string(st) + " for an invalid goal");
      case Expect::kNoPath:
        if (st == PlanStatus::kSolved)
          return fail(
              "returned a valid path for a problem the suite believes unreachable (suite "
              "problem?)");
        return pass(std::string("approximate (no exact path exists)") + timing);
      default:
        break;
    }
    if (st == PlanStatus::kApproximate)
      return p.expect == Expect::kSolvable
                 ? fail("only an approximate solution for a free-space problem")
                 : pass(std::string("approximate") + timing);
    return pass(std::to_string(run.result.path.size()) + " waypoints, verified" + timing);
  }
  // Not solved.
  switch (p.expect) {
    case Expect::kInvalidStart:
      return st == PlanStatus::kInvalidStart
                 ? pass(std::string("invalid_start") + timing)
                 : fail(std::string("expected invalid_start, got ") + to_string(st));
    case Expect::kInvalidGoal:
      return st == PlanStatus::kInvalidGoal
                 ? pass(std::string("invalid_goal") + timing)
                 : fail(std::string("expected invalid_goal, got ") + to_string(st));
    case Expect::kNoPath:
      if (st == PlanStatus::kInvalidStart || st == PlanStatus::kInvalidGoal)
        return fail(std::string("start and goal are valid, but it returned ") + to_string(st));
      return pass(std::string(to_string(st)) + timing);
    case Expect::kSolvable:
      return fail(std::string("did not solve a free-space problem: ") + to_string(st) + ": " +
                  run.result.message);
    case Expect::kMaybeSolvable:
      if (complete)
        return fail(std::string("declares probabilistically_complete but did not solve it in ") +
                    std::to_string(limit) + " s: " + to_string(st));
      if (st == PlanStatus::kInvalidStart || st == PlanStatus::kInvalidGoal)
        return fail(std::string("start and goal are valid, but it returned ") + to_string(st));
      return pass(std::string("not solved (") + to_string(st) +
                  "; allowed: the planner does not declare probabilistically_complete)");
  }
  return fail("unreachable");
}

inline CaseResult case_planner_free(Harness& h) { return planner_case(h, "free"); }
inline CaseResult case_planner_wall(Harness& h) { return planner_case(h, "wall"); }
inline CaseResult case_planner_narrow(Harness& h) { return planner_case(h, "narrow_passage"); }
inline CaseResult case_planner_start_collision(Harness& h) {
  return planner_case(h, "start_in_collision");
}
inline CaseResult case_planner_goal_collision(Harness& h) {
  return planner_case(h, "goal_in_collision");
}
inline CaseResult case_planner_goal_limits(Harness& h) {
  return planner_case(h, "goal_outside_limits");
}
inline CaseResult case_planner_unreachable(Harness& h) { return planner_case(h, "unreachable"); }

/// Respects a short time limit on a problem without a path.
inline CaseResult case_planner_time_limit(Harness& h) {
  const PlannerProblem p = planner_problem(h, "unreachable");
  auto planner = h.make<Planner>(h.default_params(), p.scene, h.options().seed);
  auto checker = h.reference_checker(p.scene);
  const double limit = 0.5;
  const PlanRun run = run_plan(*planner, *checker, h, p, limit, h.options().seed);
  const double allowed =
      limit * (1 + h.options().time_limit_rel_slack) + h.options().time_limit_abs_slack_s;
  char msg[160];
  std::snprintf(msg, sizeof msg, "%.3f s for a %.2f s limit (allowed %.3f s), status %s",
                run.wall_s, limit, allowed, to_string(run.result.status));
  if (run.wall_s > allowed) return fail(std::string("overran: ") + msg + timing_stats(run.result));
  if (run.result.status == PlanStatus::kSolved)
    return fail(std::string("solved an unreachable problem: ") + msg);
  return pass(msg);
}

/// OMPL's sequence: solve, clear, solve again (both valid).
inline CaseResult case_planner_solve_clear_solve(Harness& h) {
  const bool complete = h.subject().has(Property::kProbabilisticallyComplete);
  const PlannerProblem p = planner_problem(h, complete ? "wall" : "free");
  auto planner = h.make<Planner>(h.default_params(), p.scene, h.options().seed);
  auto checker = h.reference_checker(p.scene);
  auto reference = h.reference_checker(p.scene);
  for (int round = 0; round < 2; ++round) {
    if (round == 1) planner->clear();
    const PlanRun run =
        run_plan(*planner, *checker, h, p,
                 complete ? h.options().complete_time_limit_s : h.options().planner_time_limit_s,
                 h.options().seed + round);
    if (run.result.status != PlanStatus::kSolved)
      return fail("round " + std::to_string(round + 1) + " (" + p.name +
                  "): " + to_string(run.result.status));
    const std::string bad = check_path(h, *reference, p, run.result.path);
    if (!bad.empty()) return fail("round " + std::to_string(round + 1) + ": " + bad);
  }
  return pass("solve, clear, solve on '" + p.name + "'");
}

/// Same seed, fresh instances. A planner that declares `deterministic` must return the same
/// status and the same path. One that does not (multi-threaded, or anytime under a wall-clock
/// limit) is only required to return two valid results (a verified path or an honest failure
/// status); the identity part is then SKIPPED with that note.
inline CaseResult case_planner_determinism(Harness& h) {
  const PlannerProblem p = planner_problem(h, "wall");
  auto reference = h.reference_checker(p.scene);
  std::vector<PlanResult> results;
  for (int i = 0; i < 2; ++i) {
    auto planner = h.make<Planner>(h.default_params(), p.scene, h.options().seed);
    auto checker = h.reference_checker(p.scene);
    results.push_back(
        run_plan(*planner, *checker, h, p, h.options().planner_time_limit_s, 42).result);
  }
  if (!h.subject().has(Property::kDeterministic)) {
    for (int i = 0; i < 2; ++i) {
      const PlanResult& r = results[static_cast<std::size_t>(i)];
      const std::string run = "run " + std::to_string(i + 1) + ": ";
      if (r.status == PlanStatus::kSolved) {
        const std::string bad = check_path(h, *reference, p, r.path);
        if (!bad.empty()) return fail(run + "returned solved, but " + bad);
      } else if (r.status == PlanStatus::kInvalidStart || r.status == PlanStatus::kInvalidGoal) {
        return fail(run + "start and goal are valid, but it returned " + to_string(r.status));
      }
    }
    const bool same = results[0].status == results[1].status && results[0].path == results[1].path;
    return skip(std::string("does not declare deterministic: both runs valid (") +
                to_string(results[0].status) + ", " + to_string(results[1].status) + "; " +
                (same ? "identical" : "different") + "), identity not required");
  }
  if (results[0].status != results[1].status)
    return fail(std::string("same seed, different status: ") + to_string(results[0].status) +
                " vs " + to_string(results[1].status));
  if (results[0].path != results[1].path)
    return fail("same seed, different paths (" + std::to_string(results[0].path.size()) + " vs " +
                std::to_string(results[1].path.size()) + " waypoints)");
  return pass(std::string("identical ") + to_string(results[0].status) + " results");
}

}  // namespace recede::conformance
