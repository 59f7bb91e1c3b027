#include "recede/mpc/ipm_qp.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace recede::mpc {

const char* to_string(IpmStatus s) noexcept {
  switch (s) {
    case IpmStatus::solved:
      return "solved";
    case IpmStatus::primal_infeasible:
      return "primal_infeasible";
    case IpmStatus::max_iterations:
      return "max_iterations";
    case IpmStatus::invalid_input:
      return "invalid_input";
    case IpmStatus::numerical_error:
      return "numerical_error";
  }
  return "unknown";
}

namespace {

using Sp = Eigen::SparseMatrix<double>;
using SpRow = Eigen::SparseMatrix<double, Eigen::RowMajor>;
using Vec = Eigen::VectorXd;
using Trip = Eigen::Triplet<double>;

bool finite_values(const Sp& m) {
  for (int k = 0; k < m.outerSize(); ++k)
    for (Sp::InnerIterator it(m, k); it; ++it)
      if (!std::isfinite(it.value())) return false;
  return true;
}

double inf_norm(const Vec& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

/// Largest alpha in (0, 1] with v + alpha dv >= 0 (1 when no component decreases).
double max_step(const Vec& v, const Vec& dv) {
  double a = 1.0;
  for (int i = 0; i < v.size(); ++i)
    if (dv(i) < 0) a = std::min(a, -v(i) / dv(i));
  return a;
}

// The inequality part G x <= h and the equality part E x = b of l <= A x <= u, and the Newton
// system of one interior-point iteration.
class Kkt {
 public:
  Kkt(const Sp& p_full, const Sp& g, const Sp& e, const IpmSettings& st)
      : p_(p_full), g_(g), gt_(g.transpose()), e_(e), et_(e.transpose()), st_(st) {}

  int n() const { return static_cast<int>(p_.rows()); }
  int me() const { return static_cast<int>(e_.rows()); }
  const Sp& g() const { return g_; }
  const Sp& gt() const { return gt_; }
  const Sp& e() const { return e_; }
  const Sp& et() const { return et_; }
  const Sp& p() const { return p_; }

  /// Factorises [P + Gᵀ diag(d) G + δI, Eᵀ; E, −εI]; false on a numerical failure.
  bool factor(const Vec& d) {
    const int n_ = n(), m_ = me();
    h_ = p_ + gt_ * d.asDiagonal() * g_;
    trip_.clear();
    trip_.reserve(static_cast<std::size_t>(h_.nonZeros() + 2 * e_.nonZeros() + n_ + m_));
    for (int c = 0; c < h_.outerSize(); ++c)
      for (Sp::InnerIterator it(h_, c); it; ++it)
        trip_.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
    for (int c = 0; c < e_.outerSize(); ++c)
      for (Sp::InnerIterator it(e_, c); it; ++it) {
        trip_.emplace_back(n_ + static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
        trip_.emplace_back(static_cast<int>(it.col()), n_ + static_cast<int>(it.row()), it.value());
      }
    k0_.resize(n_ + m_, n_ + m_);
    k0_.setFromTriplets(trip_.begin(), trip_.end());
    for (int i = 0; i < n_; ++i) trip_.emplace_back(i, i, st_.reg_primal);
    for (int i = 0; i < m_; ++i) trip_.emplace_back(n_ + i, n_ + i, -st_.reg_dual);
    Sp k(n_ + m_, n_ + m_);
    k.setFromTriplets(trip_.begin(), trip_.end());
    if (!analysed_) {
      ldlt_.analyzePattern(k);
      analysed_ = true;
    }
    ldlt_.factorize(k);
    return ldlt_.info() == Eigen::Success;
  }

  /// Solves K0 [dx; dy] = rhs (the unregularised matrix) by refining the regularised solve.
  Vec solve(const Vec& rhs) const {
    Vec sol = ldlt_.solve(rhs);
    for (int r = 0; r < st_.refine_iter; ++r) {
      const Vec res = rhs - k0_ * sol;
      if (inf_norm(res) <= 1e-14 * (1.0 + inf_norm(rhs))) break;
      sol += ldlt_.solve(res);
    }
    return sol;
  }

 private:
  Sp p_, g_, gt_, e_, et_;
  IpmSettings st_;
  Sp h_, k0_;
  std::vector<Trip> trip_;
  Eigen::SimplicialLDLT<Sp, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
  bool analysed_ = false;
};

}  // namespace

namespace {

// The interior-point iteration on a checked (and scaled) problem.
/// The rows of l <= A x <= u as equalities E x = b and inequalities G x <= h (an upper bound
/// a x <= u as +a, a lower bound a x >= l as -a x <= -l; a row with both bounds gives two), with
/// the map back from each row of A to its equality / upper / lower row (-1: none).
struct SplitRows {
  Sp e, g;
  Vec b, h;
  std::vector<int> eq_of_row, up_of_row, lo_of_row;
};

SplitRows split_rows(const SparseQp& qp) {
  const int n = static_cast<int>(qp.q.size());
  const int m = static_cast<int>(qp.l.size());
  const SpRow a_rows = qp.a;
  std::vector<Trip> te, tg;
  std::vector<double> b, h;
  std::vector<int> eq_of_row(static_cast<std::size_t>(m), -1), up_of_row(eq_of_row),
      lo_of_row(eq_of_row);
  for (int i = 0; i < m; ++i) {
    const bool lo = qp.l(i) > -kAdmmInfinity, up = qp.u(i) < kAdmmInfinity;
    auto add = [&](std::vector<Trip>& t, int r, double sign) {
      for (SpRow::InnerIterator it(a_rows, i); it; ++it)
        t.emplace_back(r, static_cast<int>(it.col()), sign * it.value());
    };
    if (lo && up && qp.l(i) == qp.u(i)) {
      eq_of_row[static_cast<std::size_t>(i)] = static_cast<int>(b.size());
      add(te, static_cast<int>(b.size()), 1.0);
      b.push_back(qp.u(i));
      continue;
    }
    if (up) {
      up_of_row[static_cast<std::size_t>(i)] = static_cast<int>(h.size());
      add(tg, static_cast<int>(h.size()), 1.0);
      h.push_back(qp.u(i));
    }
    if (lo) {
      lo_of_row[static_cast<std::size_t>(i)] = static_cast<int>(h.size());
      add(tg, static_cast<int>(h.size()), -1.0);
      h.push_back(-qp.l(i));
    }
  }
  const int me = static_cast<int>(b.size()), mi = static_cast<int>(h.size());
  SplitRows out;
  out.e.resize(me, n);
  out.g.resize(mi, n);
  out.e.setFromTriplets(te.begin(), te.end());
  out.g.setFromTriplets(tg.begin(), tg.end());
  out.b = Eigen::Map<const Vec>(b.data(), me);
  out.h = Eigen::Map<const Vec>(h.data(), mi);
  out.eq_of_row = std::move(eq_of_row);
  out.up_of_row = std::move(up_of_row);
  out.lo_of_row = std::move(lo_of_row);
  return out;
}

IpmResult solve_checked(const SparseQp& qp, const IpmSettings& st) {
  IpmResult out;
  const int n = static_cast<int>(qp.q.size());
  const int m = static_cast<int>(qp.l.size());
  const SplitRows rows = split_rows(qp);
  const int me = static_cast<int>(rows.b.size()), mi = static_cast<int>(rows.h.size());
  const Vec& bv = rows.b;
  const Vec& hv = rows.h;
  const Sp p_full = qp.p.selfadjointView<Eigen::Upper>();
  Kkt kkt(p_full, rows.g, rows.e, st);

  // Start: the solution of the system with unit scaling, slacks and duals pushed inside.
  Vec x = Vec::Zero(n), y = Vec::Zero(me), z = Vec::Ones(mi), s = Vec::Ones(mi);
  if (!kkt.factor(Vec::Ones(mi))) {
    out.status = IpmStatus::numerical_error;
    return out;
  }
  {
    Vec rhs(n + me);
    rhs.head(n) = -qp.q + kkt.gt() * hv;
    rhs.tail(me) = bv;
    const Vec sol = kkt.solve(rhs);
    x = sol.head(n);
    y = sol.tail(me);
    const Vec slack = hv - kkt.g() * x;
    for (int i = 0; i < mi; ++i) s(i) = std::max(slack(i), 1.0);
  }

  const double scale_d = 1.0 + inf_norm(qp.q);
  const double scale_p = 1.0 + std::max(inf_norm(bv), inf_norm(hv));
  Vec r_d, r_e, r_i, dx, dy, dz, ds;
  auto direction = [&](const Vec& r_c) {
    Vec rhs(n + me);
    rhs.head(n) = -r_d + kkt.gt() * ((r_c - z.cwiseProduct(r_i)).cwiseQuotient(s));
    rhs.tail(me) = -r_e;
    const Vec sol = kkt.solve(rhs);
    dx = sol.head(n);
    dy = sol.tail(me);
    const Vec gdx = kkt.g() * dx;
    dz = (-r_c + z.cwiseProduct(r_i) + z.cwiseProduct(gdx)).cwiseQuotient(s);
    ds = -r_i - gdx;
  };
  out.status = IpmStatus::max_iterations;
  for (int it = 0; it <= st.max_iter; ++it) {
    r_d = p_full * x + qp.q + kkt.gt() * z + kkt.et() * y;
    r_e = kkt.e() * x - bv;
    r_i = kkt.g() * x + s - hv;
    const double mu = mi > 0 ? s.dot(z) / mi : 0.0;
    out.iterations = it;
    if (!r_d.allFinite() || !r_e.allFinite() || !r_i.allFinite() || !std::isfinite(mu)) {
      out.status = IpmStatus::numerical_error;
      break;
    }
    if (inf_norm(r_d) <= st.eps * scale_d && inf_norm(r_e) <= st.eps * scale_p &&
        inf_norm(r_i) <= st.eps * scale_p && mu <= st.eps) {
      out.status = IpmStatus::solved;
      break;
    }
    if (mi > 0 && inf_norm(z) > 1e14) {  // the duals run away: no interior point exists
      out.status = IpmStatus::primal_infeasible;
      break;
    }
    if (it == st.max_iter) break;
    if (!kkt.factor(z.cwiseQuotient(s))) {
      out.status = IpmStatus::numerical_error;
      break;
    }
    // Predictor (affine scaling), then Mehrotra's corrector with centring sigma = (mu_aff/mu)^3.
    direction(s.cwiseProduct(z));
    double alpha = std::min(max_step(s, ds), max_step(z, dz));
    Vec r_c = s.cwiseProduct(z);
    if (mi > 0) {
      const double mu_aff = (s + alpha * ds).dot(z + alpha * dz) / mi;
      const double sigma = std::pow(std::clamp(mu_aff / std::max(mu, 1e-300), 0.0, 1.0), 3);
      const Vec centre = Vec::Constant(mi, sigma * mu);
      r_c += ds.cwiseProduct(dz) - centre;
      direction(r_c);
      alpha = std::min(1.0, st.step_fraction * std::min(max_step(s, ds), max_step(z, dz)));
      // Safeguard: when the second-order correction makes the step short or raises the gap (it
      // can cycle near degenerate vertices), take the plain centred Newton step instead.
      const double mu_new = (s + alpha * ds).dot(z + alpha * dz) / mi;
      if (alpha < 0.1 || mu_new > (1.0 - 0.01 * alpha) * mu) {
        const double sig = std::max(sigma, 0.1);
        direction(s.cwiseProduct(z) - Vec::Constant(mi, sig * mu));
        alpha = std::min(1.0, st.step_fraction * std::min(max_step(s, ds), max_step(z, dz)));
        // Merit: the gap plus the residuals, which fall as (1 - alpha) along a Newton step (the
        // constraints are linear); the gap is a convex quadratic in alpha and a long step can
        // raise it by ds'dz alpha^2. Halve the step until the merit falls by 10 % of alpha.
        const double res =
            inf_norm(r_d) / scale_d + inf_norm(r_e) / scale_p + inf_norm(r_i) / scale_p;
        const double merit0 = mu + res;
        for (int k = 0; k < 30; ++k) {
          const double merit = (s + alpha * ds).dot(z + alpha * dz) / mi + (1.0 - alpha) * res;
          if (merit <= (1.0 - 0.1 * alpha) * merit0) break;
          alpha *= 0.5;
        }
      }
    }
    x += alpha * dx;
    y += alpha * dy;
    z += alpha * dz;
    s += alpha * ds;
  }

  out.x = x;
  out.y = Vec::Zero(m);
  for (int i = 0; i < m; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (rows.eq_of_row[k] >= 0) out.y(i) = y(rows.eq_of_row[k]);
    if (rows.up_of_row[k] >= 0) out.y(i) += z(rows.up_of_row[k]);
    if (rows.lo_of_row[k] >= 0) out.y(i) -= z(rows.lo_of_row[k]);
  }
  out.objective = 0.5 * x.dot(p_full * x) + qp.q.dot(x);
  const Vec viol = (kkt.g() * x - hv).cwiseMax(0.0);
  out.prim_res = std::max(inf_norm(kkt.e() * x - bv), inf_norm(viol));
  out.dual_res =
      inf_norm(p_full * x + qp.q + (m > 0 ? Vec(qp.a.transpose() * out.y) : Vec::Zero(n)));
  out.gap = mi > 0 ? s.dot(z) / mi : 0.0;
  return out;
}

}  // namespace

IpmResult solve_ipm(const SparseQp& qp, const IpmSettings& st) {
  IpmResult out;
  const int n = static_cast<int>(qp.q.size());
  const int m = static_cast<int>(qp.l.size());
  if (qp.p.rows() != n || qp.p.cols() != n || qp.u.size() != m || (m > 0 && qp.a.rows() != m) ||
      (m > 0 && qp.a.cols() != n) || !qp.q.allFinite() || !finite_values(qp.p) ||
      !finite_values(qp.a))
    return out;
  for (int i = 0; i < m; ++i)
    if (std::isnan(qp.l(i)) || std::isnan(qp.u(i)) || qp.l(i) > qp.u(i)) return out;

  // Ruiz equilibration of [P Aᵀ; A 0] (variables x = D x̃, rows scaled by E) and a cost factor c:
  // the MPC's standard form mixes rad, rad/s, rad/s² and h-powers over many decades.
  Vec d = Vec::Ones(n), e = Vec::Ones(m);
  Sp p = Sp(qp.p.selfadjointView<Eigen::Upper>());
  Sp a = qp.a;
  if (m == 0) a.resize(0, n);
  for (int iter = 0; iter < st.scaling_iters; ++iter) {
    Vec col = Vec::Zero(n), row = Vec::Zero(m);
    for (int c = 0; c < p.outerSize(); ++c)
      for (Sp::InnerIterator it(p, c); it; ++it) col(c) = std::max(col(c), std::abs(it.value()));
    for (int c = 0; c < a.outerSize(); ++c)
      for (Sp::InnerIterator it(a, c); it; ++it) {
        col(c) = std::max(col(c), std::abs(it.value()));
        row(it.row()) = std::max(row(it.row()), std::abs(it.value()));
      }
    auto factor = [](double v) { return v > 1e-12 ? 1.0 / std::sqrt(v) : 1.0; };
    const Vec dc = col.unaryExpr(factor), dr = row.unaryExpr(factor);
    p = dc.asDiagonal() * p * dc.asDiagonal();
    a = dr.asDiagonal() * a * dc.asDiagonal();
    d = d.cwiseProduct(dc);
    e = e.cwiseProduct(dr);
  }
  const Vec qs = d.cwiseProduct(qp.q);
  const double cost = 1.0 / std::max(1.0, inf_norm(qs));
  SparseQp scaled;
  scaled.p = cost * p;
  scaled.q = cost * qs;
  scaled.a = a;
  scaled.l = qp.l;
  scaled.u = qp.u;
  for (int i = 0; i < m; ++i) {
    if (scaled.l(i) > -kAdmmInfinity) scaled.l(i) *= e(i);
    if (scaled.u(i) < kAdmmInfinity) scaled.u(i) *= e(i);
  }
  const IpmResult r = solve_checked(scaled, st);
  out.status = r.status;
  out.iterations = r.iterations;
  out.gap = r.gap;
  out.x = d.cwiseProduct(r.x);
  out.y = e.cwiseProduct(r.y) / cost;
  const Sp p_full = qp.p.selfadjointView<Eigen::Upper>();
  out.objective = 0.5 * out.x.dot(p_full * out.x) + qp.q.dot(out.x);
  const Vec ax = m > 0 ? Vec(qp.a * out.x) : Vec();
  for (int i = 0; i < m; ++i)
    out.prim_res = std::max({out.prim_res, qp.l(i) - ax(i), ax(i) - qp.u(i)});
  out.dual_res =
      inf_norm(p_full * out.x + qp.q + (m > 0 ? Vec(qp.a.transpose() * out.y) : Vec::Zero(n)));
  return out;
}

}  // namespace recede::mpc
