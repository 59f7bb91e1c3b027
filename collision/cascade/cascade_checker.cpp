#include "cascade_checker.hpp"

#include <stdexcept>

namespace recede::collision {

CascadeChecker::CascadeChecker(PluginPtr<CollisionChecker> fast, PluginPtr<CollisionChecker> exact)
    : fast_(std::move(fast)), exact_(std::move(exact)) {
  if (!fast_ || !exact_) throw std::invalid_argument("cascade: both backends are required");
}

CascadeChecker::~CascadeChecker() = default;

bool CascadeChecker::do_in_collision(const JointVector& q) {
  if (!fast_->in_collision(q)) return false;
  ++exact_queries_;
  return exact_->in_collision(q);
}

DistanceResult CascadeChecker::do_distance(const JointVector& q) { return exact_->distance(q); }

bool CascadeChecker::do_motion_valid(const JointVector& q0, const JointVector& q1,
                                     double resolution_rad) {
  if (!(resolution_rad > 0.0))
    throw std::invalid_argument("motion_valid: resolution_rad must be > 0");
  const std::uint64_t before = fast_->checks();
  const bool fast_ok = fast_->motion_valid(q0, q1, resolution_rad);
  add_checks(fast_->checks() - before);
  if (fast_ok) {
    ++fast_motion_passes_;
    return true;
  }
  ++fast_motion_fails_;
  // Every sample again: fast first (cheap), the exact backend where the fast one hits.
  return motion_valid_discrete(*this, q0, q1, resolution_rad);
}

std::unique_ptr<CollisionChecker> CascadeChecker::clone() const {
  return std::make_unique<CascadeChecker>(fast_.adopt(fast_->clone()),
                                          exact_.adopt(exact_->clone()));
}

std::string CascadeChecker::body_name(int body) const { return exact_->body_name(body); }

}  // namespace recede::collision
