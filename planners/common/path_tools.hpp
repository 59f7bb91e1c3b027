#pragma once
// Shared planner utilities: seeding, endpoint checks, path post-processing (shortcutting and
// redundant-waypoint removal, both with the collision backend's motion check) and the final
// fine-resolution re-check every planner applies before returning a path.
// Units: joint positions [rad]; resolutions are the largest per-joint step between checked
// samples [rad] (CollisionChecker::motion_valid semantics). Threading: functions use only their
// arguments; pass one checker per thread.
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <recede/param_binding.hpp>
#include <recede/params.hpp>
#include <recede/planner.hpp>
#include <recede/types.hpp>

namespace recede::planners {

/// splitmix64-style mix of the problem's seed and a plugin `seed` offset (deterministic).
std::uint64_t mix_seed(std::uint64_t problem_seed, std::uint64_t offset) noexcept;

/// Euclidean joint-space length of a path [rad].
double path_length(const Path& path);

/// The resolution of the independent validator (`recede run`, `recede bench`) [rad]: a path that
/// passes a final re-check at it passes the validator's check with the same backend (same
/// samples: ceil(span / resolution) segments per edge, endpoints included).
inline constexpr double kValidatorResolutionRad = 0.005;
/// The default final re-check resolution [rad]: finer than the validator's, as fine as the
/// conformance suite's independent check of planner paths (SuiteOptions::fine_resolution_rad),
/// which a re-check at 0.005 rad fails (rrt on planner.wall: an edge grazing between samples).
inline constexpr double kDefaultFinalCheckResolutionRad = 0.001;

/// Post-processing options; the planner parameters of postprocess_binding() (field = YAML key,
/// except lazy_factor: key postprocess_lazy_factor, prefixed to tell it from a planner's own
/// lazy_search_factor in the one parameter list).
struct PostProcessOptions {
  int shortcut_iterations = 100;  ///< random shortcut attempts (0 = none)
  int shortcut_idle_limit = 0;  ///< stop after this many non-shortening attempts in a row (0: off)
  double shortcut_range_ratio = 1.0;  ///< max distance of a shortcut's points / path length
  /// A shortcut is tried only when it would shorten the path by at least this much [rad].
  double shortcut_min_gain_rad = 0.01;
  /// > 1: accept candidates on a check this many times coarser, verify the result at the final
  /// resolution, redo at full resolution if that fails (0, 1: off).
  int lazy_factor = 4;
  bool simplify = true;  ///< remove redundant waypoints (collinear or skippable); false: keep all
  /// Motion-check resolution of new edges [rad]; not a parameter here: the planner's own
  /// resolution_rad, copied in by the planner.
  double resolution_rad = 0.005;
  /// Resolution of the final re-check of every edge of the returned path [rad]; the finer of
  /// this and resolution_rad is used.
  double final_check_resolution_rad = kDefaultFinalCheckResolutionRad;
  /// false (set by a caller, not a parameter): when the lazy steps' result fails the final check,
  /// postprocess restores the path and returns false at once (no redo at full resolution, no
  /// re-check of the input) — for an input path that is itself not yet checked at the final
  /// resolution (rrt's lazy search).
  bool fallback = true;
};

/// The post-processing parameters (shortcut_*, postprocess_lazy_factor, simplify,
/// final_check_resolution_rad), to nest in a planner's binding; the planner declares
/// `resolution_rad` itself.
ParamBinding<PostProcessOptions> postprocess_binding();

/// Edges (a, b) one checker passed at one resolution, compared bit for bit (the motion check is
/// deterministic, so the verdict of a repeat is known). A short list: linear lookups.
class VerifiedEdges {
 public:
  bool contains(const JointVector& a, const JointVector& b) const;
  void add(const JointVector& a, const JointVector& b);

 private:
  std::vector<std::pair<JointVector, JointVector>> edges_;
};

/// Drops consecutive duplicates and exactly collinear interior waypoints (no collision checks:
/// the swept set is unchanged). Returns the number of waypoints removed.
int remove_collinear(Path& path, double tol = 1e-9);

/// Drops waypoints a straight edge can skip: from each kept waypoint, the edge to the last
/// waypoint if it passes the motion check, else a bisection over the waypoints in between for
/// one the edge to which passes (~log2(size) checks per kept waypoint). Endpoints are kept.
/// Returns the number removed.
/// `confirm_resolution_rad` > 0: an accepted removal is confirmed at that (finer) resolution
/// too, so the result passes a final check at it.
/// `verified` (optional) receives every accepted edge.
int remove_redundant(Path& path, CollisionChecker& checker, double resolution_rad,
                     const Termination* termination = nullptr, double confirm_resolution_rad = 0.0,
                     VerifiedEdges* verified = nullptr);

/// Random shortcutting: `iterations` times picks two random points along the path (by arc
/// length, possibly inside edges) and replaces the stretch between them with a straight edge
/// when it passes the motion check. Endpoints are kept. Returns the number of accepted shortcuts.
/// `confirm_resolution_rad` as for remove_redundant (optimised edges tend to graze obstacles
/// between coarse samples; the confirmation keeps them out of the result).
/// `idle_limit` > 0: stop after that many attempts in a row that did not shorten the path.
/// `range_ratio` < 1: the two points are at most that fraction of the path length apart (OMPL's
/// rangeRatio: shorter candidates, more often valid); >= 1: anywhere (two uniform draws).
/// `min_gain_rad`: a candidate is motion-checked only if it shortens the path by at least this
/// much [rad] (0: by more than rounding).
int shortcut(Path& path, CollisionChecker& checker, double resolution_rad, int iterations,
             std::mt19937_64& rng, const Termination* termination = nullptr,
             double confirm_resolution_rad = 0.0, int idle_limit = 0,
             VerifiedEdges* verified = nullptr, double range_ratio = 1.0,
             double min_gain_rad = 0.0);

/// True when every edge passes checker.motion_valid at resolution_rad (the verdict is exactly
/// that). Order, so a bad edge is found early: every waypoint first, then each edge's motion
/// check at 8x the resolution across the whole path, then each edge's motion_valid. Edges in
/// `verified` (passed by this checker at this resolution) are not re-checked. On failure
/// *bad_edge (if given) receives the index of a failing edge (the first one found, not
/// necessarily the lowest index). Edges in `prechecked` (passed by this checker at a coarser
/// resolution, e.g. a lazy post-processing step's) skip the waypoint and coarse passes, which
/// could only repeat that result; their full check still decides.
bool path_valid(const Path& path, CollisionChecker& checker, double resolution_rad,
                int* bad_edge = nullptr, const VerifiedEdges* verified = nullptr,
                const VerifiedEdges* prechecked = nullptr);

/// Samples a motion check of every edge at resolution_rad visits (per edge ceil(span/res) + 1).
double fine_check_samples(const Path& path, double resolution_rad);

/// Seconds per sample of checker.motion_valid at resolution_rad, measured now on the first 16
/// samples of the path's first edge, fastest of three (0 for a path without an edge).
double motion_check_cost_s(const Path& path, CollisionChecker& checker, double resolution_rad);

/// Applies the options to a valid path: simplify, shortcut, simplify again, then re-checks every
/// edge at the finest resolution. If the processed path fails the final check the input path is
/// re-checked and returned instead; if that fails too, returns false (path unchanged). The
/// termination only stops the optional steps, which end early enough for the final check (its
/// time estimated from the measured cost of a check); the final check always runs.
/// `known` (optional): edges this checker already passed at the finest resolution (the final
/// re-check skips them while they stay in the path).
bool postprocess(Path& path, CollisionChecker& checker, const PostProcessOptions& options,
                 std::mt19937_64& rng, const Termination* termination,
                 std::map<std::string, double>* stats = nullptr,
                 const VerifiedEdges* known = nullptr);

/// Checks start and goal (size, limits, collision). Returns a filled result with kInvalidStart
/// or kInvalidGoal when one is bad, nullopt when both are fine. Throws std::invalid_argument on
/// misuse (no checker or limits, wrong sizes).
std::optional<PlanResult> check_endpoints(const PlanningProblem& problem, const char* planner);

}  // namespace recede::planners
