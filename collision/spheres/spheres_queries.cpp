// SpheresChecker queries: in_collision (double kernel), in_collision_batch (float kernel),
// motion_valid (bisection-ordered blocks, interval certificates), distance, names and counts.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <recede/assert.hpp>

#include "primitive_distance.hpp"
#include "spheres_model.hpp"

namespace recede::collision {

using detail::box_sd;
using detail::cap_sd;
using detail::cyl_sd;
using detail::Isa;
using detail::Vec;

bool SpheresChecker::do_in_collision(const JointVector& q) {
  RECEDE_DEMAND(q.size() == model_->dof, "spheres: q has the wrong size");
  return kernel::check_one(model_->md, q.data());
}

void SpheresChecker::in_collision_batch(const JointVector* qs, int count, bool* out) {
  constexpr int kChunk = 64;
  const double* ptr[kChunk];
  for (int base = 0; base < count; base += kChunk) {
    const int n = std::min(kChunk, count - base);
    for (int i = 0; i < n; ++i) {
      RECEDE_DEMAND(qs[base + i].size() == model_->dof, "spheres: q has the wrong size");
      ptr[i] = qs[base + i].data();
    }
    add_checks(static_cast<std::uint64_t>(n));
    detail::check_batch(model_->isa, model_->mf, ptr, n, out + base);
  }
}

namespace {
// Sample indices 0..n of a motion check in bisection order: both endpoints, then every odd
// multiple of top, top / 2, ..., 1 below n (top = the largest power of two below n), each once:
// the order of motion_valid_discrete, so coarse samples come first.
class BisectionOrder {
 public:
  explicit BisectionOrder(long n) : n_(n) {
    while (top_ * 2 < n_) top_ *= 2;
    step_ = top_;
    i_ = step_;
  }
  bool next(long& index) {
    if (phase_ < 2) {
      index = phase_++ == 0 ? 0 : n_;
      return true;
    }
    while (step_ >= 1) {
      if (i_ < n_) {
        index = i_;
        i_ += 2 * step_;
        return true;
      }
      step_ /= 2;
      i_ = step_;
    }
    return false;
  }

 private:
  long n_;
  long top_ = 1;
  long step_ = 1;
  long i_ = 1;
  int phase_ = 0;
};
}  // namespace

static_assert(SpheresChecker::kCertifyInflation_m * (1 + 1e-6) + 1e-7 <= kernel::kMaxInflation_m,
              "certificates inflate beyond the obstacle pruning margin");

namespace {
// Interval certificates: between samples c and i every sphere centre moves at most
// |i - c| * D, D = sum_f lever_f |q1 - q0|_f / segments (lever_f bounds its distance from
// joint f's axis). So centre sample c free with every radius inflated by h D certifies the
// 2h + 1 samples around it (obstacle gaps shrink by <= h D, self-pair gaps by <= 2 h D); a
// failed certificate only sends its samples to the exact check. Same verdict either way.
// Returns h (0: no certificates); frame_m = each frame's share of *per_sample_m = D.
long certificate_half_width(const detail::SpheresModel& m, const JointVector& q0,
                            const JointVector& q1, long segments, double* frame_m,
                            double* per_sample_m) {
  long h = 0;
  if (m.certify && segments >= 16) {
    for (int f = 0; f < static_cast<int>(m.lever.size()); ++f) {
      frame_m[f] = 0.0;
      if (m.lever[static_cast<std::size_t>(f)] > 0)
        frame_m[f] = m.lever[static_cast<std::size_t>(f)] *
                     std::abs(q1[m.dof_index[static_cast<std::size_t>(f)]] -
                              q0[m.dof_index[static_cast<std::size_t>(f)]]) /
                     static_cast<double>(segments);
      *per_sample_m += frame_m[f];
    }
    h = *per_sample_m > 0 ? static_cast<long>(SpheresChecker::kCertifyInflation_m / *per_sample_m)
                          : segments;
    h = std::min({h, segments / 4, 256L});
  }
  return h;
}

// The certificates' float model: every sphere inflated by h D, every self pair by h times the
// motion of the frames that move it (pair_inflate: one entry per self pair).
kernel::ModelData<float> certificate_model(const detail::SpheresModel& m, long h,
                                           double per_sample_m, const double* frame_m,
                                           std::vector<float>& pair_inflate) {
  kernel::ModelData<float> wide = m.mf;
  wide.inflate_m = static_cast<float>(static_cast<double>(h) * per_sample_m * (1 + 1e-6) + 1e-7);
  for (std::size_t p = 0; p < m.pair_frames.size(); ++p) {
    double rel = 0.0;
    for (std::uint64_t bits = m.pair_frames[p]; bits != 0; bits &= bits - 1)
      rel += frame_m[__builtin_ctzll(bits)];
    pair_inflate[p] = static_cast<float>(static_cast<double>(h) * rel * (1 + 1e-6) + 1e-7);
  }
  wide.pair_inflate = pair_inflate.data();
  return wide;
}

// The certified pass: interval centres W per block in bisection order through the inflated
// kernel; the samples of each failed interval go to add_sample (true: one is in collision).
// Returns true when a sample is in collision.
template <class Sample, class AddSample, class Count>
bool certified_samples_hit(const kernel::ModelData<float>& wide, Isa isa, int W, long h,
                           long segments, Sample&& sample, AddSample&& add_sample,
                           Count&& add_checks) {
  const long w = 2 * h + 1;
  const long intervals = segments / w + 1;  // interval k: samples k w .. min(k w + 2h, n)
  double cbuf[kernel::kMaxLanes][kMaxDof];
  const double* clane[kernel::kMaxLanes];
  long ck[kernel::kMaxLanes];
  bool free_lane[kernel::kMaxLanes];
  int cn = 0;
  auto certify_block = [&]() {  // true: a sample is in collision
    for (int l = cn; l < W; ++l) clane[l] = clane[cn - 1];
    add_checks(cn);
    bool hit_lane[kernel::kMaxLanes];
    detail::check_batch(isa, wide, clane, W, hit_lane);
    for (int l = 0; l < cn; ++l) free_lane[l] = !hit_lane[l];
    const int n = cn;
    cn = 0;
    for (int l = 0; l < n; ++l) {
      if (free_lane[l]) continue;
      const long lo = ck[l] * w, hi = std::min(lo + 2 * h, segments);
      for (long i = lo; i <= hi; ++i)
        if (add_sample(i)) return true;
    }
    return false;
  };
  BisectionOrder order(intervals - 1);
  long k = 0;
  while (order.next(k)) {
    const long lo = k * w, hi = std::min(lo + 2 * h, segments);
    sample((lo + hi) / 2, cbuf[cn]);
    clane[cn] = cbuf[cn];
    ck[cn] = k;
    if (++cn == W && certify_block()) return true;
  }
  return cn > 0 && certify_block();
}
}  // namespace

bool SpheresChecker::do_motion_valid(const JointVector& q0, const JointVector& q1,
                                     double resolution_rad) {
  if (!(resolution_rad > 0.0))
    throw std::invalid_argument("motion_valid: resolution_rad must be > 0");
  const Model& m = *model_;
  RECEDE_DEMAND(q0.size() == m.dof && q1.size() == m.dof, "spheres: q has the wrong size");
  if (!m.batched_motion) return motion_valid_discrete(*this, q0, q1, resolution_rad);
  const double span = (q1 - q0).cwiseAbs().maxCoeff();
  if (!std::isfinite(span) || span / resolution_rad > 1e9)
    return motion_valid_discrete(*this, q0, q1, resolution_rad);
  const auto segments = static_cast<long>(std::ceil(span / resolution_rad));
  // Block width: 16 lanes (AVX-512) only for checks of at least kWideMinSamples samples, and
  // there not for the first exact block. An early-exiting 16-lane block costs more than an 8-lane
  // one, and blocked edges (most of the search's extensions in cluttered scenes; its direct
  // start-goal edge) are usually decided by their first block.
  const bool wide_blocks = m.lanes > kernel::kLanes && segments + 1 >= detail::kWideMinSamples;
  const int W = wide_blocks ? m.lanes : kernel::kLanes;
  const Isa narrow = m.isa == Isa::kAvx512 ? Isa::kAvx2 : m.isa;
  const Isa isa = wide_blocks ? m.isa : narrow;
  bool first_block = true;
  auto block_width = [&] { return first_block ? kernel::kLanes : W; };
  const int dof = m.dof;
  // Sample i of the contract, exactly as motion_valid_discrete computes it (q1 - q0 once, in
  // local arrays the compiler knows do not alias the sample buffers: the same bits).
  double from[kMaxDof], delta[kMaxDof];
  for (int j = 0; j < dof; ++j) from[j] = q0[j], delta[j] = q1[j] - q0[j];
  const double segments_d = static_cast<double>(segments);
  auto sample = [&](long i, double* q) {
    if (i == 0) {
      for (int j = 0; j < dof; ++j) q[j] = q0[j];
    } else if (i >= segments) {
      for (int j = 0; j < dof; ++j) q[j] = q1[j];
    } else {  // q0 + (q1 - q0) * (i / segments)
      const double t = static_cast<double>(i) / segments_d;
      for (int j = 0; j < dof; ++j) q[j] = from[j] + delta[j] * t;
    }
  };
  double buf[kernel::kMaxLanes][kMaxDof];
  const double* lane[kernel::kMaxLanes];
  int count = 0;
  // One block of exact samples: the float kernel with the any-lane exit; a lane it finds in
  // collision by more than the float slack (sure bits) decides the block, else a flagged block is
  // decided in double, flagged lanes first (batch-only hits, within the float slack of contact,
  // are free there).
  auto block_hits = [&]() {
    const int width = block_width();
    for (int l = count; l < width; ++l) lane[l] = lane[count - 1];
    add_checks(static_cast<std::uint64_t>(count));
    unsigned sure = 0;
    const unsigned bits = detail::check_block_any(first_block ? narrow : isa, m.mf, lane, &sure);
    first_block = false;
    count = 0;
    if (bits == 0) return false;
    if (sure != 0) return true;  // beyond the float slack: check_one would say the same
    for (int pass = 0; pass < 2; ++pass)
      for (int l = 0; l < width; ++l)
        if ((((bits >> l) & 1u) != 0) == (pass == 0) && kernel::check_one(m.md, lane[l]))
          return true;
    return false;
  };
  auto add_sample = [&](long i) {  // true: a sample is in collision
    sample(i, buf[count]);
    lane[count] = buf[count];
    return ++count == block_width() && block_hits();
  };
  double per_sample_m = 0.0;
  double frame_m[kernel::kMaxLinks];  // per frame: its share of per_sample_m
  const long h = certificate_half_width(m, q0, q1, segments, frame_m, &per_sample_m);
  // h = 1 (runs of 3 samples) pays already: at 0.005 rad a sample moves the spheres by ~1-2 cm,
  // and the free edges of a final re-check are certified a third at a time (the obstacle
  // pruning's spare is 2 cm).
  if (h >= 1) {
    const kernel::ModelData<float> wide =
        certificate_model(m, h, per_sample_m, frame_m, pair_inflate_);
    if (certified_samples_hit(wide, isa, W, h, segments, sample, add_sample,
                              [this](int n) { add_checks(static_cast<std::uint64_t>(n)); }))
      return false;
    return count == 0 || !block_hits();
  }
  BisectionOrder order(segments <= 1 ? 1 : segments);
  long i = 0;
  while (order.next(i))
    if (add_sample(i)) return false;
  return count == 0 || !block_hits();
}

DistanceResult SpheresChecker::do_distance(const JointVector& q) {
  const Model& m = *model_;
  RECEDE_DEMAND(q.size() == m.dof, "spheres: q has the wrong size");
  std::vector<Pose> X(static_cast<std::size_t>(m.robot.num_links()));
  m.robot.forward_kinematics(q, X);
  const int S = static_cast<int>(m.sphere_link.size());
  std::vector<Vec> c(static_cast<std::size_t>(S));
  for (int k = 0; k < S; ++k) {
    const double* s = &m.d.sphere[4 * static_cast<std::size_t>(k)];
    c[static_cast<std::size_t>(k)] =
        X[static_cast<std::size_t>(m.sphere_link[static_cast<std::size_t>(k)])] *
        Vec(s[0], s[1], s[2]);
  }
  DistanceResult best;
  best.distance_m = std::numeric_limits<double>::infinity();
  auto consider = [&](double dist, int a, int b) {
    if (dist < best.distance_m) best = {dist, a, b};
  };
  for (int k = 0; k < S; ++k) {
    const Vec& x = c[static_cast<std::size_t>(k)];
    const double r = m.d.sphere[4 * static_cast<std::size_t>(k) + 3];
    for (std::size_t o = 0; o < m.sph_obs.size(); ++o) {
      const double* s = &m.d.sph[4 * o];
      consider((x - Vec(s[0], s[1], s[2])).norm() - s[3] - r, k, S + m.sph_obs[o]);
    }
    for (std::size_t o = 0; o < m.box_obs.size(); ++o)
      consider(box_sd(x, &m.d.box[15 * o]) - r, k, S + m.box_obs[o]);
    for (std::size_t o = 0; o < m.cyl_obs.size(); ++o)
      consider(cyl_sd(x, &m.d.cyl[8 * o]) - r, k, S + m.cyl_obs[o]);
    for (std::size_t o = 0; o < m.cap_obs.size(); ++o)
      consider(cap_sd(x, &m.d.cap[8 * o]) - r, k, S + m.cap_obs[o]);
  }
  for (std::size_t p = 0; p < m.self_pairs.size(); p += 2) {
    const int a = m.self_pairs[p], b = m.self_pairs[p + 1];
    for (int ka = m.sphere_begin[a]; ka < m.sphere_begin[a + 1]; ++ka)
      for (int kb = m.sphere_begin[b]; kb < m.sphere_begin[b + 1]; ++kb)
        consider((c[static_cast<std::size_t>(ka)] - c[static_cast<std::size_t>(kb)]).norm() -
                     m.d.sphere[4 * static_cast<std::size_t>(ka) + 3] -
                     m.d.sphere[4 * static_cast<std::size_t>(kb) + 3],
                 ka, kb);
  }
  if (!std::isfinite(best.distance_m)) best.distance_m = std::numeric_limits<double>::max();
  return best;
}

std::unique_ptr<CollisionChecker> SpheresChecker::clone() const {
  return std::unique_ptr<CollisionChecker>(new SpheresChecker(model_));
}

std::string SpheresChecker::body_name(int body) const {
  const int S = static_cast<int>(model_->sphere_link.size());
  if (body >= 0 && body < S) return model_->sphere_names[static_cast<std::size_t>(body)];
  if (body >= S && body < S + static_cast<int>(model_->obstacle_names.size()))
    return "obstacle:" + model_->obstacle_names[static_cast<std::size_t>(body - S)];
  return "<none>";
}

int SpheresChecker::num_spheres() const { return static_cast<int>(model_->sphere_link.size()); }
int SpheresChecker::num_self_pairs() const {
  return static_cast<int>(model_->self_pairs.size() / 2);
}
int SpheresChecker::num_obstacle_primitives() const {
  return static_cast<int>(model_->sph_obs.size() + model_->box_obs.size() + model_->cyl_obs.size() +
                          model_->cap_obs.size());
}
bool SpheresChecker::uses_avx2() const { return model_->isa != Isa::kPortable; }
int SpheresChecker::lanes() const { return model_->lanes; }

}  // namespace recede::collision
