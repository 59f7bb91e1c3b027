#include "path_tools.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include <recede/collision.hpp>
#include <recede/joint_limits.hpp>

namespace recede::planners {

std::uint64_t mix_seed(std::uint64_t problem_seed, std::uint64_t offset) noexcept {
  std::uint64_t z = problem_seed + 0x9E3779B97F4A7C15ULL * (offset + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double path_length(const Path& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

ParamBinding<PostProcessOptions> postprocess_binding() {
  using O = PostProcessOptions;
  return ParamBinding<O>()
      .integer("shortcut_iterations", &O::shortcut_iterations, 0, 1e7,
               "random shortcut attempts on the found path (seeded, motion-checked; 0 = none)")
      .integer("shortcut_idle_limit", &O::shortcut_idle_limit, 0, 1e7,
               "stop shortcutting after this many attempts in a row that did not shorten the "
               "path (0 = run all shortcut_iterations; OMPL's maxEmptySteps)")
      .integer("postprocess_lazy_factor", &O::lazy_factor, 0, 64,
               "accept shortcut / redundant-waypoint candidates on a motion check this many times "
               "coarser than resolution_rad; the final re-check verifies every edge at the final "
               "resolution and, if one fails, the steps are redone at full resolution (0, 1 = off)")
      .real("shortcut_range_ratio", &O::shortcut_range_ratio, "", 1e-3, 1.0,
            "a random shortcut's two points are at most this fraction of the path length apart "
            "(OMPL's rangeRatio is 0.33; 1 = anywhere on the path)")
      .real("shortcut_min_gain_rad", &O::shortcut_min_gain_rad, "rad", 0.0, 10.0,
            "a random shortcut is tried only if it would shorten the path by at least this much "
            "(joint-space length; 0 = any shortening)")
      .boolean("simplify", &O::simplify,
               "remove redundant waypoints (collinear, or skippable by a valid straight edge)")
      .real("final_check_resolution_rad", &O::final_check_resolution_rad, "rad", 1e-5, 0.1,
            "every edge of the returned path is re-checked at the finer of this and "
            "resolution_rad (0.005 = the independent validator's: 2-3x cheaper on meshes)");
}

int remove_collinear(Path& path, double tol) {
  if (path.size() < 2) return 0;
  const std::size_t before = path.size();
  Path distinct;  // consecutive duplicates dropped; the exact endpoints kept
  distinct.reserve(path.size());
  distinct.push_back(path.front());
  for (std::size_t i = 1; i + 1 < path.size(); ++i)
    if ((path[i] - distinct.back()).norm() > tol) distinct.push_back(path[i]);
  if (distinct.size() > 1 && (path.back() - distinct.back()).norm() <= tol) distinct.pop_back();
  distinct.push_back(path.back());
  Path out;
  out.reserve(distinct.size());
  out.push_back(distinct.front());
  for (std::size_t i = 1; i + 1 < distinct.size(); ++i) {
    const JointVector& a = out.back();
    const JointVector& b = distinct[i];
    const JointVector ac = distinct[i + 1] - a;
    const double len2 = ac.squaredNorm();
    if (len2 > 0.0) {
      const double t = (b - a).dot(ac) / len2;
      if (t > 0.0 && t < 1.0 && (a + t * ac - b).norm() <= tol) continue;  // on the segment
    }
    out.push_back(b);
  }
  out.push_back(distinct.back());
  path = std::move(out);
  return static_cast<int>(before - path.size());
}

int remove_redundant(Path& path, CollisionChecker& checker, double resolution_rad,
                     const Termination* termination, double confirm_resolution_rad,
                     VerifiedEdges* verified) {
  if (path.size() < 3) return 0;
  const std::size_t n = path.size();
  // An accepted edge passes the motion check (and the confirmation at the finer resolution).
  auto passes = [&](const JointVector& a, const JointVector& b) {
    if (termination != nullptr && termination->expired()) return false;
    if (!checker.motion_valid(a, b, resolution_rad)) return false;
    if (confirm_resolution_rad > 0.0 && confirm_resolution_rad < resolution_rad &&
        !checker.motion_valid(a, b, confirm_resolution_rad))
      return false;
    if (verified != nullptr) verified->add(a, b);
    return true;
  };
  Path out{path.front()};
  // From each kept waypoint a: the last waypoint if the edge to it passes, else a bisection
  // between a + 1 (its own edge, part of the valid input) and the last waypoint for a farther
  // waypoint the edge to which passes (not necessarily the farthest: validity is not monotone).
  std::size_t a = 0;
  while (a + 1 < n) {
    std::size_t reach = a + 1;
    if (n - 1 > reach && passes(path[a], path[n - 1])) {
      reach = n - 1;
    } else {
      std::size_t fails = n - 1;
      while (fails - reach > 1) {
        const std::size_t mid = reach + (fails - reach) / 2;
        (passes(path[a], path[mid]) ? reach : fails) = mid;
      }
    }
    out.push_back(path[reach]);
    a = reach;
  }
  path = std::move(out);
  return static_cast<int>(n - path.size());
}

namespace {

/// The point at arc length s along the path, and the index of the edge it lies on.
JointVector point_at(const Path& path, const std::vector<double>& cumulative, double s,
                     std::size_t& edge) {
  auto it = std::upper_bound(cumulative.begin(), cumulative.end(), s);
  std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - cumulative.begin(), 1));
  i = std::min(i, path.size() - 1);
  edge = i - 1;  // between path[i-1] and path[i]
  const double len = cumulative[i] - cumulative[i - 1];
  const double t = len > 0.0 ? std::clamp((s - cumulative[i - 1]) / len, 0.0, 1.0) : 0.0;
  return path[i - 1] + t * (path[i] - path[i - 1]);
}

}  // namespace

int shortcut(Path& path, CollisionChecker& checker, double resolution_rad, int iterations,
             std::mt19937_64& rng, const Termination* termination, double confirm_resolution_rad,
             int idle_limit, VerifiedEdges* verified, double range_ratio, double min_gain_rad) {
  int accepted = 0;
  int idle = 0;  // attempts since the last accepted shortcut
  std::vector<double> cumulative;
  for (int it = 0; it < iterations && path.size() >= 3; ++it, ++idle) {
    if (idle_limit > 0 && idle >= idle_limit) break;
    if (termination != nullptr && termination->expired()) break;
    cumulative.assign(path.size(), 0.0);
    for (std::size_t i = 1; i < path.size(); ++i)
      cumulative[i] = cumulative[i - 1] + (path[i] - path[i - 1]).norm();
    const double total = cumulative.back();
    if (!(total > 0.0)) break;
    std::uniform_real_distribution<double> u(0.0, total);
    double s0 = u(rng), s1 = 0.0;
    if (range_ratio >= 1.0) {
      s1 = u(rng);
    } else {
      const double r = range_ratio * total;
      s1 = std::clamp(s0 + std::uniform_real_distribution<double>(-r, r)(rng), 0.0, total);
    }
    if (s0 > s1) std::swap(s0, s1);
    std::size_t e0 = 0, e1 = 0;
    const JointVector a = point_at(path, cumulative, s0, e0);
    const JointVector b = point_at(path, cumulative, s1, e1);
    if (e0 == e1) continue;  // same edge: already straight
    // The replacement must be shorter than the stretch it replaces by at least min_gain_rad
    // (and by more than rounding): a corner cut by less is not worth its motion check, and the
    // two waypoints it would add make later shortcuts less likely to pass.
    if ((b - a).norm() >= (s1 - s0) - std::max(min_gain_rad, 1e-9)) continue;
    if (!checker.motion_valid(a, b, resolution_rad)) continue;
    if (confirm_resolution_rad > 0.0 && confirm_resolution_rad < resolution_rad &&
        !checker.motion_valid(a, b, confirm_resolution_rad))
      continue;
    if (verified != nullptr) verified->add(a, b);
    Path out;
    out.reserve(path.size());
    out.insert(out.end(), path.begin(), path.begin() + static_cast<std::ptrdiff_t>(e0) + 1);
    if ((a - out.back()).norm() > 1e-12) out.push_back(a);
    if ((b - path[e1 + 1]).norm() > 1e-12) out.push_back(b);
    out.insert(out.end(), path.begin() + static_cast<std::ptrdiff_t>(e1) + 1, path.end());
    path = std::move(out);
    ++accepted;
    idle = -1;  // the loop's ++idle makes it 0
  }
  return accepted;
}

bool VerifiedEdges::contains(const JointVector& a, const JointVector& b) const {
  for (const auto& [x, y] : edges_)
    if (x == a && y == b) return true;
  return false;
}

void VerifiedEdges::add(const JointVector& a, const JointVector& b) {
  if (!contains(a, b)) edges_.emplace_back(a, b);
}

bool path_valid(const Path& path, CollisionChecker& checker, double resolution_rad, int* bad_edge,
                const VerifiedEdges* verified, const VerifiedEdges* prechecked) {
  auto fail = [bad_edge](std::size_t edge) {
    if (bad_edge != nullptr) *bad_edge = static_cast<int>(edge);
    return false;
  };
  if (path.empty()) return true;
  const std::size_t n = path.size();
  // kKnown: this checker already passed the edge at exactly this resolution (the same samples, so
  // the same verdict): nothing to re-check, endpoints included. kPrechecked: passed at a coarser
  // resolution: only step 3 runs for it.
  enum : char { kUnknown, kPrechecked, kKnown };
  std::vector<char> known(n > 1 ? n - 1 : 0, kUnknown);
  for (std::size_t e = 0; e + 1 < n; ++e) {
    if (verified != nullptr && verified->contains(path[e], path[e + 1]))
      known[e] = kKnown;
    else if (prechecked != nullptr && prechecked->contains(path[e], path[e + 1]))
      known[e] = kPrechecked;
  }
  auto waypoint_known = [&](std::size_t i) {  // an endpoint of a known or prechecked edge
    return (i > 0 && known[i - 1] != kUnknown) || (i + 1 < n && known[i] != kUnknown);
  };
  // 1. Every waypoint (an edge's endpoints are part of its motion check).
  for (std::size_t i = 0; i < n; ++i)
    if (!waypoint_known(i) && checker.in_collision(path[i])) return fail(i == 0 ? 0 : i - 1);
  if (n == 1) return true;
  // 2. A coarse pass over the whole path (each unknown edge's motion check at kCoarseFactor x
  // the resolution: few samples, batched where the backend batches), so a collision anywhere on
  // the path is usually found before the full checks of the valid edges before it. Only a
  // heuristic for failing early: the verdict is step 3's.
  constexpr double kCoarseFactor = 8.0;
  for (std::size_t e = 0; e + 1 < n; ++e) {
    if (known[e] != kUnknown) continue;
    const double span = (path[e + 1] - path[e]).cwiseAbs().maxCoeff();
    if (span > kCoarseFactor * resolution_rad &&
        !checker.motion_valid(path[e], path[e + 1], kCoarseFactor * resolution_rad))
      return fail(e);
  }
  // 3. The verdict: the backend's own motion check of every edge at the full resolution.
  for (std::size_t i = 1; i < n; ++i)
    if (known[i - 1] != kKnown && !checker.motion_valid(path[i - 1], path[i], resolution_rad))
      return fail(i - 1);
  return true;
}

double fine_check_samples(const Path& path, double resolution_rad) {
  double n = 0;
  for (std::size_t i = 1; i < path.size(); ++i)
    n += std::ceil((path[i] - path[i - 1]).cwiseAbs().maxCoeff() / resolution_rad) + 1;
  return n;
}

double motion_check_cost_s(const Path& path, CollisionChecker& checker, double resolution_rad) {
  if (path.size() < 2) return 0.0;
  const JointVector d = path[1] - path[0];
  const double span = d.cwiseAbs().maxCoeff();
  if (!(span > 0)) return 0.0;
  constexpr int kSamples = 16;
  const double t = std::min(1.0, kSamples * resolution_rad / span);
  double best = 1e300;  // the fastest of three (a fresh checker's first query warms caches)
  for (int k = 0; k < 3; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    (void)checker.motion_valid(path[0], path[0] + t * d, resolution_rad);
    best = std::min(best,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best / std::max(1.0, std::ceil(t * span / resolution_rad) + 1);
}

bool postprocess(Path& path, CollisionChecker& checker, const PostProcessOptions& options,
                 std::mt19937_64& rng, const Termination* termination,
                 std::map<std::string, double>* stats, const VerifiedEdges* known) {
  const auto started = std::chrono::steady_clock::now();
  const std::uint64_t checks_before = checker.checks();
  const Path original = path;
  const double length_before = path_length(path);
  const double fine = std::min(options.resolution_rad, options.final_check_resolution_rad);
  // The final re-check always runs: the optional steps stop early enough for it (its estimated
  // time, x2.5 for load, from the measured cost of one check; shortening only makes it cheaper).
  std::optional<Termination> optional_steps;
  if (termination != nullptr && (options.simplify || options.shortcut_iterations > 0)) {
    const double reserve_s =
        2.5 * motion_check_cost_s(path, checker, fine) * fine_check_samples(path, fine);
    optional_steps.emplace(
        std::max(0.0, termination->time_limit_s() - termination->elapsed_s() - reserve_s));
    if (termination->expired()) optional_steps.emplace(0.0);
    termination = &*optional_steps;
    if (stats != nullptr) (*stats)["final_check_reserve_s"] = reserve_s;
  }
  // The optional steps at motion-check resolution `res`; `confirm` > 0 confirms accepted edges at
  // it, and `verified` (optional) collects the edges so confirmed. Returns {removed, shortcuts}.
  // simplify false keeps every waypoint, collinear ones too: merging two collinear edges makes
  // an edge with other samples, which the final check would have to check again (and the
  // caller's known edges would no longer be in the path).
  auto steps = [&](double res, double confirm, VerifiedEdges* verified) {
    int rem = 0;
    if (options.simplify) {
      rem = remove_collinear(path);  // first: remove_redundant then sees only corners
      rem += remove_redundant(path, checker, res, termination, confirm, verified);
    }
    int sc = 0;
    if (options.shortcut_iterations > 0) {
      sc = shortcut(path, checker, res, options.shortcut_iterations, rng, termination, confirm,
                    options.shortcut_idle_limit, verified, options.shortcut_range_ratio,
                    options.shortcut_min_gain_rad);
      // No accepted shortcut: the path is the one the first pass left, nothing more to remove.
      if (options.simplify && sc > 0)
        rem += remove_redundant(path, checker, res, termination, confirm, verified);
      if (options.simplify) rem += remove_collinear(path);
    }
    return std::pair<int, int>{rem, sc};
  };
  // Edges the final check may skip: the caller's known ones, then those the steps confirm.
  auto seeded = [known] { return known != nullptr ? *known : VerifiedEdges{}; };
  int removed = 0, shortcuts = 0;
  bool ok = false, lazy_redone = false;
  double final_s = 0.0;
  std::uint64_t final_checks = 0;
  // path_valid, timed: the final re-check's share of the post-processing (stats).
  auto final_check = [&](const VerifiedEdges* skip, const VerifiedEdges* prechecked = nullptr) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t c0 = checker.checks();
    const bool valid = path_valid(path, checker, fine, nullptr, skip, prechecked);
    final_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    final_checks += checker.checks() - c0;
    return valid;
  };
  const bool optional = options.simplify || options.shortcut_iterations > 0;
  if (optional && options.lazy_factor > 1) {
    // Lazy: candidates accepted on a check lazy_factor x coarser; the final re-check below
    // verifies every edge at `fine`; if one fails, the steps are redone at full resolution.
    // (`lazy` collects the edges the steps accepted: the final check only re-checks them fine.)
    VerifiedEdges lazy;
    std::tie(removed, shortcuts) = steps(options.resolution_rad * options.lazy_factor, 0.0, &lazy);
    ok = final_check(known, &lazy);
    if (!ok && !options.fallback) {
      path = original;
      if (stats != nullptr) (*stats)["lazy_attempt_failed"] = 1.0;
      return false;
    }
    if (!ok) {
      lazy_redone = true;
      path = original;
      VerifiedEdges verified = seeded();
      std::tie(removed, shortcuts) = steps(options.resolution_rad, fine, &verified);
      ok = final_check(&verified);
    }
  } else if (!optional) {
    ok = final_check(known);  // nothing changes the path: the caller's known edges as they are
  } else {
    // Edges accepted below are checked at `fine` (directly or by the confirmation): the final
    // check skips them (same checker, same samples, same verdict).
    VerifiedEdges verified = seeded();
    std::tie(removed, shortcuts) = steps(options.resolution_rad, fine, &verified);
    ok = final_check(&verified);
  }
  bool reverted = false;
  if (!ok && path != original) {
    path = original;
    reverted = true;
    ok = final_check(known);
  }
  if (stats != nullptr) {
    (*stats)["final_check_s"] = final_s;
    (*stats)["final_check_checks"] = static_cast<double>(final_checks);
    (*stats)["path_length_raw_rad"] = length_before;
    (*stats)["path_length_rad"] = path_length(path);
    (*stats)["waypoints_removed"] = removed;
    (*stats)["shortcuts_accepted"] = shortcuts;
    (*stats)["final_check_resolution_rad"] = fine;
    (*stats)["final_check_reverted"] = reverted ? 1.0 : 0.0;
    (*stats)["lazy_redone"] = lazy_redone ? 1.0 : 0.0;
    (*stats)["postprocess_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    (*stats)["postprocess_checks"] = static_cast<double>(checker.checks() - checks_before);
  }
  return ok;
}

std::optional<PlanResult> check_endpoints(const PlanningProblem& problem, const char* planner) {
  if (problem.checker == nullptr || problem.limits == nullptr)
    throw std::invalid_argument(std::string(planner) + ": the problem needs a checker and limits");
  const int dof = problem.limits->dof();
  if (problem.start.size() != dof || problem.goal.size() != dof)
    throw std::invalid_argument(std::string(planner) +
                                ": start/goal size differs from the limits' " +
                                std::to_string(dof) + " joints");
  PlanResult r;
  if (!problem.limits->contains(problem.start)) {
    r.status = PlanStatus::kInvalidStart;
    r.message = "start outside the joint limits";
  } else if (problem.checker->in_collision(problem.start)) {
    r.status = PlanStatus::kInvalidStart;
    r.message = "start in collision";
  } else if (!problem.limits->contains(problem.goal)) {
    r.status = PlanStatus::kInvalidGoal;
    r.message = "goal outside the joint limits";
  } else if (problem.checker->in_collision(problem.goal)) {
    r.status = PlanStatus::kInvalidGoal;
    r.message = "goal in collision";
  } else {
    return std::nullopt;
  }
  return r;
}

}  // namespace recede::planners
