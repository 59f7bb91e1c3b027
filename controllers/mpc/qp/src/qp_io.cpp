#include "recede/mpc/qp_io.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace recede::mpc {

namespace {
constexpr double kPhiHat[3][3] = {{1.0, 1.0, 0.5}, {0.0, 1.0, 1.0}, {0.0, 0.0, 1.0}};
constexpr double kB0Hat[3] = {1.0 / 8.0, 1.0 / 3.0, 0.5};
constexpr double kB1Hat[3] = {1.0 / 24.0, 1.0 / 6.0, 0.5};
using Trip = Eigen::Triplet<double>;
}  // namespace

bool build_jerk_qp_standard_form(const JerkQpProblem& pr, JerkQpStandardForm& out) {
  const int n = pr.n_joints;
  const int nh = pr.horizon;
  const int n3 = 3 * n;
  const double h = pr.h_s;
  if (n <= 0 || nh < 1 || !(h > 0.0) || pr.x0.size() != n3 || pr.x_goal.size() != n3 ||
      pr.q_min.size() != n || pr.q_max.size() != n || pr.qd_max.size() != n ||
      pr.qdd_max.size() != n || pr.jerk_max.size() != n || (pr.u0_fixed && pr.u0.size() != n))
    return false;
  // full Q (derivative-major) and R
  Eigen::MatrixXd qf = Eigen::MatrixXd::Zero(n3, n3);
  if (pr.q_weight.rows() == 3 && pr.q_weight.cols() == n3) {
    for (int j = 0; j < n; ++j)
      for (int c = 0; c < 3; ++c)
        for (int c2 = 0; c2 < 3; ++c2) qf(c * n + j, c2 * n + j) = pr.q_weight(c, 3 * j + c2);
  } else if (pr.q_weight.rows() == n3 && pr.q_weight.cols() == n3) {
    qf = pr.q_weight;
  } else {
    return false;
  }
  Eigen::MatrixXd rf = Eigen::MatrixXd::Zero(n, n);
  if (pr.r_weight.size() == n && (pr.r_weight.rows() == 1 || pr.r_weight.cols() == 1)) {
    for (int j = 0; j < n; ++j) rf(j, j) = pr.r_weight(j);
  } else if (pr.r_weight.rows() == n && pr.r_weight.cols() == n) {
    rf = pr.r_weight;
  } else {
    return false;
  }
  Eigen::VectorXd sc(n3);  // S diagonal
  for (int i = 0; i < n3; ++i) sc(i) = std::pow(h, i / n);
  const double h3 = h * h * h;
  Eigen::MatrixXd qh = sc.cwiseInverse().asDiagonal() * qf * sc.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd rh = rf / (h3 * h3);
  const Eigen::VectorXd ghat = sc.cwiseProduct(pr.x_goal);
  const Eigen::VectorXd x0hat = sc.cwiseProduct(pr.x0);

  out.h_s = h;
  out.n_joints = n;
  out.horizon = nh;
  const int nx = n3 * nh;
  const int nvar = nx + n * (nh + 1);
  auto xi = [&](int k, int r) { return out.state_index(k, r); };
  auto ui = [&](int k, int j) { return out.input_index(k, j); };

  if (pr.x_ref.size() != 0 && (pr.x_ref.rows() != n3 || pr.x_ref.cols() != nh)) return false;
  out.cost_offset = 0.0;
  std::vector<Trip> pt;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(nvar);
  for (int k = 1; k <= nh; ++k) {
    for (int a = 0; a < n3; ++a) {
      for (int b = a; b < n3; ++b)
        if (qh(a, b) != 0.0) pt.emplace_back(xi(k, a), xi(k, b), 2.0 * qh(a, b));
    }
    const Eigen::VectorXd rhat =
        pr.x_ref.size() != 0 ? Eigen::VectorXd(sc.cwiseProduct(pr.x_ref.col(k - 1))) : ghat;
    q.segment(xi(k, 0), n3) = -2.0 * qh * rhat;
    out.cost_offset += rhat.dot(qh * rhat);
  }
  for (int k = 0; k <= nh; ++k)
    for (int a = 0; a < n; ++a)
      for (int b = a; b < n; ++b)
        if (rh(a, b) != 0.0) pt.emplace_back(ui(k, a), ui(k, b), 2.0 * rh(a, b));

  const int m = n3 * nh + n3 + n3 * (nh - 1) + n * (nh + 1);
  std::vector<Trip> at;
  Eigen::VectorXd l(m), u(m);
  int row = 0;
  // dynamics: x̂_{k+1} − Φ̂ x̂_k − b̂0 û_k − b̂1 û_{k+1} = (k == 0 ? Φ̂ x̂_0 : 0)
  for (int k = 0; k < nh; ++k) {
    for (int c = 0; c < 3; ++c) {
      for (int j = 0; j < n; ++j) {
        at.emplace_back(row, xi(k + 1, c * n + j), 1.0);
        double rhs = 0.0;
        for (int c2 = 0; c2 < 3; ++c2) {
          if (kPhiHat[c][c2] == 0.0) continue;
          if (k == 0) {
            rhs += kPhiHat[c][c2] * x0hat(c2 * n + j);
          } else {
            at.emplace_back(row, xi(k, c2 * n + j), -kPhiHat[c][c2]);
          }
        }
        at.emplace_back(row, ui(k, j), -kB0Hat[c]);
        at.emplace_back(row, ui(k + 1, j), -kB1Hat[c]);
        l(row) = u(row) = rhs;
        ++row;
      }
    }
  }
  for (int r = 0; r < n3; ++r) {  // terminal
    at.emplace_back(row, xi(nh, r), 1.0);
    l(row) = u(row) = ghat(r);
    ++row;
  }
  for (int k = 1; k < nh; ++k) {  // state boxes
    for (int c = 0; c < 3; ++c) {
      for (int j = 0; j < n; ++j) {
        at.emplace_back(row, xi(k, c * n + j), 1.0);
        const double s = sc(c * n + j);
        if (c == 0) {
          l(row) = pr.q_min(j);
          u(row) = pr.q_max(j);
        } else {
          const double lim = s * (c == 1 ? pr.qd_max(j) : pr.qdd_max(j));
          l(row) = -lim;
          u(row) = lim;
        }
        ++row;
      }
    }
  }
  for (int k = 0; k <= nh; ++k) {  // jerk boxes
    for (int j = 0; j < n; ++j) {
      at.emplace_back(row, ui(k, j), 1.0);
      if (k == 0 && pr.u0_fixed) {
        l(row) = u(row) = h3 * pr.u0(j);
      } else {
        l(row) = -h3 * pr.jerk_max(j);
        u(row) = h3 * pr.jerk_max(j);
      }
      ++row;
    }
  }
  out.qp.p.resize(nvar, nvar);
  out.qp.p.setFromTriplets(pt.begin(), pt.end());
  out.qp.a.resize(m, nvar);
  out.qp.a.setFromTriplets(at.begin(), at.end());
  out.qp.q = q;
  out.qp.l = l;
  out.qp.u = u;
  return true;
}

void jerk_solution_from_standard_form(const JerkQpStandardForm& f, const Eigen::VectorXd& v,
                                      const Eigen::VectorXd& x0, Eigen::MatrixXd& u,
                                      Eigen::MatrixXd& x) {
  const int n = f.n_joints;
  const int nh = f.horizon;
  const double h = f.h_s;
  const double h3 = h * h * h;
  u.resize(n, nh + 1);
  x.resize(3 * n, nh + 1);
  x.col(0) = x0;
  for (int k = 0; k <= nh; ++k)
    for (int j = 0; j < n; ++j) u(j, k) = v(f.input_index(k, j)) / h3;
  for (int k = 1; k <= nh; ++k)
    for (int r = 0; r < 3 * n; ++r) x(r, k) = v(f.state_index(k, r)) / std::pow(h, r / n);
}

namespace {
struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
void write_number(std::FILE* f, double v) {
  if (std::isnan(v)) {
    std::fputs("null", f);
    return;
  }
  if (v >= kAdmmInfinity) v = kAdmmInfinity;
  if (v <= -kAdmmInfinity) v = -kAdmmInfinity;
  std::fprintf(f, "%.17g", v);
}
void write_array(std::FILE* f, const Eigen::VectorXd& v) {
  std::fputc('[', f);
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) std::fputc(',', f);
    write_number(f, v(i));
  }
  std::fputc(']', f);
}
void write_sparse(std::FILE* f, const Eigen::SparseMatrix<double>& s, bool upper_only) {
  std::vector<int> ii, jj;
  std::vector<double> vv;
  for (int k = 0; k < s.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(s, k); it; ++it) {
      if (upper_only && it.row() > it.col()) continue;
      ii.push_back(static_cast<int>(it.row()));
      jj.push_back(static_cast<int>(it.col()));
      vv.push_back(it.value());
    }
  std::fprintf(f, "{\"rows\":%d,\"cols\":%d,\"i\":[", static_cast<int>(s.rows()),
               static_cast<int>(s.cols()));
  for (size_t k = 0; k < ii.size(); ++k) std::fprintf(f, k ? ",%d" : "%d", ii[k]);
  std::fputs("],\"j\":[", f);
  for (size_t k = 0; k < jj.size(); ++k) std::fprintf(f, k ? ",%d" : "%d", jj[k]);
  std::fputs("],\"v\":[", f);
  for (size_t k = 0; k < vv.size(); ++k) {
    if (k) std::fputc(',', f);
    write_number(f, vv[k]);
  }
  std::fputs("]}", f);
}
}  // namespace

bool write_qp_json(const std::string& path, const SparseQp& qp, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& y, const char* status) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "w"));
  if (!f) return false;
  std::FILE* fp = f.get();
  std::fputs("{\"P\":", fp);
  write_sparse(fp, qp.p, true);
  std::fputs(",\n\"q\":", fp);
  write_array(fp, qp.q);
  std::fputs(",\n\"A\":", fp);
  write_sparse(fp, qp.a, false);
  std::fputs(",\n\"l\":", fp);
  write_array(fp, qp.l);
  std::fputs(",\n\"u\":", fp);
  write_array(fp, qp.u);
  std::fputs(",\n\"x\":", fp);
  write_array(fp, x);
  std::fputs(",\n\"y\":", fp);
  write_array(fp, y);
  std::fputs(",\n\"status\":\"", fp);
  for (const char* c = status ? status : ""; *c; ++c) {
    if (*c == '"' || *c == '\\') std::fputc('\\', fp);
    std::fputc(*c, fp);
  }
  std::fputs("\"}\n", fp);
  return std::ferror(fp) == 0;
}

}  // namespace recede::mpc
