#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace recede::online {

std::string fmt(const char* f, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

void add_event(std::vector<Event>& events, double t_s, std::string kind, std::string detail,
               double wall_s, bool ok) {
  Event e;
  e.t_s = t_s, e.kind = std::move(kind), e.detail = std::move(detail), e.duration_s = wall_s;
  e.ok = ok;
  events.push_back(std::move(e));
}

long check_stride(const LoopInput& in) {
  return std::max(1L, std::lround(in.settings.check_period_s / in.control_period_s));
}

double segment_distance(const JointVector& q, const JointVector& a, const JointVector& b,
                        double* u_out) {
  const JointVector ab = b - a;
  const double l2 = ab.squaredNorm();
  const double u = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  if (u_out) *u_out = u;
  return (q - (a + u * ab)).norm();
}

double max_jump(const JointState& a, const JointState& b) {
  return std::max({(a.q - b.q).cwiseAbs().maxCoeff(), (a.qd - b.qd).cwiseAbs().maxCoeff(),
                   (a.qdd - b.qdd).cwiseAbs().maxCoeff()});
}

}  // namespace recede::online
