#include "recede/regions/iris.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <Eigen/Dense>

#include <recede/collision.hpp>
#include <recede/error.hpp>
#include <recede/types.hpp>

#include "recede/regions/region_graph.hpp"

namespace recede::regions {

namespace {

using Clock = std::chrono::steady_clock;

bool collides(CollisionChecker& c, const Eigen::VectorXd& q) {
  JointVector v = q;
  return c.in_collision(v);
}

std::string vec_text(const Eigen::VectorXd& q) {
  std::string s = "[";
  for (int i = 0; i < q.size(); ++i) s += (i ? ", " : "") + std::to_string(q(i));
  return s + "]";
}

Eigen::VectorXd uniform_in_box(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                               std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(lo.size());
  for (int i = 0; i < lo.size(); ++i) q(i) = lo(i) + u(rng) * (hi(i) - lo(i));
  return q;
}

}  // namespace

int certificate_samples(double epsilon, double delta) {
  if (!(epsilon > 0 && epsilon < 1) || !(delta > 0 && delta < 1))
    throw std::invalid_argument("certificate_samples: epsilon and delta must be in (0, 1)");
  return static_cast<int>(std::ceil(std::log(1.0 / delta) / epsilon));
}

void hit_and_run(const Polytope& p, const Eigen::VectorXd& interior, int count, int mixing_steps,
                 std::mt19937_64& rng, std::vector<Eigen::VectorXd>& out) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = p.dim();
  Eigen::VectorXd x = interior, dir(n);
  out.clear();
  const int burn_in = 2 * mixing_steps;
  for (int s = 0; out.size() < static_cast<std::size_t>(count); ++s) {
    for (int i = 0; i < n; ++i) dir(i) = g(rng);
    dir.normalize();
    double t_lo = -std::numeric_limits<double>::infinity();
    double t_hi = std::numeric_limits<double>::infinity();
    for (int f = 0; f < p.faces(); ++f) {
      const double ad = p.a.row(f).dot(dir);
      const double slack = std::max(0.0, p.b(f) - p.a.row(f).dot(x));
      if (ad > 1e-14)
        t_hi = std::min(t_hi, slack / ad);
      else if (ad < -1e-14)
        t_lo = std::max(t_lo, slack / ad);
    }
    if (!std::isfinite(t_lo) || !std::isfinite(t_hi))
      throw std::invalid_argument("hit_and_run: the polytope is unbounded");
    x += (t_lo + u(rng) * (t_hi - t_lo)) * dir;
    if (s >= burn_in && (s - burn_in) % mixing_steps == 0) out.push_back(x);
  }
}

Polytope grow_region(CollisionChecker& checker, const Eigen::VectorXd& lower,
                     const Eigen::VectorXd& upper, const Eigen::VectorXd& seed,
                     const GrowOptions& opt, std::mt19937_64& rng, GrowStats* stats) {
  const int n = static_cast<int>(seed.size());
  if (lower.size() != n || upper.size() != n)
    throw std::invalid_argument("grow_region: seed and limits differ in size");
  for (int j = 0; j < n; ++j)
    if (!(seed(j) >= lower(j) && seed(j) <= upper(j)))
      throw TaskError("region seed " + vec_text(seed) + " is not inside the joint limits (joint " +
                      std::to_string(j + 1) + ")");
  GrowStats st;
  if (collides(checker, seed))
    throw TaskError("region seed " + vec_text(seed) + " is in collision");
  st.collision_checks = 1;
  const int m = certificate_samples(opt.epsilon, opt.delta);
  const Polytope box = box_polytope(lower, upper);

  Eigen::MatrixXd L = opt.initial_radius_rad * Eigen::MatrixXd::Identity(n, n);
  Polytope p = box;
  std::vector<Eigen::VectorXd> samples, hits;
  double prev_logdet = -std::numeric_limits<double>::infinity();
  for (int outer = 0; outer < opt.max_outer_iterations; ++outer) {
    p = box;
    const Eigen::MatrixXd l_inv = L.inverse();
    const Eigen::MatrixXd metric = l_inv.transpose() * l_inv;  // (L L^T)^-1
    st.certified = false;
    for (int round = 0; round < opt.max_rounds; ++round) {
      ++st.rounds;
      hit_and_run(p, seed, m, opt.mixing_steps, rng, samples);
      hits.clear();
      for (const auto& x : samples) {
        ++st.collision_checks;
        if (collides(checker, x)) hits.push_back(x);
      }
      if (hits.empty()) {
        st.certified = true;
        break;
      }
      if (p.faces() - box.faces() >= opt.max_faces) break;
      std::vector<double> dist(hits.size());
      for (std::size_t i = 0; i < hits.size(); ++i) dist[i] = (l_inv * (hits[i] - seed)).norm();
      std::vector<std::size_t> order(hits.size());
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return dist[a] < dist[b] || (dist[a] == dist[b] && a < b);
      });
      int added = 0;
      for (std::size_t idx : order) {
        if (added >= opt.max_faces_per_round) break;
        const Eigen::VectorXd& x = hits[idx];
        if (!p.contains(x, 0.0)) continue;  // cut off by a face of this round
        // bisection: seed (free) -> x (colliding)
        double lo = 0.0, hi = 1.0;
        const double len = (x - seed).cwiseAbs().maxCoeff();
        while ((hi - lo) * len > opt.bisection_tol_rad) {
          const double mid = 0.5 * (lo + hi);
          ++st.collision_checks;
          if (collides(checker, seed + mid * (x - seed)))
            hi = mid;
          else
            lo = mid;
        }
        const Eigen::VectorXd xs = seed + hi * (x - seed);
        Eigen::VectorXd a = metric * (xs - seed);
        const double an = a.norm();
        if (!(an > 0)) continue;
        a /= an;
        const double b_touch = a.dot(xs);
        const double b_seed = a.dot(seed);
        // the margin never cuts the seed off: keep at least half the seed's distance
        const double b = std::max(b_touch - opt.margin_rad, b_seed + 0.5 * (b_touch - b_seed));
        p.add_face(a, b);
        ++added;
      }
      if (added == 0) break;
    }
    // inscribed-ellipsoid update: covariance shape of P, centred at the seed, touching P
    hit_and_run(p, seed, std::max(4 * n, m), opt.mixing_steps, rng, samples);
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(n);
    for (const auto& x : samples) mean += x;
    mean /= static_cast<double>(samples.size());
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
    for (const auto& x : samples) cov += (x - mean) * (x - mean).transpose();
    cov /= static_cast<double>(samples.size());
    cov += 1e-12 * Eigen::MatrixXd::Identity(n, n);
    Eigen::LLT<Eigen::MatrixXd> llt(cov);
    if (llt.info() != Eigen::Success) break;
    Eigen::MatrixXd l0 = llt.matrixL();
    double s = std::numeric_limits<double>::infinity();
    for (int f = 0; f < p.faces(); ++f)
      s = std::min(
          s, (p.b(f) - p.a.row(f).dot(seed)) / (l0.transpose() * p.a.row(f).transpose()).norm());
    if (!(s > 0) || !std::isfinite(s)) break;
    L = s * l0;
    const double logdet = L.diagonal().array().abs().log().sum();
    if (logdet < prev_logdet + std::log(1.02)) break;  // < 2 % volume growth
    prev_logdet = logdet;
  }
  p.seed = seed;
  p.samples_checked = st.collision_checks;
  p.collision_fraction_bound = st.certified ? opt.epsilon : -1.0;
  p.confidence = st.certified ? 1.0 - opt.delta : 0.0;
  if (stats != nullptr) *stats = st;
  return p;
}

double estimate_coverage(CollisionChecker& checker, const Eigen::VectorXd& lower,
                         const Eigen::VectorXd& upper, const RegionSet& set, int count,
                         std::mt19937_64& rng, long* checks) {
  int free = 0, covered = 0;
  const long cap = 200L * count;
  for (long tries = 0; free < count && tries < cap; ++tries) {
    const Eigen::VectorXd q = uniform_in_box(lower, upper, rng);
    if (checks != nullptr) ++*checks;
    if (collides(checker, q)) continue;
    ++free;
    for (const auto& r : set.regions)
      if (r.contains(q)) {
        ++covered;
        break;
      }
  }
  return free == 0 ? 0.0 : static_cast<double>(covered) / free;
}

CoverageResult cover(CollisionChecker& checker, const Eigen::VectorXd& lower,
                     const Eigen::VectorXd& upper,
                     const std::vector<Eigen::VectorXd>& initial_seeds, const CoverageOptions& opt,
                     std::mt19937_64& rng, const std::function<bool(const RegionSet&)>& done) {
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  CoverageResult res;
  res.set.margin_rad = opt.grow.margin_rad;
  auto covered = [&](const Eigen::VectorXd& q) {
    for (const auto& r : res.set.regions)
      if (r.contains(q)) return true;
    return false;
  };
  auto grow = [&](const Eigen::VectorXd& seed) {
    GrowStats gs;
    Polytope p = grow_region(checker, lower, upper, seed, opt.grow, rng, &gs);
    p.name = std::string("r").append(std::to_string(res.set.regions.size()));
    res.collision_checks += gs.collision_checks;
    if (!gs.certified) ++res.uncertified;
    res.set.regions.push_back(std::move(p));
  };
  for (const auto& s : initial_seeds)
    if (!covered(s)) grow(s);
  res.stop_reason = "time budget";
  while (true) {
    if (done && done(res.set)) {
      res.stop_reason = "done";
      break;
    }
    if (elapsed() >= opt.time_budget_s) break;
    if (static_cast<int>(res.set.regions.size()) >= opt.max_regions) {
      res.stop_reason = "max_regions";
      break;
    }
    // one coverage estimate; its uncovered free samples are the next seeds
    std::vector<Eigen::VectorXd> uncovered;
    int free = 0;
    const long cap = 200L * opt.coverage_samples;
    for (long tries = 0; free < opt.coverage_samples && tries < cap; ++tries) {
      const Eigen::VectorXd q = uniform_in_box(lower, upper, rng);
      ++res.collision_checks;
      if (collides(checker, q)) continue;
      ++free;
      if (!covered(q)) uncovered.push_back(q);
    }
    const double cov = free == 0 ? 0.0 : 1.0 - static_cast<double>(uncovered.size()) / free;
    if (cov >= opt.target_coverage) {
      res.stop_reason = "target coverage";
      break;
    }
    if (opt.guide_to_connect && initial_seeds.size() >= 2 && uncovered.size() > 1) {
      // bridge the start's component and the goal's: best candidates first, one random last
      const RegionGraph graph(res.set, opt.interior_margin_rad);
      const std::vector<int> comp = graph.components();
      auto comp_of = [&](const Eigen::VectorXd& q) {
        for (std::size_t r = 0; r < res.set.regions.size(); ++r)
          if (res.set.regions[r].contains(q)) return comp[r];
        return -1;
      };
      const int ca = comp_of(initial_seeds[0]), cb = comp_of(initial_seeds[1]);
      if (ca >= 0 && cb >= 0 && ca != cb) {
        auto violation = [&](const Eigen::VectorXd& q, int c) {
          double best = std::numeric_limits<double>::infinity();
          for (std::size_t r = 0; r < res.set.regions.size(); ++r)
            if (comp[r] == c) best = std::min(best, -res.set.regions[r].depth(q));
          return best;
        };
        std::vector<std::pair<double, std::size_t>> score(uncovered.size());
        for (std::size_t i = 0; i < uncovered.size(); ++i)
          score[i] = {violation(uncovered[i], ca) + violation(uncovered[i], cb), i};
        std::sort(score.begin(), score.end());
        std::uniform_int_distribution<std::size_t> pick(0, uncovered.size() - 1);
        std::vector<Eigen::VectorXd> ordered;
        for (int i = 0; i + 1 < opt.seeds_per_round && i < static_cast<int>(score.size()); ++i)
          ordered.push_back(uncovered[score[static_cast<std::size_t>(i)].second]);
        ordered.push_back(uncovered[pick(rng)]);
        uncovered = std::move(ordered);
      }
    }
    int grown = 0;
    for (const auto& q : uncovered) {
      if (grown >= opt.seeds_per_round || elapsed() >= opt.time_budget_s ||
          static_cast<int>(res.set.regions.size()) >= opt.max_regions)
        break;
      if (covered(q)) continue;
      grow(q);
      ++grown;
    }
  }
  res.coverage_samples = opt.coverage_samples;
  res.coverage = estimate_coverage(checker, lower, upper, res.set, opt.coverage_samples, rng,
                                   &res.collision_checks);
  res.time_s = elapsed();
  return res;
}

}  // namespace recede::regions
