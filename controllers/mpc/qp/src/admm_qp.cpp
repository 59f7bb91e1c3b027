// OSQP-style ADMM (Stellato, Banjac, Goulart, Bemporad, Boyd 2020), written from the paper.

#include "recede/mpc/admm_qp.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/SparseCholesky>

namespace recede::mpc {

namespace {
using SpMat = Eigen::SparseMatrix<double>;
constexpr double kRhoMin = 1e-6;
constexpr double kRhoMax = 1e6;
constexpr double kRhoEqFactor = 1e3;
constexpr double kScaleMin = 1e-4;
constexpr double kScaleMax = 1e4;
constexpr double kDivTol = 1e-30;

double inf_norm(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }
bool is_inf_upper(double u) { return u >= kAdmmInfinity; }
bool is_inf_lower(double l) { return l <= -kAdmmInfinity; }
double clip_scale(double v) {
  if (v < kScaleMin) return 1.0;
  return std::min(v, kScaleMax);
}
}  // namespace

const char* to_string(AdmmStatus s) noexcept {
  switch (s) {
    case AdmmStatus::solved:
      return "solved";
    case AdmmStatus::primal_infeasible:
      return "primal_infeasible";
    case AdmmStatus::dual_infeasible:
      return "dual_infeasible";
    case AdmmStatus::max_iterations:
      return "max_iterations";
    case AdmmStatus::invalid_input:
      return "invalid_input";
  }
  return "?";
}

struct AdmmQpSolver::Impl {
  AdmmSettings set;
  int n = 0, m = 0;
  bool ready = false;
  SpMat p;  // scaled, full symmetric
  SpMat a;  // scaled
  Eigen::VectorXd q, l, u;  // scaled
  Eigen::VectorXd dsc, esc;  // D, E
  double csc = 1.0;
  Eigen::VectorXd rho_vec, rho_inv;
  std::vector<char> is_eq;
  double rho = 0.1;
  SpMat kkt;  // upper triangle
  std::vector<Eigen::Index> rho_diag_index;
  Eigen::SimplicialLDLT<SpMat, Eigen::Upper> ldlt;
  Eigen::VectorXd x, z, y, xt, zt, rhs, sol, x_prev, y_prev, ax, px, aty, dx, dy;

  bool finite(const SparseQp& qp) const {
    for (int k = 0; k < qp.p.outerSize(); ++k)
      for (SpMat::InnerIterator it(qp.p, k); it; ++it)
        if (!std::isfinite(it.value())) return false;
    for (int k = 0; k < qp.a.outerSize(); ++k)
      for (SpMat::InnerIterator it(qp.a, k); it; ++it)
        if (!std::isfinite(it.value())) return false;
    if (!qp.q.allFinite()) return false;
    for (int i = 0; i < qp.l.size(); ++i)
      if (std::isnan(qp.l(i)) || std::isnan(qp.u(i)) || qp.l(i) > qp.u(i)) return false;
    return true;
  }

  void set_rho_vec() {
    for (int i = 0; i < m; ++i) {
      if (is_inf_lower(l(i)) && is_inf_upper(u(i))) {
        rho_vec(i) = kRhoMin;
      } else if (is_eq[i]) {
        rho_vec(i) = kRhoEqFactor * rho;
      } else {
        rho_vec(i) = rho;
      }
      rho_inv(i) = 1.0 / rho_vec(i);
    }
  }

  void classify_rows() {
    is_eq.assign(m, 0);
    for (int i = 0; i < m; ++i)
      is_eq[i] = (u(i) - l(i)) < 1e-4 * std::max(1.0, std::abs(l(i))) ? 1 : 0;
  }

  AdmmStatus setup(const SparseQp& qp, const AdmmSettings& s) {
    ready = false;
    set = s;
    n = static_cast<int>(qp.q.size());
    m = static_cast<int>(qp.l.size());
    if (qp.p.rows() != n || qp.p.cols() != n || qp.a.cols() != n || qp.a.rows() != m ||
        qp.u.size() != m || !finite(qp) || !(s.rho > 0) || !(s.sigma > 0) ||
        !(s.alpha > 0 && s.alpha < 2) || s.max_iter < 1)
      return AdmmStatus::invalid_input;
    // full symmetric P from the upper triangle
    SpMat pu = qp.p.triangularView<Eigen::Upper>();
    SpMat pl = pu.transpose();
    p = pu + pl;
    for (int k = 0; k < n; ++k)  // diagonal counted twice
      for (SpMat::InnerIterator it(p, k); it; ++it)
        if (it.row() == it.col()) it.valueRef() *= 0.5;
    a = qp.a;
    a.makeCompressed();
    q = qp.q;
    l = qp.l.cwiseMax(-kAdmmInfinity);
    u = qp.u.cwiseMin(kAdmmInfinity);
    scale();
    classify_rows();
    rho = set.rho;
    rho_vec.resize(m);
    rho_inv.resize(m);
    set_rho_vec();
    build_kkt();
    ldlt.analyzePattern(kkt);
    ldlt.factorize(kkt);
    if (ldlt.info() != Eigen::Success) return AdmmStatus::invalid_input;
    x.setZero(n);
    z.setZero(m);
    y.setZero(m);
    xt.setZero(n);
    zt.setZero(m);
    rhs.setZero(n + m);
    ready = true;
    return AdmmStatus::solved;
  }

  void scale() {
    dsc.setOnes(n);
    esc.setOnes(m);
    csc = 1.0;
    Eigen::VectorXd dd(n), ee(m);
    for (int it = 0; it < set.scaling_iters; ++it) {
      dd.setZero();
      ee.setZero();
      for (int k = 0; k < n; ++k) {
        for (SpMat::InnerIterator i(p, k); i; ++i) dd(k) = std::max(dd(k), std::abs(i.value()));
        for (SpMat::InnerIterator i(a, k); i; ++i) {
          dd(k) = std::max(dd(k), std::abs(i.value()));
          ee(i.row()) = std::max(ee(i.row()), std::abs(i.value()));
        }
      }
      for (int k = 0; k < n; ++k) dd(k) = 1.0 / std::sqrt(clip_scale(dd(k)));
      for (int k = 0; k < m; ++k) ee(k) = 1.0 / std::sqrt(clip_scale(ee(k)));
      p = dd.asDiagonal() * p * dd.asDiagonal();
      a = ee.asDiagonal() * a * dd.asDiagonal();
      q = dd.cwiseProduct(q);
      dsc = dsc.cwiseProduct(dd);
      esc = esc.cwiseProduct(ee);
      // cost scaling
      double mean_col = 0.0;
      for (int k = 0; k < n; ++k) {
        double c = 0.0;
        for (SpMat::InnerIterator i(p, k); i; ++i) c = std::max(c, std::abs(i.value()));
        mean_col += c;
      }
      mean_col = n ? mean_col / n : 0.0;
      const double gamma = 1.0 / clip_scale(std::max(mean_col, inf_norm(q)));
      p *= gamma;
      q *= gamma;
      csc *= gamma;
    }
    for (int i = 0; i < m; ++i) {
      if (!is_inf_lower(l(i))) l(i) *= esc(i);
      if (!is_inf_upper(u(i))) u(i) *= esc(i);
    }
  }

  void build_kkt() {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(p.nonZeros() + a.nonZeros() + n + m);
    for (int k = 0; k < n; ++k) {
      bool diag = false;
      for (SpMat::InnerIterator i(p, k); i; ++i) {
        if (i.row() < k) t.emplace_back(i.row(), k, i.value());
        if (i.row() == k) {
          t.emplace_back(k, k, i.value() + set.sigma);
          diag = true;
        }
      }
      if (!diag) t.emplace_back(k, k, set.sigma);
      for (SpMat::InnerIterator i(a, k); i; ++i) t.emplace_back(k, n + i.row(), i.value());
    }
    for (int r = 0; r < m; ++r) t.emplace_back(n + r, n + r, -rho_inv(r));
    kkt.resize(n + m, n + m);
    kkt.setFromTriplets(t.begin(), t.end());
    kkt.makeCompressed();
    rho_diag_index.assign(m, -1);
    for (int r = 0; r < m; ++r) {
      const int col = n + r;
      for (Eigen::Index idx = kkt.outerIndexPtr()[col]; idx < kkt.outerIndexPtr()[col + 1]; ++idx)
        if (kkt.innerIndexPtr()[idx] == col) rho_diag_index[r] = idx;
    }
  }

  void refactor_rho() {
    set_rho_vec();
    for (int r = 0; r < m; ++r) kkt.valuePtr()[rho_diag_index[r]] = -rho_inv(r);
    ldlt.factorize(kkt);
  }

  double project(int i, double v) const { return std::min(std::max(v, l(i)), u(i)); }

  struct Res {
    double prim, dual, eps_prim, eps_dual;
    double prim_s, dual_s, nprim_s, ndual_s;  // scaled, for adaptive rho
  };
  Res residuals() {
    ax.noalias() = a * x;
    px.noalias() = p * x;
    aty.noalias() = a.transpose() * y;
    Res r{};
    double nax = 0, nz = 0, rp = 0;
    for (int i = 0; i < m; ++i) {
      rp = std::max(rp, std::abs((ax(i) - z(i)) / esc(i)));
      nax = std::max(nax, std::abs(ax(i) / esc(i)));
      nz = std::max(nz, std::abs(z(i) / esc(i)));
    }
    double rd = 0, npx = 0, naty = 0, nq = 0;
    for (int i = 0; i < n; ++i) {
      const double di = 1.0 / (dsc(i) * csc);
      rd = std::max(rd, std::abs((px(i) + q(i) + aty(i)) * di));
      npx = std::max(npx, std::abs(px(i) * di));
      naty = std::max(naty, std::abs(aty(i) * di));
      nq = std::max(nq, std::abs(q(i) * di));
    }
    r.prim = rp;
    r.dual = rd;
    r.eps_prim = set.eps_abs + set.eps_rel * std::max(nax, nz);
    r.eps_dual = set.eps_abs + set.eps_rel * std::max({npx, naty, nq});
    // scaled quantities
    r.prim_s = m ? (ax - z).cwiseAbs().maxCoeff() : 0.0;
    r.nprim_s = std::max(inf_norm(ax), inf_norm(z));
    r.dual_s = (px + q + aty).cwiseAbs().maxCoeff();
    r.ndual_s = std::max({inf_norm(px), inf_norm(aty), inf_norm(q)});
    return r;
  }

  bool primal_infeasible() {
    // δy projected on the polar of the recession cone of [l, u]
    double ndy = 0.0;
    for (int i = 0; i < m; ++i) {
      double v = dy(i);
      const bool lo_inf = is_inf_lower(l(i)), up_inf = is_inf_upper(u(i));
      if (lo_inf && up_inf) v = 0.0;
      else if (up_inf) v = std::min(v, 0.0);
      else if (lo_inf) v = std::max(v, 0.0);
      dy(i) = v;
      ndy = std::max(ndy, std::abs(v * esc(i)));
    }
    if (ndy < kDivTol) return false;
    double support = 0.0;
    for (int i = 0; i < m; ++i) {
      if (dy(i) > 0) support += u(i) * dy(i);
      else if (dy(i) < 0) support += l(i) * dy(i);
    }
    if (!(support < -set.eps_prim_inf * ndy)) return false;
    aty.noalias() = a.transpose() * dy;
    double na = 0.0;
    for (int i = 0; i < n; ++i) na = std::max(na, std::abs(aty(i) / dsc(i)));
    return na <= set.eps_prim_inf * ndy;
  }

  bool dual_infeasible() {
    double ndx = 0.0;
    for (int i = 0; i < n; ++i) ndx = std::max(ndx, std::abs(dx(i) * dsc(i)));
    if (ndx < kDivTol) return false;
    const double eps = set.eps_dual_inf * ndx;
    if (!(q.dot(dx) < -csc * eps)) return false;
    Eigen::VectorXd pdx = p * dx;
    for (int i = 0; i < n; ++i)
      if (std::abs(pdx(i) / dsc(i)) > csc * eps) return false;
    Eigen::VectorXd adx = a * dx;
    for (int i = 0; i < m; ++i) {
      const double v = adx(i) / esc(i);
      if (!is_inf_upper(u(i)) && v > eps) return false;
      if (!is_inf_lower(l(i)) && v < -eps) return false;
    }
    return true;
  }

  void unscale_into(AdmmResult& out) {
    out.x = dsc.cwiseProduct(x);
    out.y = esc.cwiseProduct(y) / csc;
  }

  double objective() const {
    const Eigen::VectorXd xs = x;
    return (0.5 * xs.dot(p * xs) + q.dot(xs)) / csc;
  }

  bool polish(AdmmResult& out, const Res& admm_res) {
    // active-set guess (scaled)
    std::vector<int> rows;
    std::vector<double> bnd;
    std::vector<int> kind;  // -1 lower, +1 upper
    for (int i = 0; i < m; ++i) {
      if (is_eq[i]) {
        rows.push_back(i), bnd.push_back(l(i)), kind.push_back(0);
      } else if (!is_inf_lower(l(i)) && z(i) - l(i) < -y(i)) {
        rows.push_back(i), bnd.push_back(l(i)), kind.push_back(-1);
      } else if (!is_inf_upper(u(i)) && u(i) - z(i) < y(i)) {
        rows.push_back(i), bnd.push_back(u(i)), kind.push_back(1);
      }
    }
    const int na = static_cast<int>(rows.size());
    const double delta = set.polish_delta;
    auto assemble = [&](double dlt) {
      std::vector<Eigen::Triplet<double>> t;
      for (int k = 0; k < n; ++k) {
        for (SpMat::InnerIterator i(p, k); i; ++i)
          if (i.row() <= k) t.emplace_back(i.row(), k, i.value());
        t.emplace_back(k, k, dlt);
      }
      for (int r = 0; r < na; ++r) {
        for (int k = 0; k < n; ++k) (void)k;
        t.emplace_back(n + r, n + r, -dlt);
      }
      SpMat at = a.transpose();  // column i of at = row i of a
      for (int r = 0; r < na; ++r)
        for (SpMat::InnerIterator i(at, rows[r]); i; ++i) t.emplace_back(i.row(), n + r, i.value());
      SpMat k(n + na, n + na);
      k.setFromTriplets(t.begin(), t.end());
      return k;
    };
    SpMat kd = assemble(delta);
    SpMat k0 = assemble(0.0);
    SpMat k0full = SpMat(k0.selfadjointView<Eigen::Upper>());
    Eigen::SimplicialLDLT<SpMat, Eigen::Upper> f(kd);
    if (f.info() != Eigen::Success) return false;
    Eigen::VectorXd b(n + na);
    b.head(n) = -q;
    for (int r = 0; r < na; ++r) b(n + r) = bnd[r];
    Eigen::VectorXd s = f.solve(b);
    for (int it = 0; it < set.polish_refine_iter; ++it) s += f.solve(b - k0full * s);
    // candidate
    const Eigen::VectorXd x_save = x, z_save = z, y_save = y;
    x = s.head(n);
    y.setZero();
    for (int r = 0; r < na; ++r) {
      double v = s(n + r);
      if (kind[r] < 0) v = std::min(v, 0.0);
      if (kind[r] > 0) v = std::max(v, 0.0);
      y(rows[r]) = v;
    }
    Eigen::VectorXd axp = a * x;
    for (int i = 0; i < m; ++i) z(i) = project(i, axp(i));
    const Res pr = residuals();
    const bool ok = pr.prim <= std::max(admm_res.prim, admm_res.eps_prim) &&
                    pr.dual <= std::max(admm_res.dual, admm_res.eps_dual);
    if (!ok) {
      x = x_save, z = z_save, y = y_save;
      return false;
    }
    out.prim_res = pr.prim;
    out.dual_res = pr.dual;
    return true;
  }

  AdmmStatus solve(AdmmResult& out) {
    out.polished = false;
    out.rho_updates = 0;
    if (!ready) return out.status = AdmmStatus::invalid_input;
    const double alpha = set.alpha, sigma = set.sigma;
    Res res{};
    AdmmStatus st = AdmmStatus::max_iterations;
    int iter = 0;
    for (iter = 1; iter <= set.max_iter; ++iter) {
      x_prev = x;
      y_prev = y;
      rhs.head(n) = sigma * x - q;
      for (int i = 0; i < m; ++i) rhs(n + i) = z(i) - rho_inv(i) * y(i);
      sol = ldlt.solve(rhs);
      xt = sol.head(n);
      for (int i = 0; i < m; ++i) zt(i) = z(i) + rho_inv(i) * (sol(n + i) - y(i));
      x = alpha * xt + (1.0 - alpha) * x_prev;
      for (int i = 0; i < m; ++i) {
        const double zr = alpha * zt(i) + (1.0 - alpha) * z(i);
        const double zn = project(i, zr + rho_inv(i) * y(i));
        y(i) += rho_vec(i) * (zr - zn);
        z(i) = zn;
      }
      const bool check = (iter % std::max(1, set.check_termination) == 0) || iter == set.max_iter;
      const bool adapt = set.adaptive_rho && iter % std::max(1, set.adaptive_rho_interval) == 0;
      if (!check && !adapt) continue;
      res = residuals();
      if (check) {
        if (res.prim <= res.eps_prim && res.dual <= res.eps_dual) {
          st = AdmmStatus::solved;
          break;
        }
        dy = y - y_prev;
        if (primal_infeasible()) {
          st = AdmmStatus::primal_infeasible;
          break;
        }
        dx = x - x_prev;
        if (dual_infeasible()) {
          st = AdmmStatus::dual_infeasible;
          break;
        }
      }
      if (adapt) {
        const double num = res.prim_s / std::max(res.nprim_s, kDivTol);
        const double den = res.dual_s / std::max(res.ndual_s, kDivTol);
        double rn = rho * std::sqrt(num / std::max(den, kDivTol));
        rn = std::min(std::max(rn, kRhoMin), kRhoMax);
        if (rn > rho * set.adaptive_rho_tolerance || rn < rho / set.adaptive_rho_tolerance) {
          rho = rn;
          refactor_rho();
          ++out.rho_updates;
        }
      }
    }
    out.iterations = std::min(iter, set.max_iter);
    out.status = st;
    if (st == AdmmStatus::primal_infeasible) {
      out.x = dsc.cwiseProduct(x);
      out.y = esc.cwiseProduct(dy);
      out.objective = std::numeric_limits<double>::infinity();
      return st;
    }
    if (st == AdmmStatus::dual_infeasible) {
      out.x = dsc.cwiseProduct(dx);
      out.y = esc.cwiseProduct(y) / csc;
      out.objective = -std::numeric_limits<double>::infinity();
      return st;
    }
    out.prim_res = res.prim;
    out.dual_res = res.dual;
    if (st == AdmmStatus::solved && set.polish) out.polished = polish(out, res);
    unscale_into(out);
    out.objective = objective();
    return st;
  }
};

AdmmQpSolver::AdmmQpSolver() : impl_(std::make_unique<Impl>()) {}
AdmmQpSolver::~AdmmQpSolver() = default;
AdmmQpSolver::AdmmQpSolver(AdmmQpSolver&&) noexcept = default;
AdmmQpSolver& AdmmQpSolver::operator=(AdmmQpSolver&&) noexcept = default;

AdmmStatus AdmmQpSolver::setup(const SparseQp& qp, const AdmmSettings& settings) {
  return impl_->setup(qp, settings);
}
AdmmStatus AdmmQpSolver::solve(AdmmResult& out) { return impl_->solve(out); }

void AdmmQpSolver::warm_start(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  Impl& s = *impl_;
  if (!s.ready || x.size() != s.n || y.size() != s.m) return;
  s.x = x.cwiseQuotient(s.dsc);
  s.y = s.csc * y.cwiseQuotient(s.esc);
  Eigen::VectorXd ax = s.a * s.x;
  for (int i = 0; i < s.m; ++i) s.z(i) = s.project(i, ax(i));
}

AdmmStatus AdmmQpSolver::update_q(const Eigen::VectorXd& q) {
  Impl& s = *impl_;
  if (!s.ready || q.size() != s.n || !q.allFinite()) return AdmmStatus::invalid_input;
  s.q = s.csc * s.dsc.cwiseProduct(q);
  return AdmmStatus::solved;
}

AdmmStatus AdmmQpSolver::update_bounds(const Eigen::VectorXd& l, const Eigen::VectorXd& u) {
  Impl& s = *impl_;
  if (!s.ready || l.size() != s.m || u.size() != s.m) return AdmmStatus::invalid_input;
  for (int i = 0; i < s.m; ++i)
    if (std::isnan(l(i)) || std::isnan(u(i)) || l(i) > u(i)) return AdmmStatus::invalid_input;
  for (int i = 0; i < s.m; ++i) {
    s.l(i) = l(i) <= -kAdmmInfinity ? -kAdmmInfinity : l(i) * s.esc(i);
    s.u(i) = u(i) >= kAdmmInfinity ? kAdmmInfinity : u(i) * s.esc(i);
  }
  std::vector<char> old = s.is_eq;
  s.classify_rows();
  if (old != s.is_eq) s.refactor_rho();
  return AdmmStatus::solved;
}

}  // namespace recede::mpc
