// planner: rrt — RRT (Kuffner & LaValle) with goal bias, or RRT-Connect with `bidirectional`.
// Uniform sampling inside the joint limits, nearest neighbour by KdTree (an exact SIMD scan up
// to 4,096 nodes, a bucket k-d tree beyond), fixed Euclidean step, every node and edge
// motion-checked by the collision backend at `resolution_rad` (with `lazy_search_factor` k > 1: at
// k x `resolution_rad` during the search; a found path's edges are then checked at
// `resolution_rad`, and an edge that fails removes its subtree from the search, which goes on).
// Seeded from PlanningProblem::seed mixed with the `seed` parameter: the same problem and
// parameters give the same path. Single-threaded.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>

#include <recede/collision.hpp>
#include <recede/context.hpp>
#include <recede/error.hpp>
#include <recede/param_binding.hpp>
#include <recede/planner.hpp>
#include <recede/plugin_export.hpp>

#include "kd_tree.hpp"
#include "path_tools.hpp"

namespace recede::planners {
namespace {

struct RrtOptions {
  double step_size_rad = 0.3;
  double goal_bias = 0.05;
  double goal_tolerance_rad = 0.3;
  double resolution_rad = 0.005;
  bool bidirectional = false;
  std::uint64_t seed = 0;
  std::int64_t max_nodes = 1000000;
  int lazy_search_factor = 16;  ///< > 1: tree edges checked this many times coarser, paths verified
  bool greedy_extend = false;   ///< RRT-Connect: tree a also steps on towards its sample
  /// RRT-Connect: greedy (as greedy_extend) for a tree whose fraction of advancing sample
  /// extensions is below this (0: never).
  double greedy_below_rate = 0.3;
  bool balance_trees = true;  ///< RRT-Connect: extend the smaller tree (else alternate)
  double dynamic_domain_radius_rad = 0.0;  ///< a failed node's first radius; 0 = off
  double dynamic_domain_alpha = 1e-4;      ///< relative shrink / growth per extension
  double dynamic_domain_min_radius_rad = 1.0;
  PostProcessOptions post;
};

/// A found path and, per edge e (path[e] -> path[e + 1]), the tree and node whose parent edge it
/// is (tree -1: not a tree edge, e.g. the final edge to the goal of the single-tree RRT).
struct Candidate {
  Path path;
  std::vector<std::pair<int, int>> owner;
};

/// The adaptive greedy extension's prior: a tree starts as if kGreedyPrior of as many sample
/// extensions had advanced (its rate must be measured over many tries before it switches).
inline constexpr double kGreedyPrior = 32.0;

/// One search tree: points in a k-d tree, parent indices and dynamic-domain radii beside them.
struct Tree {
  KdTree nn;
  std::vector<int> parent;
  std::vector<double> domain;  ///< [rad]; infinite until an extension from the node fails
  std::int64_t tried = 0;      ///< sample extensions attempted (RRT-Connect)
  std::int64_t advanced = 0;   ///< ... of which advanced or reached the sample
  /// True when fewer than `rate` of its sample extensions advanced, counted from kGreedyPrior
  /// advancing tries (rate 0: never).
  bool rarely_advances(double rate) const {
    return rate > 0.0 && static_cast<double>(advanced) + kGreedyPrior <
                             rate * (static_cast<double>(tried) + kGreedyPrior);
  }
  int add(const JointVector& q, int parent_index) {
    parent.push_back(parent_index);
    domain.push_back(std::numeric_limits<double>::infinity());
    return nn.add(q);
  }
  /// Root ... node, each edge owned by (id, its child node).
  Candidate branch(int node, int id) const {
    Candidate c;
    for (int i = node; i >= 0; i = parent[static_cast<std::size_t>(i)]) {
      c.path.push_back(nn.point(i));
      if (parent[static_cast<std::size_t>(i)] >= 0) c.owner.emplace_back(id, i);
    }
    std::reverse(c.path.begin(), c.path.end());
    std::reverse(c.owner.begin(), c.owner.end());
    return c;
  }
  /// Removes node and its descendants from the search (children have larger indices).
  void remove_subtree(int node) {
    nn.remove(node);
    for (int i = node + 1; i < nn.size(); ++i)
      if (const int p = parent[static_cast<std::size_t>(i)]; p >= 0 && nn.removed(p)) nn.remove(i);
  }
};

/// kRejected: the sample lies outside the nearest node's dynamic domain (nothing was checked).
enum class Extend { kTrapped, kAdvanced, kReached, kRejected };

class RrtPlanner final : public Planner {
 public:
  explicit RrtPlanner(RrtOptions options) : o_(options) {}

  PlanResult plan(const PlanningProblem& problem, const Termination& term) override {
    const std::uint64_t checks0 = problem.checker != nullptr ? problem.checker->checks() : 0;
    PlanResult r;
    if (auto bad = check_endpoints(problem, "rrt")) {
      r = std::move(*bad);
    } else {
      r = o_.bidirectional ? plan_connect(problem, term) : plan_single(problem, term);
    }
    r.planning_time_s = term.elapsed_s();
    r.collision_checks = problem.checker->checks() - checks0;
    return r;
  }

 private:
  struct Run {
    Run(const PlanningProblem& p, const Termination& t, std::uint64_t seed)
        : problem(p), term(t), rng(seed) {}
    const PlanningProblem& problem;
    const Termination& term;
    std::mt19937_64 rng;
    std::uniform_real_distribution<double> unit{0.0, 1.0};
    JointVector sample;
    std::int64_t nodes = 0;
    VerifiedEdges known;  ///< edges passed at resolution_rad (lazy search)
    std::int64_t lazy_rejected = 0;
    std::int64_t domain_rejected = 0;  ///< samples outside their nearest node's dynamic domain
    std::int64_t greedy_steps = 0;     ///< RRT-Connect: extra steps of greedy extensions
    /// 1: the path handed to finish() is already post-processed and passed the final re-check
    /// (accept()'s attempt); -1: that attempt failed (finish post-processes at full resolution).
    int processed = 0;
    std::map<std::string, double> attempt_stats;  ///< post-processing stats of the attempt
    double post_s = 0.0;  ///< wall time in postprocess() so far, failed attempts included [s]
  };

  /// postprocess(), its wall time added to run.post_s.
  bool timed_postprocess(Run& run, Path& path, const PostProcessOptions& post, std::mt19937_64& rng,
                         std::map<std::string, double>* stats) const {
    const double t0 = run.term.elapsed_s();
    const bool ok = postprocess(path, *run.problem.checker, post, rng, &run.term, stats,
                                known_for_postprocess(run));
    run.post_s += run.term.elapsed_s() - t0;
    return ok;
  }

  bool lazy() const { return o_.lazy_search_factor > 1; }
  /// Resolution of the search's motion checks [rad].
  double search_resolution() const {
    return lazy() ? o_.resolution_rad * o_.lazy_search_factor : o_.resolution_rad;
  }
  /// The lazy search's verified edges, when they were checked at post-processing's final
  /// resolution (the finer of resolution_rad and final_check_resolution_rad), else nullptr.
  const VerifiedEdges* known_for_postprocess(const Run& run) const {
    return lazy() && o_.resolution_rad <= o_.post.final_check_resolution_rad ? &run.known : nullptr;
  }

  /// Lazy search: checks every edge of c at resolution_rad (remembering passes), so a returned
  /// path is checked exactly as without the lazy search; the first failing tree edge's subtree is
  /// removed. True when every edge passes (always when not lazy).
  bool verify(Run& run, Tree* trees, const Candidate& c) const {
    if (!lazy()) return true;
    for (std::size_t e = 0; e + 1 < c.path.size(); ++e) {
      const JointVector& a = c.path[e];
      const JointVector& b = c.path[e + 1];
      if (run.known.contains(a, b)) continue;
      if (run.problem.checker->motion_valid(a, b, o_.resolution_rad)) {
        run.known.add(a, b);
        continue;
      }
      ++run.lazy_rejected;
      if (const auto [t, node] = c.owner[e]; t >= 0) trees[t].remove_subtree(node);
      return false;
    }
    return true;
  }

  void sample_uniform(Run& run) const {
    const JointVector& lo = run.problem.limits->lower();
    const JointVector& hi = run.problem.limits->upper();
    run.sample.resize(lo.size());
    for (int i = 0; i < lo.size(); ++i) run.sample[i] = lo[i] + (hi[i] - lo[i]) * run.unit(run.rng);
  }

  /// One step of `tree` towards q from its nearest node; `added` receives the new node's index.
  /// With a dynamic domain (Yershova et al. 2005) a sample farther from its nearest node than
  /// that node's radius is rejected (kRejected, nothing checked); a failed extension gives the
  /// node a radius or shrinks it, a successful one grows a finite radius.
  Extend extend(Run& run, Tree& tree, const JointVector& q, int& added, bool sample) const {
    const int near = tree.nn.nearest(q);
    if (!dynamic_domain() || !sample) return extend_from(run, tree, near, q, added);
    const auto node = static_cast<std::size_t>(near);
    if ((q - tree.nn.point(near)).norm() > tree.domain[node]) {
      ++run.domain_rejected;
      return Extend::kRejected;
    }
    const Extend e = extend_from(run, tree, near, q, added);  // may grow tree.domain
    double& radius = tree.domain[node];
    if (e == Extend::kTrapped) {
      radius = std::isinf(radius) ? o_.dynamic_domain_radius_rad
                                  : std::max(radius * (1.0 - o_.dynamic_domain_alpha),
                                             o_.dynamic_domain_min_radius_rad);
    } else if (!std::isinf(radius)) {
      radius *= 1.0 + o_.dynamic_domain_alpha;
    }
    return e;
  }
  bool dynamic_domain() const { return o_.dynamic_domain_radius_rad > 0.0; }

  /// One step of `tree` from node `near` towards q.
  Extend extend_from(Run& run, Tree& tree, int near, const JointVector& q, int& added) const {
    const JointVector& q_near = tree.nn.point(near);
    const double d = (q - q_near).norm();
    if (d <= 1e-12) {
      added = near;
      return Extend::kReached;
    }
    const bool reach = d <= o_.step_size_rad;
    const JointVector q_new =
        reach ? JointVector(q) : JointVector(q_near + (q - q_near) * (o_.step_size_rad / d));
    if (!run.problem.checker->motion_valid(q_near, q_new, search_resolution()))
      return Extend::kTrapped;
    added = tree.add(q_new, near);
    ++run.nodes;
    return reach ? Extend::kReached : Extend::kAdvanced;
  }

  /// The post-processing stream (the attempt and finish() draw the same shortcuts).
  std::mt19937_64 postprocess_rng(const Run& run) const {
    return std::mt19937_64(mix_seed(run.problem.seed, o_.seed ^ 0x5eedULL));
  }

  /// Lazy search and lazy post-processing both on: the candidate's edges are not yet checked at
  /// the final resolution, but the post-processed path will be, edge by edge, so the candidate
  /// is post-processed first (no fallback) and its own edges are verified only if that fails.
  bool attempt_first() const {
    return lazy() && o_.post.lazy_factor > 1 &&
           (o_.post.simplify || o_.post.shortcut_iterations > 0);
  }

  /// A found candidate: true when c.path may be returned through finish(); false when one of
  /// its edges failed verification (its subtree is gone, the search goes on). With
  /// attempt_first(), c.path becomes the post-processed path that passed the final re-check
  /// (run.processed = 1); if that fails, the candidate is verified edge by edge as before.
  bool accept(Run& run, Tree* trees, Candidate& c) const {
    if (attempt_first()) {
      Path path = c.path;
      std::mt19937_64 post_rng = postprocess_rng(run);
      PostProcessOptions once = o_.post;
      once.fallback = false;
      if (timed_postprocess(run, path, once, post_rng, &run.attempt_stats)) {
        c.path = std::move(path);
        run.processed = 1;
        return true;
      }
      // The candidate's own edges decide: a bad one sends the search on (the next candidate
      // gets its attempt); if all pass, the lazy steps were what failed.
      const bool verified = verify(run, trees, c);
      run.processed = verified ? -1 : 0;
      return verified;
    }
    return verify(run, trees, c);
  }

  PlanResult finish(Run& run, Path path, PlanResult r) const {
    std::mt19937_64 post_rng = postprocess_rng(run);
    search_stats(run, r);
    bool ok = true;
    if (run.processed == 1) {
      r.stats.insert(run.attempt_stats.begin(), run.attempt_stats.end());
    } else {
      // After a failed attempt the lazy steps would repeat it: straight to full resolution.
      PostProcessOptions post = o_.post;
      if (run.processed == -1) {
        post.lazy_factor = 0;
        r.stats["lazy_attempt_failed"] = 1.0;
      }
      ok = timed_postprocess(run, path, post, post_rng, &r.stats);
    }
    r.stats[kSearchTimeStat] = run.term.elapsed_s() - run.post_s;
    if (!ok) {
      r.status = PlanStatus::kInfeasible;
      r.message = "the found path failed the final fine-resolution re-check";
      return r;
    }
    path.front() = run.problem.start;  // bit-exact endpoints
    path.back() = run.problem.goal;
    r.path = std::move(path);
    r.status = PlanStatus::kSolved;
    return r;
  }

  void search_stats(const Run& run, PlanResult& r) const {
    r.stats["nodes"] = static_cast<double>(run.nodes);
    if (lazy()) r.stats["lazy_search_rejected_edges"] = static_cast<double>(run.lazy_rejected);
    if (dynamic_domain())
      r.stats["domain_rejected_samples"] = static_cast<double>(run.domain_rejected);
    if (o_.bidirectional) r.stats["greedy_steps"] = static_cast<double>(run.greedy_steps);
  }

  PlanResult out_of_budget(const Run& run, PlanResult r) const {
    search_stats(run, r);
    if (run.nodes >= o_.max_nodes) {
      r.status = PlanStatus::kInfeasible;
      r.message = "no path within max_nodes = " + std::to_string(o_.max_nodes);
    } else {
      r.status = PlanStatus::kTimeout;
      r.message =
          "no path within the time limit (" + std::to_string(run.term.time_limit_s()) + " s)";
    }
    return r;
  }

  PlanResult plan_single(const PlanningProblem& problem, const Termination& term) const {
    Run run(problem, term, mix_seed(problem.seed, o_.seed));
    PlanResult r;
    Tree tree;
    tree.add(problem.start, -1);
    const JointVector& goal = problem.goal;
    auto try_goal = [&](int node) -> bool {
      const JointVector& q = tree.nn.point(node);
      const double d = (goal - q).norm();
      if (d > o_.goal_tolerance_rad) return false;
      return d == 0.0 || problem.checker->motion_valid(q, goal, search_resolution());
    };
    // The branch to node, then the goal (its edge owned by no tree).
    auto candidate = [&](int node) {
      Candidate c = tree.branch(node, 0);
      if ((goal - tree.nn.point(node)).norm() > 0.0) {
        c.path.push_back(goal);
        c.owner.emplace_back(-1, -1);
      }
      return c;
    };
    if (try_goal(0)) {
      Candidate c = candidate(0);
      if (accept(run, &tree, c)) return finish(run, std::move(c.path), std::move(r));
    }
    std::int64_t iterations = 0;
    while (!term.expired() && run.nodes < o_.max_nodes) {
      ++iterations;
      const bool to_goal = run.unit(run.rng) < o_.goal_bias;
      if (!to_goal) sample_uniform(run);
      int added = -1;
      const Extend e = extend(run, tree, to_goal ? goal : run.sample, added, !to_goal);
      if (e == Extend::kTrapped || e == Extend::kRejected) continue;
      if (try_goal(added)) {
        Candidate c = candidate(added);
        if (!accept(run, &tree, c)) continue;
        r.stats["iterations"] = static_cast<double>(iterations);
        return finish(run, std::move(c.path), std::move(r));
      }
    }
    r.stats["iterations"] = static_cast<double>(iterations);
    return out_of_budget(run, std::move(r));
  }

  /// Start tree's root ... s, then the goal tree's g ... root (s and g are the same point: the
  /// goal tree's copy is dropped). Start-tree edges run parent -> child, goal-tree edges child ->
  /// parent.
  static Candidate joined(const Tree* trees, int s, int g) {
    Candidate c = trees[0].branch(s, 0);
    for (int i = g; trees[1].parent[static_cast<std::size_t>(i)] >= 0;
         i = trees[1].parent[static_cast<std::size_t>(i)]) {
      c.path.push_back(trees[1].nn.point(trees[1].parent[static_cast<std::size_t>(i)]));
      c.owner.emplace_back(1, i);
    }
    return c;
  }

  PlanResult plan_connect(const PlanningProblem& problem, const Termination& term) const {
    Run run(problem, term, mix_seed(problem.seed, o_.seed));
    PlanResult r;
    Tree trees[2];
    trees[0].add(problem.start, -1);
    trees[1].add(problem.goal, -1);
    // The direct edge first (cheap, and the common case in free space).
    if (problem.checker->motion_valid(problem.start, problem.goal, search_resolution())) {
      Candidate c{Path{problem.start, problem.goal}, {{-1, -1}}};
      if (accept(run, trees, c)) {
        r.stats["iterations"] = 0;
        return finish(run, std::move(c.path), std::move(r));
      }
    }
    std::int64_t iterations = 0;
    int a = 0;
    while (!term.expired() && run.nodes < o_.max_nodes) {
      ++iterations;
      // Balanced: the smaller tree extends towards the sample (ties: the start tree).
      if (o_.balance_trees) a = trees[0].nn.size() <= trees[1].nn.size() ? 0 : 1;
      sample_uniform(run);
      int added_a = -1;
      Extend ea = extend(run, trees[a], run.sample, added_a, true);
      // Adaptive greedy: a tree whose sample extensions rarely advance (cluttered space, e.g.
      // MBM's cage) steps on along the rare direction that works; the prior keeps easy problems
      // (tens of iterations) from switching. A sample outside a dynamic domain was not a try.
      if (ea != Extend::kRejected) ++trees[a].tried;
      if (ea == Extend::kAdvanced || ea == Extend::kReached) ++trees[a].advanced;
      if (o_.greedy_extend || trees[a].rarely_advances(o_.greedy_below_rate))
        while (ea == Extend::kAdvanced && run.nodes < o_.max_nodes) {
          int next = -1;
          ++run.greedy_steps;
          ea = extend_from(run, trees[a], added_a, run.sample, next);
          if (ea != Extend::kTrapped) added_a = next;
        }
      if (added_a >= 0) {
        const JointVector target = trees[a].nn.point(added_a);
        const int b = 1 - a;
        // CONNECT: the first step from b's nearest node, then straight on from each new node
        // (it is closer to the target than its parent; no nearest-neighbour query per step).
        int added_b = -1;
        Extend e = extend(run, trees[b], target, added_b, false);
        while (e == Extend::kAdvanced && run.nodes < o_.max_nodes)
          e = extend_from(run, trees[b], added_b, target, added_b);
        if (e == Extend::kReached) {
          Candidate c = joined(trees, a == 0 ? added_a : added_b, a == 0 ? added_b : added_a);
          if (accept(run, trees, c)) {
            r.stats["iterations"] = static_cast<double>(iterations);
            r.stats["start_tree_nodes"] = trees[0].nn.size();
            r.stats["goal_tree_nodes"] = trees[1].nn.size();
            return finish(run, std::move(c.path), std::move(r));
          }
        }
      }
      a = 1 - a;
    }
    r.stats["iterations"] = static_cast<double>(iterations);
    return out_of_budget(run, std::move(r));
  }

  RrtOptions o_;
};

ParamBinding<RrtOptions> binding() {
  using O = RrtOptions;
  return ParamBinding<O>()
      .real("step_size_rad", &O::step_size_rad, "rad", 1e-4, 100.0,
            "largest Euclidean joint-space distance a new node is placed from its parent")
      .real("goal_bias", &O::goal_bias, "", 0.0, 1.0,
            "probability of sampling the goal instead of a uniform sample (single-tree RRT only)")
      .real("goal_tolerance_rad", &O::goal_tolerance_rad, "rad", 0.0, 100.0,
            "a node this close (Euclidean) to the goal is connected to it if the edge is valid")
      .real("resolution_rad", &O::resolution_rad, "rad", 1e-5, 0.1,
            "motion-check resolution: largest per-joint step between checked samples (the "
            "validator uses 0.005)")
      .boolean("bidirectional", &O::bidirectional,
               "RRT-Connect: grow trees from start and goal and connect them")
      .integer("seed", &O::seed, 0, 9007199254740992.0,
               "offset mixed with the problem's seed (the run seed); same seeds give the same path")
      .integer("max_nodes", &O::max_nodes, 2, 1e9, "node budget; exhausted = infeasible")
      .integer("lazy_search_factor", &O::lazy_search_factor, 0, 64,
               "> 1: the search checks tree edges at this many times resolution_rad; a found "
               "path's edges are then checked at resolution_rad and a failing edge's subtree is "
               "removed (the search goes on). 0, 1: every tree edge at resolution_rad")
      .boolean("greedy_extend", &O::greedy_extend,
               "RRT-Connect: the extending tree also steps on towards its sample until blocked")
      .real("greedy_below_rate", &O::greedy_below_rate, "", 0.0, 1.0,
            "RRT-Connect: a tree whose fraction of sample extensions that advanced is below this "
            "(counted from a prior of " +
                std::to_string(static_cast<int>(kGreedyPrior)) +
                " advancing tries) extends greedily as with greedy_extend; 0 = never")
      .boolean("balance_trees", &O::balance_trees,
               "RRT-Connect: the smaller tree extends towards each sample (false: the trees take "
               "turns)")
      .real("dynamic_domain_radius_rad", &O::dynamic_domain_radius_rad, "rad", 0.0, 100.0,
            "dynamic-domain sampling (Yershova et al. 2005): a node whose extension failed only "
            "accepts samples within this distance (then shrinking / growing by "
            "dynamic_domain_alpha per failed / successful extension); 0 = off")
      .real("dynamic_domain_alpha", &O::dynamic_domain_alpha, "", 0.0, 0.5,
            "dynamic domain: relative change of a node's radius per extension from it")
      .real("dynamic_domain_min_radius_rad", &O::dynamic_domain_min_radius_rad, "rad", 0.0, 100.0,
            "dynamic domain: a node's radius never shrinks below this (<= "
            "dynamic_domain_radius_rad)")
      .nested(&O::post, postprocess_binding());
}

ParamSchema schema() { return binding().schema(); }

std::unique_ptr<PluginObject> create(const Params& p, Context&) {
  RrtOptions o = binding().bind(p);
  if (o.dynamic_domain_radius_rad > 0.0 &&
      o.dynamic_domain_min_radius_rad > o.dynamic_domain_radius_rad)
    throw ConfigError("rrt: dynamic_domain_min_radius_rad (" +
                          std::to_string(o.dynamic_domain_min_radius_rad) +
                          ") exceeds dynamic_domain_radius_rad (" +
                          std::to_string(o.dynamic_domain_radius_rad) + ")",
                      p.mark("dynamic_domain_min_radius_rad"), "dynamic_domain_min_radius_rad");
  o.post.resolution_rad = o.resolution_rad;  // new edges are checked at the planner's resolution
  return std::make_unique<RrtPlanner>(o);
}

}  // namespace
}  // namespace recede::planners

RECEDE_PLUGIN(
    rrt, (recede::PluginInfo{
             .kind = recede::Kind::kPlanner,
             .name = "rrt",
             .version = "1.0.0",
             .description =
                 "RRT with goal bias, or RRT-Connect (bidirectional); k-d tree nearest neighbour",
             .properties = recede::Property::kDeterministic | recede::Property::kSeeded |
                           recede::Property::kProbabilisticallyComplete,
             .schema = &recede::planners::schema,
             .create = &recede::planners::create}))
