// Goldfarb–Idnani dual active-set solver for the condensed per-joint jerk QP.
//
// Non-dimensionalisation (exact change of variables): with S = diag(1, h, h²) the hat state
// x̂ = S x = (q, h q̇, h² q̈) and the hat input û = h³ u follow h-independent dynamics
//   x̂_{k+1} = Φ̂ x̂_k + b̂0 û_k + b̂1 û_{k+1},  Φ̂ = [[1,1,½],[0,1,1],[0,0,1]], b̂0 = [⅛,⅓,½], b̂1 =
//   [1/24,⅙,½].
// Hence the condensing matrix T̂ (x̂_k = free response + T̂_k û) and the nine Gram matrices
// M̂_cc' = Σ_k T̂_kcᵀ T̂_kc' depend only on N, and the Hessian for any h and weights is the cheap sum
// Ĥ = 2 Σ_cc' Q_cc' h^-(c+c') M̂_cc' + 2 R h^-6 I. A Jacobi scaling s = diag(√Ĥ_ii) û then gives a
// unit-diagonal Hessian for the active-set method.

#include "recede/mpc/jerk_qp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "recede/mpc/foh.hpp"

namespace recede::mpc {

namespace {

constexpr double kPhiHat[3][3] = {{1.0, 1.0, 0.5}, {0.0, 1.0, 1.0}, {0.0, 0.0, 1.0}};
constexpr double kB0Hat[3] = {1.0 / 8.0, 1.0 / 3.0, 0.5};
constexpr double kB1Hat[3] = {1.0 / 24.0, 1.0 / 6.0, 0.5};
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDependentTol = 1e-10;  // |d2| / |d| below this: normal in span of active set
constexpr double kNegMultTol = 1e-12;

bool all_finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

// Cholesky in place (lower triangle of a), returns false if not PD.
bool cholesky_in_place(Eigen::Ref<Eigen::MatrixXd> a) {
  const Eigen::Index n = a.rows();
  double max_diag = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) max_diag = std::max(max_diag, std::abs(a(i, i)));
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = a(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= a(j, k) * a(j, k);
    if (!(d > 1e-14 * max_diag)) return false;
    d = std::sqrt(d);
    a(j, j) = d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = a(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s -= a(i, k) * a(j, k);
      a(i, j) = s / d;
    }
  }
  return true;
}

struct Active {
  int block = 0;
  int local = 0;
  double sign = 1.0;  // constraint in the form sign * value >= b
  double b = 0.0;
  bool eq = false;
};

struct WarmEntry {
  int block = 0;
  int local = 0;
  double sign = 1.0;
};

// Factorisation cached by (h, N, u0_fixed, weights).
struct Factor {
  bool valid = false;
  double h = 0.0;
  int horizon = 0;
  bool fixed = false;
  double qw[9] = {};
  double rw = 0.0;
  long stamp = -1;
  Eigen::VectorXd e;         // Jacobi scaling: û = e .* s  (nz)
  Eigen::MatrixXd j0;        // L^-T of the scaled Hessian (nz x nz, upper triangular)
  Eigen::MatrixXd row_norm;  // |row| in s-space of state row 3(k-1)+c, per block (3Nmax x nb)
  // GI state after adding the terminal equalities (depends only on the Hessian and T̂_N):
  Eigen::MatrixXd j_eq;                 // J after the equality rotations (nz x nz)
  Eigen::MatrixXd r_eq;                 // R of the equalities (3nb x 3nb)
  std::vector<int> eq_block, eq_local;  // equality rows in insertion order
  int n_eq = 0;
};

struct BlockData {  // one joint, hat units
  double x0[3] = {};
  double goal[3] = {};
  double lo[3] = {};
  double hi[3] = {};
  double ulim = 0.0;
  double u0 = 0.0;
};

}  // namespace

const char* to_string(JerkQpStatus s) noexcept {
  switch (s) {
    case JerkQpStatus::solved:
      return "solved";
    case JerkQpStatus::infeasible:
      return "infeasible";
    case JerkQpStatus::max_iterations:
      return "max_iterations";
    case JerkQpStatus::invalid_input:
      return "invalid_input";
  }
  return "?";
}

void JerkQpSolution::resize(int n_joints, int horizon) {
  u.resize(n_joints, horizon + 1);
  x.resize(3 * n_joints, horizon + 1);
}

struct JerkQpSolver::Impl {
  JerkQpOptions opt;
  int n = 0;
  int n_max_h = 0;
  bool coupled_ok = false;
  bool is_setup = false;
  long stamp = 0;

  // Structure (depends on N only).
  int s_horizon = -1;
  Eigen::MatrixXd that;  // 3Nmax x (Nmax+1), row 3(k-1)+c = d x̂_kc / d û
  Eigen::MatrixXd m_hat[9];

  std::vector<Factor> factors;  // n slots (decoupled)
  Factor coupled;
  std::vector<int> joint_slot;

  std::vector<BlockData> blk;
  Eigen::MatrixXd qj;  // 9 x n per-joint Q blocks (row-major 3x3)
  Eigen::VectorXd rj;  // n
  const Eigen::MatrixXd* q_full = nullptr;
  const Eigen::MatrixXd* r_full = nullptr;
  // Full-shape copies for coupled problems given block-shaped Q or vector R (sized at setup).
  Eigen::MatrixXd q_expanded, r_expanded;
  bool is_coupled = false;

  // Current GI problem.
  int nb = 1, nv = 0, nz = 0, off = 0, horizon = 0, m_loc = 0;
  std::vector<int> gi_joint;  // block -> joint
  const Factor* gi_f = nullptr;
  int q = 0;  // active count
  Eigen::MatrixXd jm, rm;
  Eigen::VectorXd z, g, d, zstep, r, np, mult, w, tmp;
  std::vector<Active> act;
  std::vector<char> is_active;
  Eigen::MatrixXd xh;  // 3n x (Nmax+1), row 3j+c
  int iterations = 0;
  int iter_budget = 0;
  double npz = 0.0;  // n_pᵀ z of the last compute_d

  std::vector<std::vector<WarmEntry>> warm;
  std::vector<int> warm_count;
  int warm_horizon = -1;
  bool warm_fixed = false;
  bool warm_coupled = false;

  // Result helpers.
  Eigen::MatrixXd uhat;  // n x (Nmax+1)
  Eigen::MatrixXd lam;   // 3n x Nmax
  Eigen::MatrixXd mu_x;  // 3n x (Nmax+1)
  Eigen::MatrixXd mu_u;  // n x (Nmax+1)
  Eigen::VectorXd v3n, w3n;
  Eigen::MatrixXd evec;  // 3Nmax x n: Q̂ (F̂_k − ĝ) stacked per joint, row 3(k-1)+c

  void setup(int n_joints, int max_h, bool allow_coupled) {
    n = n_joints;
    n_max_h = max_h;
    coupled_ok = allow_coupled;
    const int nvmax = max_h + 1;
    const int nzmax = (allow_coupled ? n : 1) * nvmax;
    that.setZero(3 * max_h, nvmax);
    for (auto& m : m_hat) m.setZero(nvmax, nvmax);
    factors.assign(n, Factor{});
    auto size_factor = [&](Factor& f, int nzz, int nbb) {
      f.e.setZero(nzz);
      f.j0.setZero(nzz, nzz);
      f.j_eq.setZero(nzz, nzz);
      f.r_eq.setZero(3 * nbb, 3 * nbb);
      f.eq_block.assign(3 * nbb, 0);
      f.eq_local.assign(3 * nbb, 0);
      f.row_norm.setZero(3 * max_h, nbb);
    };
    for (auto& f : factors) size_factor(f, nvmax, 1);
    coupled = Factor{};
    if (allow_coupled) size_factor(coupled, nzmax, n);
    q_expanded.setZero(allow_coupled ? 3 * n : 0, allow_coupled ? 3 * n : 0);
    r_expanded.setZero(allow_coupled ? n : 0, allow_coupled ? n : 0);
    joint_slot.assign(n, 0);
    blk.assign(n, BlockData{});
    qj.setZero(9, n);
    rj.setZero(n);
    gi_joint.assign(n, 0);
    jm.setZero(nzmax, nzmax);
    rm.setZero(nzmax, nzmax);
    z.setZero(nzmax);
    g.setZero(nzmax);
    d.setZero(nzmax);
    zstep.setZero(nzmax);
    r.setZero(nzmax);
    np.setZero(nvmax);
    mult.setZero(nzmax);
    w.setZero(nzmax);
    tmp.setZero(nzmax);
    act.assign(nzmax, Active{});
    const int m_loc_max = 3 + 3 * (max_h - 1) + nvmax;
    is_active.assign(static_cast<size_t>(n) * m_loc_max, 0);
    xh.setZero(3 * n, nvmax);
    warm.assign(n, std::vector<WarmEntry>(nzmax));
    warm_count.assign(n, 0);
    warm_horizon = -1;
    uhat.setZero(n, nvmax);
    lam.setZero(3 * n, max_h);
    mu_x.setZero(3 * n, nvmax);
    mu_u.setZero(n, nvmax);
    v3n.setZero(3 * n);
    evec.setZero(3 * max_h, n);
    w3n.setZero(3 * n);
    s_horizon = -1;
    is_setup = true;
    build_structure(max_h);
  }

  void build_structure(int nh) {
    const int nc = nh + 1;
    that.setZero();
    // T̂_1 = b̂0 e0ᵀ + b̂1 e1ᵀ ; T̂_{k+1} = Φ̂ T̂_k + b̂0 e_kᵀ + b̂1 e_{k+1}ᵀ
    for (int k = 1; k <= nh; ++k) {
      const int row = 3 * (k - 1);
      if (k > 1) {
        const int prev = row - 3;
        for (int a = 0; a < k; ++a) {
          for (int c = 0; c < 3; ++c) {
            double s = 0.0;
            for (int c2 = 0; c2 < 3; ++c2) s += kPhiHat[c][c2] * that(prev + c2, a);
            that(row + c, a) = s;
          }
        }
      }
      for (int c = 0; c < 3; ++c) {
        that(row + c, k - 1) += kB0Hat[c];
        that(row + c, k) += kB1Hat[c];
      }
    }
    for (int c = 0; c < 3; ++c) {
      for (int c2 = c; c2 < 3; ++c2) {
        Eigen::MatrixXd& m = m_hat[3 * c + c2];
        for (int a = 0; a < nc; ++a) {
          for (int b = 0; b < nc; ++b) {
            double s = 0.0;
            for (int k = std::max({1, a, b}); k <= nh; ++k) {
              s += that(3 * (k - 1) + c, a) * that(3 * (k - 1) + c2, b);
            }
            m(a, b) = s;
          }
        }
        if (c2 != c) {
          Eigen::MatrixXd& mt = m_hat[3 * c2 + c];
          for (int a = 0; a < nc; ++a)
            for (int b = 0; b < nc; ++b) mt(a, b) = m(b, a);
        }
      }
    }
    s_horizon = nh;
  }

  // ---- factorisation ------------------------------------------------------------------------
  // Fills f for the current (h, horizon, off) from per-block weights; returns false if not PD.
  bool factorise(Factor& f, double h, int nblocks) {
    const int nzz = nblocks * nv;
    Eigen::Ref<Eigen::MatrixXd> hs = f.j0.topLeftCorner(nzz, nzz);
    double hp[5];
    hp[0] = 1.0;
    for (int i = 1; i < 5; ++i) hp[i] = hp[i - 1] / h;
    const double h6 = 1.0 / (h * h * h * h * h * h);
    for (int bj = 0; bj < nblocks; ++bj) {
      for (int bl = 0; bl < nblocks; ++bl) {
        double qq[9];
        double rr;
        if (nblocks == 1) {
          for (int i = 0; i < 9; ++i) qq[i] = f.qw[i];
          rr = f.rw;
        } else {
          for (int c = 0; c < 3; ++c)
            for (int c2 = 0; c2 < 3; ++c2) qq[3 * c + c2] = (*q_full)(c * n + bj, c2 * n + bl);
          rr = (*r_full)(bj, bl);
        }
        for (int c = 0; c < 9; ++c) qq[c] *= 2.0 * hp[c / 3 + c % 3];
        auto blk_h = hs.block(bj * nv, bl * nv, nv, nv);
        blk_h.setZero();
        for (int c = 0; c < 9; ++c)
          if (qq[c] != 0.0) blk_h += qq[c] * m_hat[c].block(off, off, nv, nv);
        blk_h.diagonal().array() += 2.0 * rr * h6;
      }
    }
    for (int i = 0; i < nzz; ++i) {
      const double dii = hs(i, i);
      if (!(dii > 0.0) || !std::isfinite(dii)) return false;
      f.e(i) = 1.0 / std::sqrt(dii);
    }
    for (int b = 0; b < nzz; ++b) hs.col(b).array() *= f.e.head(nzz).array() * f.e(b);
    {
      Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(hs);  // in place: lower triangle holds L
      if (llt.info() != Eigen::Success) return false;
      double dmin = kInf, dmax = 0.0;
      for (int i = 0; i < nzz; ++i) {
        dmin = std::min(dmin, hs(i, i));
        dmax = std::max(dmax, hs(i, i));
      }
      if (!(dmin > 1e-7 * dmax)) return false;  // cond(H_s) > ~1e14: treat as not PD
    }
    // J0 = L^-T: solve L X = I in the scratch jm, store Xᵀ (upper triangular).
    auto x = jm.topLeftCorner(nzz, nzz);
    x.setIdentity();
    hs.triangularView<Eigen::Lower>().solveInPlace(x);
    hs = x.transpose();
    // Row norms of the state rows in s-space.
    for (int bj = 0; bj < nblocks; ++bj) {
      for (int rr = 0; rr < 3 * horizon; ++rr) {
        double s = 0.0;
        for (int a = 0; a < nv; ++a) {
          const double v = that(rr, off + a) * f.e(bj * nv + a);
          s += v * v;
        }
        f.row_norm(rr, bj) = std::sqrt(s);
      }
    }
    // Terminal equalities: their rotations of J depend only on this factor, so do them once.
    gi_f = &f;
    nb = nblocks;
    nz = nzz;
    q = 0;
    jm.topLeftCorner(nz, nz) = f.j0.topLeftCorner(nz, nz);
    f.n_eq = 0;
    for (int b = 0; b < nblocks; ++b) {
      for (int c = 0; c < 3; ++c) {
        compute_d(b, c, 1.0);
        double d2, dall;
        d_norms(d2, dall);
        if (d2 <= kDependentTol * kDependentTol * dall) continue;  // checked on the residual
        add_to_active(Active{b, c, 1.0, 0.0, true});
        f.eq_block[f.n_eq] = b;
        f.eq_local[f.n_eq] = c;
        ++f.n_eq;
      }
    }
    f.j_eq.topLeftCorner(nz, nz) = jm.topLeftCorner(nz, nz);
    f.r_eq.topLeftCorner(f.n_eq, f.n_eq) = rm.topLeftCorner(f.n_eq, f.n_eq);
    f.valid = true;
    return true;
  }

  // ---- constraint oracle --------------------------------------------------------------------
  const double* e_of(int b) const { return gi_f->e.data() + b * nv; }

  void propagate_block(int b) {
    const int j = gi_joint[b];
    const BlockData& bd = blk[j];
    const double* e = e_of(b);
    const double* zb = z.data() + b * nv;
    double x[3] = {bd.x0[0], bd.x0[1], bd.x0[2]};
    for (int c = 0; c < 3; ++c) xh(3 * j + c, 0) = x[c];
    double uprev = off ? bd.u0 : e[0] * zb[0];
    uhat(j, 0) = uprev;
    for (int k = 0; k < horizon; ++k) {
      const double unext = e[k + 1 - off] * zb[k + 1 - off];
      double y[3];
      for (int c = 0; c < 3; ++c) {
        y[c] = kPhiHat[c][0] * x[0] + kPhiHat[c][1] * x[1] + kPhiHat[c][2] * x[2] +
               kB0Hat[c] * uprev + kB1Hat[c] * unext;
      }
      for (int c = 0; c < 3; ++c) {
        x[c] = y[c];
        xh(3 * j + c, k + 1) = y[c];
      }
      uhat(j, k + 1) = unext;
      uprev = unext;
    }
  }
  void propagate_all() {
    for (int b = 0; b < nb; ++b) propagate_block(b);
  }

  // value, bounds and tolerance of local constraint l of block b
  void constraint(int b, int l, double& v, double& lo, double& hi) const {
    const int j = gi_joint[b];
    const BlockData& bd = blk[j];
    if (l < 3) {
      v = xh(3 * j + l, horizon);
      lo = hi = bd.goal[l];
    } else if (l < 3 * horizon) {
      const int k = (l - 3) / 3 + 1;
      const int c = (l - 3) % 3;
      v = xh(3 * j + c, k);
      lo = bd.lo[c];
      hi = bd.hi[c];
    } else {
      const int i = l - 3 * horizon;
      const double e = e_of(b)[i];
      v = z(b * nv + i);
      lo = -bd.ulim / e;
      hi = bd.ulim / e;
    }
  }
  double row_norm(int b, int l) const {
    if (l < 3) return gi_f->row_norm(3 * (horizon - 1) + l, b);
    if (l < 3 * horizon) return gi_f->row_norm(l - 3, b);
    return 1.0;
  }
  // d = Jᵀ n_p for n_p = sign * row(b, l) (support on block b only)
  void compute_d(int b, int l, double sign) {
    auto jj = jm.topLeftCorner(nz, nz);
    if (l >= 3 * horizon) {
      const int i = l - 3 * horizon;
      d.head(nz) = sign * jj.row(b * nv + i).transpose();
      npz = sign * z(b * nv + i);
      return;
    }
    const int rrow = l < 3 ? 3 * (horizon - 1) + l : l - 3;
    const double* e = e_of(b);
    for (int a = 0; a < nv; ++a) np(a) = sign * that(rrow, off + a) * e[a];
    d.head(nz).noalias() = jj.middleRows(b * nv, nv).transpose() * np.head(nv);
    npz = np.head(nv).dot(z.segment(b * nv, nv));
  }
  // Right-hand side in z-form (n_pᵀ z ≥ b_z) of a constraint whose value is v: the value is
  // affine in z (free response offset), b_z = b − (sign·v − n_pᵀz). Call right after compute_d.
  double rhs_in_z(double b, double sign, double v) const { return b - (sign * v - npz); }

  // ---- GI linear algebra --------------------------------------------------------------------
  // z and multipliers of the equality-constrained minimiser on the working set.
  void compute_direct() {
    auto jj = jm.topLeftCorner(nz, nz);
    // w1 = R^-T b
    for (int i = 0; i < q; ++i) {
      double s = act[i].b;
      for (int m = 0; m < i; ++m) s -= rm(m, i) * w(m);
      w(i) = s / rm(i, i);
    }
    // tmp = Jᵀ g
    tmp.head(nz).noalias() = jj.transpose() * g.head(nz);
    // z = J1 w1 − J2 (J2ᵀ g)
    for (int i = q; i < nz; ++i) w(i) = -tmp(i);
    z.head(nz).noalias() = jj * w.head(nz);
    // mult = R^-1 (w1 + J1ᵀ g)
    for (int i = q - 1; i >= 0; --i) {
      double s = w(i) + tmp(i);
      for (int m = i + 1; m < q; ++m) s -= rm(i, m) * mult(m);
      mult(i) = s / rm(i, i);
    }
  }

  void add_to_active(const Active& a) {
    // rotate d[q..nz) into d[q]
    for (int j = nz - 1; j > q; --j) {
      const double aa = d(j - 1);
      const double bb = d(j);
      if (bb == 0.0) continue;
      const double rho = std::sqrt(aa * aa + bb * bb);
      const double c = aa / rho;
      const double s = bb / rho;
      d(j - 1) = rho;
      d(j) = 0.0;
      for (int i = 0; i < nz; ++i) {
        const double t1 = jm(i, j - 1);
        const double t2 = jm(i, j);
        jm(i, j - 1) = c * t1 + s * t2;
        jm(i, j) = -s * t1 + c * t2;
      }
    }
    for (int i = 0; i <= q; ++i) rm(i, q) = d(i);
    for (int i = q + 1; i < nz; ++i) rm(i, q) = 0.0;
    act[q] = a;
    is_active[static_cast<size_t>(a.block) * m_loc + a.local] = 1;
    ++q;
  }

  void drop_from_active(int k) {
    const Active gone = act[k];
    is_active[static_cast<size_t>(gone.block) * m_loc + gone.local] = 0;
    for (int c = k; c < q - 1; ++c) {
      for (int i = 0; i <= c + 1; ++i) rm(i, c) = rm(i, c + 1);
      act[c] = act[c + 1];
      mult(c) = mult(c + 1);
    }
    for (int i = 0; i < nz; ++i) rm(i, q - 1) = 0.0;
    for (int i = k; i < q - 1; ++i) {
      const double aa = rm(i, i);
      const double bb = rm(i + 1, i);
      if (bb == 0.0) continue;
      const double rho = std::sqrt(aa * aa + bb * bb);
      const double c = aa / rho;
      const double s = bb / rho;
      rm(i, i) = rho;
      rm(i + 1, i) = 0.0;
      for (int col = i + 1; col < q - 1; ++col) {
        const double t1 = rm(i, col);
        const double t2 = rm(i + 1, col);
        rm(i, col) = c * t1 + s * t2;
        rm(i + 1, col) = -s * t1 + c * t2;
      }
      for (int row = 0; row < nz; ++row) {
        const double t1 = jm(row, i);
        const double t2 = jm(row, i + 1);
        jm(row, i) = c * t1 + s * t2;
        jm(row, i + 1) = -s * t1 + c * t2;
      }
    }
    --q;
  }

  // |d2|² and |d|²
  void d_norms(double& d2, double& dall) const {
    d2 = 0.0;
    dall = 0.0;
    for (int i = 0; i < nz; ++i) {
      const double v = d(i) * d(i);
      dall += v;
      if (i >= q) d2 += v;
    }
  }

  enum class GiOutcome { optimal, infeasible, terminal_unreachable, max_iterations };

  // Adds a constraint with a full step regardless of the sign of the step (equality or warm
  // start). Returns false if its normal is (numerically) dependent on the working set.
  bool add_forced(Active a) {
    double v, lo, hi;
    constraint(a.block, a.local, v, lo, hi);
    compute_d(a.block, a.local, a.sign);
    a.b = rhs_in_z(a.b, a.sign, v);
    double d2, dall;
    d_norms(d2, dall);
    if (d2 <= kDependentTol * kDependentTol * dall) return false;
    add_to_active(a);
    compute_direct();
    propagate_all();
    return true;
  }

  // A violated inequality chosen to enter the working set.
  struct Candidate {
    int block = -1;
    int local = -1;
    double sign = 1.0;
    double rhs = 0.0;
  };

  // Step 1, the equalities (terminal state): J, R after their insertion are cached in the
  // factor; only the right-hand sides depend on x0 / goal / u0: b_z = ĝ − x̂_N(z = 0). Returns
  // false if the terminal state is not met afterwards.
  bool add_equalities() {
    z.head(nz).setZero();
    propagate_all();
    const Factor& f = *gi_f;
    jm.topLeftCorner(nz, nz) = f.j_eq.topLeftCorner(nz, nz);
    rm.topLeftCorner(f.n_eq, f.n_eq) = f.r_eq.topLeftCorner(f.n_eq, f.n_eq);
    for (int i = 0; i < f.n_eq; ++i) {
      const int b = f.eq_block[i], c = f.eq_local[i];
      double v, lo, hi;
      constraint(b, c, v, lo, hi);
      act[i] = Active{b, c, 1.0, lo - v, true};
      is_active[static_cast<size_t>(b) * m_loc + c] = 1;
    }
    q = f.n_eq;
    compute_direct();
    propagate_all();
    for (int b = 0; b < nb; ++b) {
      for (int c = 0; c < 3; ++c) {
        double v, lo, hi;
        constraint(b, c, v, lo, hi);
        const double scale = 1.0 + std::abs(lo) + std::abs(blk[gi_joint[b]].hi[c]);
        if (std::abs(v - lo) > 1e3 * opt.feasibility_tol * scale) return false;
      }
    }
    return true;
  }

  // Step 2, the warm start: the previous active inequalities, then those with negative
  // multipliers dropped.
  void add_warm_start(const std::vector<WarmEntry>& warm_list, int warm_n) {
    for (int i = 0; i < warm_n; ++i) {
      const WarmEntry& we = warm_list[i];
      if (we.block >= nb || is_active[static_cast<size_t>(we.block) * m_loc + we.local]) continue;
      double v, lo, hi;
      constraint(we.block, we.local, v, lo, hi);
      Active a{we.block, we.local, we.sign, we.sign > 0 ? lo : -hi, false};
      add_forced(a);
    }
    while (true) {
      int worst = -1;
      double wv = -kNegMultTol;
      for (int i = 0; i < q; ++i) {
        if (!act[i].eq && mult(i) < wv) {
          wv = mult(i);
          worst = i;
        }
      }
      if (worst < 0) break;
      drop_from_active(worst);
      compute_direct();
      ++iterations;
    }
    propagate_all();
  }

  // The most violated inactive inequality (distance in s-space); block < 0 if none is.
  Candidate most_violated() const {
    Candidate best_c;
    double best = 0.0;
    for (int b = 0; b < nb; ++b) {
      for (int l = 3; l < m_loc; ++l) {
        if (is_active[static_cast<size_t>(b) * m_loc + l]) continue;
        double v, lo, hi;
        constraint(b, l, v, lo, hi);
        const double tol = opt.feasibility_tol * 0.5 * (hi - lo);
        double viol = 0.0, sign = 1.0;
        if (v < lo - tol) {
          viol = lo - v;
        } else if (v > hi + tol) {
          viol = v - hi;
          sign = -1.0;
        } else {
          continue;
        }
        viol /= row_norm(b, l);
        if (viol > best) {
          best = viol;
          best_c = Candidate{b, l, sign, sign > 0 ? lo : -hi};
        }
      }
    }
    return best_c;
  }

  // Step 3's inner loop: partial steps that drop blocking constraints until the candidate can
  // be added (optimal), or the dual is unbounded (infeasible), or the budget is spent.
  GiOutcome add_violated(const Candidate& cand) {
    while (true) {
      if (++iterations > iter_budget) return GiOutcome::max_iterations;
      double v, lo, hi;
      constraint(cand.block, cand.local, v, lo, hi);
      const double sp = cand.sign * v - cand.rhs;  // < 0 while violated
      compute_d(cand.block, cand.local, cand.sign);
      double d2, dall;
      d_norms(d2, dall);
      // r = R^-1 d1
      for (int i = q - 1; i >= 0; --i) {
        double s = d(i);
        for (int m = i + 1; m < q; ++m) s -= rm(i, m) * r(m);
        r(i) = s / rm(i, i);
      }
      double t1 = kInf;
      int kblock = -1;
      for (int i = 0; i < q; ++i) {
        if (act[i].eq || r(i) <= 0.0) continue;
        const double t = mult(i) / r(i);
        if (t < t1) {
          t1 = t;
          kblock = i;
        }
      }
      const bool dependent = d2 <= kDependentTol * kDependentTol * dall;
      const double t2 = dependent ? kInf : std::max(0.0, -sp) / d2;
      const double t = std::min(t1, t2);
      if (t == kInf) return GiOutcome::infeasible;
      if (!dependent) {
        auto jj = jm.topLeftCorner(nz, nz);
        zstep.head(nz).noalias() = jj.rightCols(nz - q) * d.segment(q, nz - q);
        z.head(nz) += t * zstep.head(nz);
      }
      for (int i = 0; i < q; ++i) mult(i) -= t * r(i);
      if (t2 <= t1) {
        Active a{cand.block, cand.local, cand.sign, rhs_in_z(cand.rhs, cand.sign, v), false};
        add_to_active(a);
        compute_direct();
        propagate_all();
        return GiOutcome::optimal;
      }
      drop_from_active(kblock);
      propagate_all();
    }
  }

  // The active inequalities, kept for the next solve's warm start.
  void save_warm_start(std::vector<WarmEntry>& warm_list, int& warm_n) const {
    int cnt = 0;
    for (int i = 0; i < q; ++i) {
      if (act[i].eq) continue;
      warm_list[cnt++] = WarmEntry{act[i].block, act[i].local, act[i].sign};
    }
    warm_n = cnt;
  }

  // Goldfarb-Idnani dual active-set solve of the current problem (blocks nb, factor gi_f).
  GiOutcome run(std::vector<WarmEntry>* warm_list, int* warm_n) {
    nz = nb * nv;
    q = 0;
    std::fill(is_active.begin(), is_active.end(), 0);
    if (!add_equalities()) return GiOutcome::terminal_unreachable;
    if (warm_list != nullptr) add_warm_start(*warm_list, *warm_n);
    // Step 3, the dual active-set iterations.
    while (true) {
      const Candidate cand = most_violated();
      if (cand.block < 0) break;
      const GiOutcome oc = add_violated(cand);
      if (oc != GiOutcome::optimal) return oc;
    }
    compute_direct();
    propagate_all();
    if (warm_list != nullptr) save_warm_start(*warm_list, *warm_n);
    return GiOutcome::optimal;
  }

  // Physical multipliers of the active set of the current GI problem into mu_x / mu_u / nu.
  void export_multipliers(double h) {
    const double h3 = h * h * h;
    for (int i = 0; i < q; ++i) {
      const Active& a = act[i];
      const int j = gi_joint[a.block];
      const double wv = mult(i);
      if (a.local < 3) {
        mu_x(a.local * n + j, horizon) = -wv * std::pow(h, a.local);
      } else if (a.local < 3 * horizon) {
        const int k = (a.local - 3) / 3 + 1;
        const int c = (a.local - 3) % 3;
        mu_x(c * n + j, k) += -wv * a.sign * std::pow(h, c);
      } else {
        const int ii = a.local - 3 * horizon;
        mu_u(j, ii + off) += -wv * a.sign * h3 / e_of(a.block)[ii];
      }
    }
  }

  void apply_q(const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
    if (is_coupled) {
      out.noalias() = (*q_full) * v;
      return;
    }
    for (int j = 0; j < n; ++j) {
      for (int c = 0; c < 3; ++c) {
        double s = 0.0;
        for (int c2 = 0; c2 < 3; ++c2) s += qj(3 * c + c2, j) * v(c2 * n + j);
        out(c * n + j) = s;
      }
    }
  }
  double apply_r(const JerkQpSolution& out, int j, int k) const {
    if (is_coupled) {
      double s = 0.0;
      for (int l = 0; l < n; ++l) s += (*r_full)(j, l) * out.u(l, k);
      return s;
    }
    return rj(j) * out.u(j, k);
  }

  JerkQpStatus fail(JerkQpSolution& out, JerkQpStatus s, const char* why, int joint = -1) {
    out.status = s;
    out.detail = why;
    out.failed_joint = joint;
    return s;
  }

  JerkQpStatus solve(const JerkQpProblem& p, JerkQpSolution& out);
  JerkQpStatus load_hat_data(const JerkQpProblem& p, JerkQpSolution& out);
  void reset_dual_state(const JerkQpProblem& p);
  void free_response(const JerkQpProblem& p, int j);
  void weighted_residuals(double h);
  void gradient_block(int b, int j);
  Factor* decoupled_factor(const JerkQpProblem& p, int j);
  JerkQpStatus solve_decoupled(const JerkQpProblem& p, JerkQpSolution& out, GiOutcome& oc);
  JerkQpStatus solve_coupled(const JerkQpProblem& p, JerkQpSolution& out, GiOutcome& oc);
  JerkQpStatus report_failure(GiOutcome oc, JerkQpSolution& out);
  JerkQpStatus validate(const JerkQpProblem& p, JerkQpSolution& out);
  void finish(const JerkQpProblem& p, JerkQpSolution& out);
};

JerkQpStatus JerkQpSolver::Impl::validate(const JerkQpProblem& p, JerkQpSolution& out) {
  using S = JerkQpStatus;
  if (!is_setup) return fail(out, S::invalid_input, "solver not set up");
  if (p.n_joints != n) return fail(out, S::invalid_input, "n_joints differs from setup");
  if (p.horizon < 3 || p.horizon > n_max_h)
    return fail(out, S::invalid_input, "horizon outside [3, max_horizon]");
  if (!(p.h_s > 0.0) || !std::isfinite(p.h_s)) return fail(out, S::invalid_input, "h_s <= 0");
  const Eigen::Index n3 = 3 * n;
  if (p.x0.size() != n3 || p.x_goal.size() != n3 || p.q_min.size() != n || p.q_max.size() != n ||
      p.qd_max.size() != n || p.qdd_max.size() != n || p.jerk_max.size() != n ||
      (p.u0_fixed && p.u0.size() != n))
    return fail(out, S::invalid_input, "vector size mismatch");
  if (p.x_ref.size() != 0 && (p.x_ref.rows() != n3 || p.x_ref.cols() != p.horizon))
    return fail(out, S::invalid_input, "x_ref must be 3n x N (or empty)");
  if (p.x_ref.size() != 0 && !all_finite(p.x_ref))
    return fail(out, S::invalid_input, "non-finite input");
  if (!p.x0.allFinite() || !p.x_goal.allFinite() || !p.q_min.allFinite() || !p.q_max.allFinite() ||
      !p.qd_max.allFinite() || !p.qdd_max.allFinite() || !p.jerk_max.allFinite() ||
      (p.u0_fixed && !p.u0.allFinite()) || !all_finite(p.q_weight) || !all_finite(p.r_weight))
    return fail(out, S::invalid_input, "non-finite input");
  for (int j = 0; j < n; ++j) {
    if (!(p.q_max(j) > p.q_min(j)) || !(p.qd_max(j) > 0) || !(p.qdd_max(j) > 0) ||
        !(p.jerk_max(j) > 0))
      return fail(out, S::invalid_input, "empty or non-positive limit", j);
  }
  // weights
  const bool q_blocks = p.q_weight.rows() == 3 && p.q_weight.cols() == n3;
  const bool q_full_shape = p.q_weight.rows() == n3 && p.q_weight.cols() == n3;
  const bool r_vec = (p.r_weight.rows() == n && p.r_weight.cols() == 1) ||
                     (p.r_weight.rows() == 1 && p.r_weight.cols() == n);
  const bool r_full_shape = p.r_weight.rows() == n && p.r_weight.cols() == n;
  if (!(q_blocks || q_full_shape) || !(r_vec || r_full_shape))
    return fail(out, S::invalid_input, "weight shape");
  bool decoupled = true;
  if (q_full_shape && !q_blocks) {
    for (int a = 0; a < n3 && decoupled; ++a)
      for (int b = 0; b < n3; ++b)
        if (a % n != b % n && p.q_weight(a, b) != 0.0) {
          decoupled = false;
          break;
        }
  }
  if (r_full_shape && !r_vec) {
    for (int a = 0; a < n && decoupled; ++a)
      for (int b = 0; b < n; ++b)
        if (a != b && p.r_weight(a, b) != 0.0) {
          decoupled = false;
          break;
        }
  }
  is_coupled = !decoupled;
  if (is_coupled && !coupled_ok)
    return fail(out, S::invalid_input, "coupled weights need setup(..., true)");
  for (int j = 0; j < n; ++j) {
    for (int c = 0; c < 3; ++c)
      for (int c2 = 0; c2 < 3; ++c2)
        qj(3 * c + c2, j) =
            q_blocks ? p.q_weight(c, 3 * j + c2) : p.q_weight(c * n + j, c2 * n + j);
    rj(j) = r_vec ? p.r_weight(j) : p.r_weight(j, j);
  }
  if (!is_coupled) {
    for (int j = 0; j < n; ++j) {
      Eigen::Matrix3d qb;
      for (int i = 0; i < 9; ++i) qb(i / 3, i % 3) = qj(i, j);
      if ((qb - qb.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + qb.cwiseAbs().maxCoeff()))
        return fail(out, S::invalid_input, "Q not symmetric", j);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(qb, Eigen::EigenvaluesOnly);
      const bool psd = es.eigenvalues()(0) >= -1e-12 * (1.0 + qb.cwiseAbs().maxCoeff());
      if (!psd) return fail(out, S::invalid_input, "Q not positive semidefinite", j);
      if (!(rj(j) > 0.0)) return fail(out, S::invalid_input, "R not positive definite", j);
    }
  } else {
    // The coupled path indexes Q as 3n x 3n and R as n x n: other shapes are expanded first.
    if (!q_full_shape) {
      q_expanded.setZero();
      for (int j = 0; j < n; ++j)
        for (int c = 0; c < 3; ++c)
          for (int c2 = 0; c2 < 3; ++c2) q_expanded(c * n + j, c2 * n + j) = qj(3 * c + c2, j);
    }
    if (!r_full_shape) {
      r_expanded.setZero();
      for (int j = 0; j < n; ++j) r_expanded(j, j) = rj(j);
    }
    q_full = q_full_shape ? &p.q_weight : &q_expanded;
    r_full = r_full_shape ? &p.r_weight : &r_expanded;
    const Eigen::MatrixXd& qf = *q_full;
    const Eigen::MatrixXd& rf = *r_full;
    if ((qf - qf.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + qf.cwiseAbs().maxCoeff()) ||
        (rf - rf.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + rf.cwiseAbs().maxCoeff()))
      return fail(out, S::invalid_input, "weights not symmetric");
    // R PD (Cholesky in scratch), Q PSD is implied-checked through the Hessian factorisation.
    Eigen::Ref<Eigen::MatrixXd> sc = rm.topLeftCorner(n, n);
    sc = rf;
    if (!cholesky_in_place(sc)) return fail(out, S::invalid_input, "R not positive definite");
    for (int a = 0; a < n3; ++a)
      if (qf(a, a) < 0.0) return fail(out, S::invalid_input, "Q not PSD");
  }
  return S::solved;
}

// The problem's data in hat units into blk (x0, goal, limits, jerk bound, fixed u0).
JerkQpStatus JerkQpSolver::Impl::load_hat_data(const JerkQpProblem& p, JerkQpSolution& out) {
  using S = JerkQpStatus;
  const double h = p.h_s;
  const double sc[3] = {1.0, h, h * h};
  const double h3 = h * h * h;
  for (int j = 0; j < n; ++j) {
    BlockData& bd = blk[j];
    const double lim_lo[3] = {p.q_min(j), -p.qd_max(j), -p.qdd_max(j)};
    const double lim_hi[3] = {p.q_max(j), p.qd_max(j), p.qdd_max(j)};
    for (int c = 0; c < 3; ++c) {
      bd.x0[c] = sc[c] * p.x0(c * n + j);
      bd.goal[c] = sc[c] * p.x_goal(c * n + j);
      bd.lo[c] = sc[c] * lim_lo[c];
      bd.hi[c] = sc[c] * lim_hi[c];
      const double gv = p.x_goal(c * n + j);
      if (gv < lim_lo[c] || gv > lim_hi[c])
        return fail(out, S::infeasible, "goal state outside the limits", j);
    }
    bd.ulim = h3 * p.jerk_max(j);
    bd.u0 = p.u0_fixed ? h3 * p.u0(j) : 0.0;
    if (p.u0_fixed && std::abs(p.u0(j)) > p.jerk_max(j))
      return fail(out, S::infeasible, "fixed u0 outside the jerk limit", j);
  }
  return S::solved;
}

// Multipliers and iteration count cleared; the warm start kept only for the same structure.
void JerkQpSolver::Impl::reset_dual_state(const JerkQpProblem& p) {
  mu_x.setZero();
  mu_u.setZero();
  iterations = 0;
  iter_budget = opt.max_iterations;
  const bool warm_ok = opt.warm_start && warm_horizon == horizon && warm_fixed == p.u0_fixed &&
                       warm_coupled == is_coupled;
  if (!warm_ok) std::fill(warm_count.begin(), warm_count.end(), 0);
  warm_horizon = horizon;
  warm_fixed = p.u0_fixed;
  warm_coupled = is_coupled;
}

// Joint j's free response in hat units into xh (z = 0), minus the knot's reference.
void JerkQpSolver::Impl::free_response(const JerkQpProblem& p, int j) {
  const double h = p.h_s;
  const double sc[3] = {1.0, h, h * h};
  const bool has_ref = p.x_ref.size() != 0;
  const BlockData& bd = blk[j];
  double x[3] = {bd.x0[0], bd.x0[1], bd.x0[2]};
  double u = bd.u0;
  for (int k = 0; k < horizon; ++k) {
    double y[3];
    for (int c = 0; c < 3; ++c)
      y[c] = kPhiHat[c][0] * x[0] + kPhiHat[c][1] * x[1] + kPhiHat[c][2] * x[2] + kB0Hat[c] * u;
    u = 0.0;
    for (int c = 0; c < 3; ++c) {
      x[c] = y[c];
      xh(3 * j + c, k + 1) = y[c] - (has_ref ? sc[c] * p.x_ref(c * n + j, k) : bd.goal[c]);
    }
  }
}

// evec(3(k-1)+c, j) = (Q̂ (F̂_k − ĝ))_c (hat units), from the free responses in xh.
void JerkQpSolver::Impl::weighted_residuals(double h) {
  double hp[5] = {1.0, 1.0 / h, 1.0 / (h * h), 1.0 / (h * h * h), 1.0 / (h * h * h * h)};
  for (int k = 1; k <= horizon; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int c = 0; c < 3; ++c) {
        double s = 0.0;
        if (!is_coupled) {
          for (int c2 = 0; c2 < 3; ++c2) s += qj(3 * c + c2, j) * hp[c + c2] * xh(3 * j + c2, k);
        } else {
          for (int l = 0; l < n; ++l)
            for (int c2 = 0; c2 < 3; ++c2)
              s += (*q_full)(c * n + j, c2 * n + l) * hp[c + c2] * xh(3 * l + c2, k);
        }
        evec(3 * (k - 1) + c, j) = s;
      }
    }
  }
}

// g_s(block) = E ∘ 2 T̂ᵀ e with e = Q̂ (F̂ − ĝ) stacked over knots (free response F̂ at z = 0).
void JerkQpSolver::Impl::gradient_block(int b, int j) {
  auto gb = g.segment(b * nv, nv);
  gb.noalias() = that.block(0, off, 3 * horizon, nv).transpose() * evec.col(j).head(3 * horizon);
  gb.array() *= 2.0 * gi_f->e.segment(b * nv, nv).array();
}

// Joint j's factor, looked up by (h, N, fixed, weights), else factorised into a slot not used
// in this solve; nullptr if the Hessian is not positive definite.
Factor* JerkQpSolver::Impl::decoupled_factor(const JerkQpProblem& p, int j) {
  const double h = p.h_s;
  int slot = -1;
  for (int s = 0; s < n; ++s) {
    const Factor& f = factors[s];
    if (!f.valid || f.h != h || f.horizon != horizon || f.fixed != p.u0_fixed || f.rw != rj(j))
      continue;
    bool same = true;
    for (int i = 0; i < 9; ++i) same = same && f.qw[i] == qj(i, j);
    if (same) {
      slot = s;
      break;
    }
  }
  if (slot < 0) {
    for (int s = 0; s < n; ++s)
      if (factors[s].stamp != stamp) {
        slot = s;
        break;
      }
    Factor& f = factors[slot];
    f.h = h;
    f.horizon = horizon;
    f.fixed = p.u0_fixed;
    for (int i = 0; i < 9; ++i) f.qw[i] = qj(i, j);
    f.rw = rj(j);
    f.valid = false;
    if (!factorise(f, h, 1)) return nullptr;
  }
  factors[slot].stamp = stamp;
  return &factors[slot];
}

// One GI problem per joint; stops at the first joint that is not solved to optimality.
JerkQpStatus JerkQpSolver::Impl::solve_decoupled(const JerkQpProblem& p, JerkQpSolution& out,
                                                 GiOutcome& oc) {
  nb = 1;
  for (int j = 0; j < n; ++j) {
    gi_f = decoupled_factor(p, j);
    if (gi_f == nullptr)
      return fail(out, JerkQpStatus::invalid_input, "Hessian not positive definite", j);
    gi_joint[0] = j;
    gradient_block(0, j);
    oc = run(&warm[j], &warm_count[j]);
    if (oc != GiOutcome::optimal) {
      out.failed_joint = j;
      break;
    }
    export_multipliers(p.h_s);
    out.active_constraints += q - 3;
  }
  return JerkQpStatus::solved;
}

// One GI problem with a block per joint on the coupled factor.
JerkQpStatus JerkQpSolver::Impl::solve_coupled(const JerkQpProblem& p, JerkQpSolution& out,
                                               GiOutcome& oc) {
  const double h = p.h_s;
  nb = n;
  for (int b = 0; b < n; ++b) gi_joint[b] = b;
  Factor& f = coupled;
  if (!(f.valid && f.h == h && f.horizon == horizon && f.fixed == p.u0_fixed)) {
    f.valid = false;
    f.h = h;
    f.horizon = horizon;
    f.fixed = p.u0_fixed;
    if (!factorise(f, h, n))
      return fail(out, JerkQpStatus::invalid_input, "Hessian not positive definite");
  }
  gi_f = &f;
  for (int b = 0; b < n; ++b) gradient_block(b, b);
  oc = run(&warm[0], &warm_count[0]);
  if (oc == GiOutcome::optimal) {
    export_multipliers(h);
    out.active_constraints = q - 3 * n;
  }
  // coupled factor depends on the full weights: keep only within identical (h) and same
  // matrices is not checked cheaply, so invalidate.
  f.valid = false;
  return JerkQpStatus::solved;
}

// A GI problem not solved to optimality: the warm start is dropped and the reason reported.
JerkQpStatus JerkQpSolver::Impl::report_failure(GiOutcome oc, JerkQpSolution& out) {
  using S = JerkQpStatus;
  std::fill(warm_count.begin(), warm_count.end(), 0);
  switch (oc) {
    case GiOutcome::infeasible:
      return fail(out, S::infeasible, "constraints inconsistent (dual unbounded)",
                  out.failed_joint);
    case GiOutcome::terminal_unreachable:
      return fail(out, S::infeasible, "terminal state unreachable", out.failed_joint);
    case GiOutcome::max_iterations:
    default:
      return fail(out, S::max_iterations, "iteration cap", out.failed_joint);
  }
}

JerkQpStatus JerkQpSolver::Impl::solve(const JerkQpProblem& p, JerkQpSolution& out) {
  using S = JerkQpStatus;
  out.detail = "";
  out.failed_joint = -1;
  out.iterations = 0;
  out.active_constraints = 0;
  if (validate(p, out) != S::solved) return out.status;
  ++stamp;
  horizon = p.horizon;
  off = p.u0_fixed ? 1 : 0;
  nv = horizon + 1 - off;
  m_loc = 3 + 3 * (horizon - 1) + nv;
  if (s_horizon != horizon) build_structure(horizon);
  if (out.u.rows() != n || out.u.cols() != horizon + 1) out.resize(n, horizon);
  const S hat = load_hat_data(p, out);
  if (hat != S::solved) return hat;
  reset_dual_state(p);
  for (int j = 0; j < n; ++j) free_response(p, j);
  weighted_residuals(p.h_s);
  GiOutcome oc = GiOutcome::optimal;
  const S fs = is_coupled ? solve_coupled(p, out, oc) : solve_decoupled(p, out, oc);
  if (fs != S::solved) return fs;
  out.iterations = iterations;
  if (oc != GiOutcome::optimal) return report_failure(oc, out);
  finish(p, out);
  out.status = S::solved;
  return S::solved;
}

void JerkQpSolver::Impl::finish(const JerkQpProblem& p, JerkQpSolution& out) {
  const double h = p.h_s;
  const double h3 = h * h * h;
  const FohMatrices fm = foh_matrices(h);
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k <= horizon; ++k) out.u(j, k) = uhat(j, k) / h3;
    if (p.u0_fixed) out.u(j, 0) = p.u0(j);
  }
  // physical propagation (independent of the condensed algebra)
  for (int j = 0; j < n; ++j) {
    Eigen::Vector3d x(p.x0(j), p.x0(n + j), p.x0(2 * n + j));
    for (int c = 0; c < 3; ++c) out.x(c * n + j, 0) = x(c);
    for (int k = 0; k < horizon; ++k) {
      x = fm.phi * x + fm.b0 * out.u(j, k) + fm.b1 * out.u(j, k + 1);
      for (int c = 0; c < 3; ++c) out.x(c * n + j, k + 1) = x(c);
    }
  }
  // residuals and cost
  double viol = 0.0, term = 0.0, cost = 0.0;
  for (int j = 0; j < n; ++j) {
    for (int k = 1; k <= horizon; ++k) {
      viol = std::max({viol, p.q_min(j) - out.x(j, k), out.x(j, k) - p.q_max(j),
                       std::abs(out.x(n + j, k)) - p.qd_max(j),
                       std::abs(out.x(2 * n + j, k)) - p.qdd_max(j)});
    }
    for (int k = 0; k <= horizon; ++k) viol = std::max(viol, std::abs(out.u(j, k)) - p.jerk_max(j));
    for (int c = 0; c < 3; ++c)
      term = std::max(term, std::abs(out.x(c * n + j, horizon) - p.x_goal(c * n + j)));
  }
  out.terminal_residual = term;
  out.primal_residual = std::max(viol, term);
  const bool has_ref = p.x_ref.size() != 0;
  for (int k = 1; k <= horizon; ++k) {
    if (has_ref) {
      v3n = out.x.col(k) - p.x_ref.col(k - 1);
    } else {
      v3n = out.x.col(k) - p.x_goal;
    }
    apply_q(v3n, w3n);
    cost += v3n.dot(w3n);
  }
  for (int k = 0; k <= horizon; ++k)
    for (int j = 0; j < n; ++j) cost += out.u(j, k) * apply_r(out, j, k);
  out.cost = cost;
  // KKT of the uncondensed problem: λ from the state rows, residual on the input rows.
  // λ_{N-1} = −2Q(x_N − g) − ν ; λ_{k-1} = Φᵀλ_k − 2Q(x_k − g) − μ_k.
  for (int k = horizon; k >= 1; --k) {
    if (has_ref) {
      v3n = out.x.col(k) - p.x_ref.col(k - 1);
    } else {
      v3n = out.x.col(k) - p.x_goal;
    }
    apply_q(v3n, w3n);
    for (int i = 0; i < 3 * n; ++i) lam(i, k - 1) = -2.0 * w3n(i) - mu_x(i, k);
    if (k < horizon) {
      for (int j = 0; j < n; ++j) {
        for (int c2 = 0; c2 < 3; ++c2) {
          double s = 0.0;
          for (int c = 0; c < 3; ++c) s += fm.phi(c, c2) * lam(c * n + j, k);
          lam(c2 * n + j, k - 1) += s;
        }
      }
    }
  }
  double res = 0.0, scale = 0.0;
  for (int k = off; k <= horizon; ++k) {
    for (int j = 0; j < n; ++j) {
      const double ru = 2.0 * apply_r(out, j, k);
      double b0l = 0.0, b1l = 0.0;
      if (k <= horizon - 1)
        for (int c = 0; c < 3; ++c) b0l += fm.b0(c) * lam(c * n + j, k);
      if (k >= 1)
        for (int c = 0; c < 3; ++c) b1l += fm.b1(c) * lam(c * n + j, k - 1);
      const double rr = ru - b0l - b1l + mu_u(j, k);
      res = std::max(res, std::abs(rr));
      scale = std::max({scale, std::abs(ru), std::abs(b0l), std::abs(b1l), std::abs(mu_u(j, k))});
    }
  }
  out.kkt_residual = res / std::max(scale, 1e-300);
}

JerkQpSolver::JerkQpSolver() : impl_(std::make_unique<Impl>()) {}
JerkQpSolver::~JerkQpSolver() = default;
JerkQpSolver::JerkQpSolver(JerkQpSolver&&) noexcept = default;
JerkQpSolver& JerkQpSolver::operator=(JerkQpSolver&&) noexcept = default;

void JerkQpSolver::setup(int n_joints, int max_horizon, bool allow_coupled_weights) {
  impl_->setup(n_joints, max_horizon, allow_coupled_weights);
}

JerkQpStatus JerkQpSolver::solve(const JerkQpProblem& problem, JerkQpSolution& out) noexcept {
  return impl_->solve(problem, out);
}

JerkQpOptions& JerkQpSolver::options() noexcept { return impl_->opt; }

void JerkQpSolver::reset_warm_start() noexcept {
  std::fill(impl_->warm_count.begin(), impl_->warm_count.end(), 0);
}

void JerkQpSolver::clear_cache() noexcept {
  for (auto& f : impl_->factors) f.valid = false;
  impl_->coupled.valid = false;
}

}  // namespace recede::mpc
