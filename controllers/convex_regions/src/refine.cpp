#include "recede/regions/refine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include <recede/collision.hpp>
#include <recede/types.hpp>

#include "recede/regions/iris.hpp"

namespace recede::regions {

namespace {

bool collides(CollisionChecker& c, const Eigen::VectorXd& q, long* checks) {
  if (checks != nullptr) ++*checks;
  JointVector v = q;
  return c.in_collision(v);
}

std::string vec_text(const Eigen::VectorXd& q) {
  std::string s = "[";
  for (int i = 0; i < q.size(); ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.4f", i ? ", " : "", q(i));
    s += buf;
  }
  return s + "]";
}

}  // namespace

const char* to_string(RefineStatus s) noexcept {
  switch (s) {
    case RefineStatus::kCollisionFree:
      return "collision_free";
    case RefineStatus::kNoChain:
      return "no_chain";
    case RefineStatus::kCannotCut:
      return "cannot_cut";
    case RefineStatus::kCutLimit:
      return "cut_limit";
    case RefineStatus::kTimeLimit:
      return "time_limit";
  }
  return "unknown";
}

double RefineStats::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool first_collision(CollisionChecker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                     double resolution_rad, Eigen::VectorXd& hit, long* checks,
                     Eigen::VectorXd* last_free) {
  const double len = (b - a).cwiseAbs().maxCoeff();
  const int steps = std::max(1, static_cast<int>(std::ceil(len / std::max(1e-9, resolution_rad))));
  for (int i = 0; i <= steps; ++i) {
    const Eigen::VectorXd q = a + (b - a) * (static_cast<double>(i) / steps);
    if (collides(checker, q, checks)) {
      hit = q;
      return true;
    }
    if (last_free != nullptr) *last_free = q;
  }
  return false;
}

bool cut_region(CollisionChecker& checker, Polytope& region, const Eigen::VectorXd& c,
                const std::vector<Eigen::VectorXd>& candidates,
                const std::vector<Eigen::VectorXd>& must_keep,
                const std::vector<Eigen::VectorXd>& keep, const RefineOptions& opt, long* checks,
                const std::vector<const Polytope*>& neighbours) {
  struct Best {
    bool found = false;
    Eigen::VectorXd n, f;
    double b = 0.0;
    int must = -1, nb = -1, kept = -1;
    double seed_depth = -std::numeric_limits<double>::infinity();
  } best;
  // the given candidates, then probes c +- probe_radius_rad e_i (their faces approximate the
  // obstacle's own boundary normal)
  std::vector<Eigen::VectorXd> all;
  for (const auto& f : candidates) {
    if (static_cast<int>(all.size()) >= opt.max_candidates) break;
    all.push_back(f);
  }
  if (opt.probe_radius_rad > 0)
    for (int i = 0; i < c.size(); ++i)
      for (double sgn : {-1.0, 1.0}) {
        Eigen::VectorXd f = c;
        f(i) += sgn * opt.probe_radius_rad;
        all.push_back(f);
      }
  for (const Eigen::VectorXd& f : all) {
    if (f.size() != c.size() || !region.contains(f, 1e-9)) continue;
    const double len = (c - f).cwiseAbs().maxCoeff();
    if (!(len > opt.bisection_tol_rad)) continue;
    if (collides(checker, f, checks)) continue;
    double lo = 0.0, hi = 1.0;  // f free, c colliding
    while ((hi - lo) * len > opt.bisection_tol_rad) {
      const double mid = 0.5 * (lo + hi);
      if (collides(checker, f + mid * (c - f), checks))
        hi = mid;
      else
        lo = mid;
    }
    const Eigen::VectorXd xs = f + hi * (c - f);
    Eigen::VectorXd n = xs - f;
    const double nn = n.norm();
    if (!(nn > 0)) continue;
    n /= nn;
    const double b_touch = n.dot(xs), b_f = n.dot(f);
    const double b = std::max(b_touch - opt.margin_rad, b_f + 0.5 * (b_touch - b_f));
    int must = 0, kept = 0;
    for (const auto& q : must_keep)
      if (n.dot(q) <= b) ++must;
    for (const auto& q : keep)
      if (n.dot(q) <= b) ++kept;
    int nb = 0;
    if (!neighbours.empty()) {
      Polytope cut = region;
      cut.add_face(n, b);
      Eigen::VectorXd x;
      for (const Polytope* q : neighbours)
        if (q != nullptr &&
            intersection_point(cut, *q, opt.interior_margin_rad, 0.5 * (f + q->seed), x))
          ++nb;
    }
    const double sd = b - n.dot(region.seed);
    const auto key = std::make_tuple(must, nb, kept, sd);
    const bool better =
        !best.found || key > std::make_tuple(best.must, best.nb, best.kept, best.seed_depth);
    if (better) best = {true, n, f, b, must, nb, kept, sd};
  }
  if (!best.found) return false;
  region.add_face(best.n, best.b);
  if (!region.contains(region.seed, 0.0)) region.seed = best.f;
  region.collision_fraction_bound = -1.0;  // the growth certificate no longer applies
  region.confidence = 0.0;
  return true;
}

RefineStatus refine_chain(CollisionChecker& checker, RegionSet& set, const Eigen::VectorXd& start,
                          const Eigen::VectorXd& goal, const RefineOptions& opt, RegionChain& chain,
                          RefineStats& stats) {
  RegionGraph graph(set, opt.interior_margin_rad);
  return refine_chain(checker, set, graph, start, goal, opt, chain, stats);
}

RefineStatus refine_chain(CollisionChecker& checker, RegionSet& set, RegionGraph& graph,
                          const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                          const RefineOptions& opt, RegionChain& chain, RefineStats& stats) {
  auto finish = [&](RefineStatus s, std::string why) {
    stats.status = s;
    if (!why.empty()) stats.message = std::move(why);
    stats.time_s = stats.elapsed_s();
    return s;
  };
  std::mt19937_64 rng(opt.regrow_seed);
  Eigen::VectorXd repair_seed;  // the last free configuration before the last cut's collision
  while (true) {
    ++stats.iterations;
    chain = graph.shortest_chain(start, goal);
    while (!chain.found && stats.cuts > 0 && stats.regrown < opt.max_regrow &&
           repair_seed.size() == start.size() && opt.lower.size() == start.size() &&
           stats.elapsed_s() < opt.time_limit_s) {
      try {
        GrowStats gs;
        Polytope np = grow_region(checker, opt.lower, opt.upper, repair_seed, opt.grow, rng, &gs);
        stats.checks += gs.collision_checks;
        np.name = "r" + std::to_string(set.regions.size()) + "_repair";
        set.regions.push_back(std::move(np));
      } catch (const std::exception&) {
        break;  // seed in collision or outside the limits: no repair
      }
      ++stats.regrown;
      graph.update_region(static_cast<int>(set.regions.size()) - 1);
      chain = graph.shortest_chain(start, goal);
      repair_seed.resize(0);
    }
    if (!chain.found) return finish(RefineStatus::kNoChain, chain.message);
    int seg = -1;
    Eigen::VectorXd hit, free_before;
    for (std::size_t i = 0; i + 1 < chain.waypoints.size(); ++i)
      if (first_collision(checker, chain.waypoints[i], chain.waypoints[i + 1], opt.resolution_rad,
                          hit, &stats.checks, &free_before)) {
        seg = static_cast<int>(i);
        break;
      }
    if (seg < 0) return finish(RefineStatus::kCollisionFree, "");
    const int r = chain.regions[static_cast<std::size_t>(seg)];
    Polytope& p = set.regions[static_cast<std::size_t>(r)];
    const std::string where = "chain segment " + std::to_string(seg) + " in region '" + p.name +
                              "' collides at " + vec_text(hit);
    if (stats.cuts >= opt.max_cuts)
      return finish(RefineStatus::kCutLimit,
                    where + " after " + std::to_string(stats.cuts) + " cuts (max_cuts)");
    if (stats.elapsed_s() >= opt.time_limit_s)
      return finish(RefineStatus::kTimeLimit,
                    where + " after " + std::to_string(stats.elapsed_s()) + " s (time limit)");
    const Eigen::VectorXd& w0 = chain.waypoints[static_cast<std::size_t>(seg)];
    const Eigen::VectorXd& w1 = chain.waypoints[static_cast<std::size_t>(seg + 1)];
    std::vector<Eigen::VectorXd> must, keep{w0, w1, p.seed};
    if (p.contains(start)) must.push_back(start);
    if (p.contains(goal)) must.push_back(goal);
    std::vector<const Polytope*> nbs;
    if (seg > 0)
      nbs.push_back(
          &set.regions[static_cast<std::size_t>(chain.regions[static_cast<std::size_t>(seg - 1)])]);
    if (seg + 1 < static_cast<int>(chain.regions.size()))
      nbs.push_back(
          &set.regions[static_cast<std::size_t>(chain.regions[static_cast<std::size_t>(seg + 1)])]);
    if (!cut_region(checker, p, hit, {w0, p.seed, w1}, must, keep, opt, &stats.checks, nbs))
      return finish(RefineStatus::kCannotCut, where + ": no free point of the region separates it");
    ++stats.cuts;
    stats.message = where;
    graph.update_region(r);
    repair_seed = free_before;  // the last free check before the collision (empty: none)
  }
}

double estimate_collision_fraction(CollisionChecker& checker, const Polytope& region, int samples,
                                   std::uint64_t seed, long* checks) {
  if (samples <= 0 || !region.contains(region.seed, 1e-9)) return std::nan("");
  std::mt19937_64 rng(seed);
  std::vector<Eigen::VectorXd> xs;
  hit_and_run(region, region.seed, samples, 8, rng, xs);
  int hits = 0;
  for (const auto& x : xs)
    if (collides(checker, x, checks)) ++hits;
  return static_cast<double>(hits) / static_cast<double>(xs.size());
}

}  // namespace recede::regions
