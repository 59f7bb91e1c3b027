// The collision checks against moving obstacles: swept over a window, time-indexed, combined.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <recede/features.hpp>

#include "../online.hpp"

namespace recede::online {

namespace {
constexpr double kMaxWindowSamples = 1e5;  ///< checker copies of one window, a memory bound
}  // namespace

SweptChecker::SweptChecker(const CollisionChecker& base, const Scene& scene, double sample_dt_s)
    : scene_(&scene), sample_dt_s_(sample_dt_s) {
  if (!(sample_dt_s > 0)) throw std::invalid_argument("SweptChecker: sample_dt_s must be > 0");
  add_copy(base.clone());
  moving_.front()->set_obstacle_poses(scene.poses_at(0.0));
}

void SweptChecker::add_copy(std::unique_ptr<CollisionChecker> copy) {
  moving_.push_back(&require_feature<MovingObstacles>(*copy, "the collision checker"));
  copies_.push_back(std::move(copy));
}

void SweptChecker::set_window(double t0_s, double t1_s) {
  const double span = std::max(0.0, t1_s - t0_s);
  const double samples = std::ceil(span / sample_dt_s_) + 1;
  if (!(samples <= kMaxWindowSamples))  // the pipeline refuses such configs before running
    throw std::invalid_argument("SweptChecker: more than 100000 obstacle samples in a window");
  const auto n = static_cast<std::size_t>(samples);
  while (copies_.size() < n) add_copy(copies_.front()->clone());
  active_ = n;
  for (std::size_t i = 0; i < n; ++i) {
    const double t =
        n == 1 ? t0_s : t0_s + span * static_cast<double>(i) / static_cast<double>(n - 1);
    moving_[i]->set_obstacle_poses(scene_->poses_at(t));
  }
}

bool SweptChecker::do_in_collision(const JointVector& q) {
  for (std::size_t i = 0; i < active_; ++i)
    if (copies_[i]->in_collision(q)) return true;
  return false;
}

DistanceResult SweptChecker::do_distance(const JointVector& q) {
  DistanceResult best;
  best.distance_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < active_; ++i) {
    const DistanceResult d = copies_[i]->distance(q);
    if (d.distance_m < best.distance_m) best = d;
  }
  return best;
}

std::unique_ptr<CollisionChecker> SweptChecker::clone() const {
  auto c = std::make_unique<SweptChecker>(*copies_.front(), *scene_, sample_dt_s_);
  c->copies_.clear();
  c->moving_.clear();
  for (const auto& k : copies_) c->add_copy(k->clone());  // clones copy current poses
  c->active_ = active_;
  return c;
}

std::string SweptChecker::body_name(int body) const { return copies_.front()->body_name(body); }

bool CombinedChecker::do_in_collision(const JointVector& q) {
  return static_->in_collision(q) || moving_->in_collision(q);
}

DistanceResult CombinedChecker::do_distance(const JointVector& q) {
  const DistanceResult a = static_->distance(q), b = moving_->distance(q);
  return a.distance_m <= b.distance_m ? a : b;
}

std::unique_ptr<CollisionChecker> CombinedChecker::clone() const {
  auto m = moving_->clone();
  auto* swept = dynamic_cast<SweptChecker*>(m.get());
  auto c = std::make_unique<CombinedChecker>(static_->clone(), *swept);
  c->own_moving_ = std::move(m);
  return c;
}

void TimedMotion::add(double t_s, const JointVector& q) {
  if (kept_.empty() && !has_pending_) {
    kept_.push_back({t_s, q});
    return;
  }
  const JointVector& last = kept_.back().q;
  if (has_pending_ && (q - last).cwiseAbs().maxCoeff() > resolution_rad_)
    kept_.push_back(pending_);  // the last sample within the resolution of the kept one
  pending_.t_s = t_s;
  pending_.q = q;
  has_pending_ = true;
}

const std::vector<TimedConfig>& TimedMotion::samples() {
  if (has_pending_) kept_.push_back(pending_);
  has_pending_ = false;
  return kept_;
}

TimedChecker::TimedChecker(const CollisionChecker& base, const Scene& scene, double grid_dt_s,
                           double timing_margin)
    : checker_(base.clone()),
      moving_(&require_feature<MovingObstacles>(*checker_, "the collision checker")),
      scene_(&scene),
      grid_dt_s_(grid_dt_s),
      timing_margin_(timing_margin) {
  if (!(grid_dt_s > 0)) throw std::invalid_argument("TimedChecker: grid_dt_s must be > 0");
  if (!(timing_margin >= 0))
    throw std::invalid_argument("TimedChecker: timing_margin must be >= 0");
}

double TimedChecker::first_hit(const std::vector<TimedConfig>& m, double now_s, double until_s) {
  pairs_.clear();
  spans_.assign(m.size(), {0.0, 0.0});
  const std::size_t n = m.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double t = m[i].t_s;
    if (t > until_s) break;
    // The arm is at (within the resolution of) sample i from half-way after the previous sample
    // to half-way before the next; the last sample holds until until_s.
    double a = i == 0 ? t : 0.5 * (m[i - 1].t_s + t);
    double b = i + 1 < n ? 0.5 * (t + m[i + 1].t_s) : until_s;
    a = std::max(a, now_s);
    b = std::min(b, until_s);
    if (b < a) continue;
    spans_[i] = {a, b};
    const double e = timing_margin_ * std::max(0.0, t - now_s);
    const auto k0 = static_cast<long>(std::floor((a - e) / grid_dt_s_));
    const auto k1 = static_cast<long>(std::ceil((b + e) / grid_dt_s_));
    for (long k = k0; k <= k1; ++k) pairs_.emplace_back(k, i);
  }
  std::sort(pairs_.begin(), pairs_.end());
  long current = std::numeric_limits<long>::min();
  for (const auto& [k, i] : pairs_) {
    if (k != current) {
      moving_->set_obstacle_poses(scene_->poses_at(static_cast<double>(k) * grid_dt_s_));
      current = k;
    }
    if (checker_->in_collision(m[i].q))  // contact at the grid time, while the arm is there
      return std::clamp(static_cast<double>(k) * grid_dt_s_, spans_[i].first, spans_[i].second);
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace recede::online
