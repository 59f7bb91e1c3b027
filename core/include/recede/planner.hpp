#pragma once
// Planner: finds a collision-free joint-space path. As in OMPL, the problem (start, goal, checker,
// limits) is apart from the algorithm; plan() reports "no path" as a status and only throws on
// misuse.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>

#include <recede/joint_limits.hpp>
#include <recede/plugin.hpp>
#include <recede/types.hpp>

namespace recede {

class CollisionChecker;

enum class PlanStatus { kSolved, kApproximate, kTimeout, kInvalidStart, kInvalidGoal, kInfeasible };
const char* to_string(PlanStatus status) noexcept;

/// The planning budget: wall-clock seconds from construction, and an optional cancel flag.
class Termination final {
 public:
  explicit Termination(double time_limit_s, const std::atomic<bool>* cancel = nullptr)
      : start_(std::chrono::steady_clock::now()), time_limit_s_(time_limit_s), cancel_(cancel) {}
  double elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  double time_limit_s() const noexcept { return time_limit_s_; }
  bool expired() const {
    return (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) ||
           elapsed_s() >= time_limit_s_;
  }

 private:
  std::chrono::steady_clock::time_point start_;
  double time_limit_s_;
  const std::atomic<bool>* cancel_;
};

struct PlanningProblem {
  JointVector start;                    ///< rad
  JointVector goal;                     ///< rad
  CollisionChecker* checker = nullptr;  ///< not owned; the planner may clone it for threads
  const JointLimits* limits = nullptr;  ///< not owned
  std::uint64_t seed = 0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kInfeasible;
  Path path;  ///< first = start, last = goal exactly when solved
  std::string message;
  double planning_time_s = 0.0;
  std::uint64_t collision_checks = 0;
  std::map<std::string, double> stats;  ///< planner-specific numbers for metrics.json
};

/// Optional PlanResult::stats key: the part of planning_time_s spent before post-processing
/// (searching for a path, incl. a lazy search's verification) [s]. `recede bench` reports its
/// median per family beside the planning time (the time peers that do not post-process quote).
inline constexpr const char* kSearchTimeStat = "search_time_s";

class Planner : public PluginObject {
 public:
  ~Planner() override;
  virtual PlanResult plan(const PlanningProblem& problem, const Termination& termination) = 0;
  /// Forgets any state kept between plan() calls (roadmaps, trees).
  virtual void clear() {}
};

}  // namespace recede
