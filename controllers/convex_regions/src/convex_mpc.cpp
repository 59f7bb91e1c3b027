#include "convex_mpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <climits>

#include <recede/error.hpp>
#include <recede/joint_limits.hpp>
#include <recede/statistics.hpp>
#include <recede/mpc/admm_qp.hpp>
#include <recede/mpc/ipm_qp.hpp>
#include <recede/mpc/jerk_qp.hpp>
#include <recede/mpc/qp_io.hpp>
#include <recede/mpc/receding_horizon.hpp>
#include <recede/regions/refine.hpp>
#include <recede/regions/region_graph.hpp>
#include <recede/triple_integrator.hpp>

#include "scurve.hpp"

namespace recede::regions {

namespace {

std::string fmt(double v, int digits = 6) { return format_number(v, digits, "non-finite"); }

struct Term {
  int var;
  double coef;
};

}  // namespace

struct ConvexRegionMpc::Impl {
  ConvexMpcOptions opt;
  RegionSet set;
  std::string name;

  JointLimits limits;
  int n = 0, horizon = 0;
  double dt = 1e-3;
  JointVector goal;
  JointVector goal_qp;  // the goal moved goal_limit_margin_rad inside the position limits
  JointState start_state;
  bool started = false;
  RegionChain chain;
  std::vector<std::vector<int>> active_faces;  // per region: faces that are not joint limits
  double qdd_norm = 0.0;

  mpc::JerkQpProblem prob;
  mpc::JerkQpStandardForm form;
  mpc::AdmmQpSolver admm;
  mpc::AdmmSettings settings;
  mpc::AdmmResult ares;             ///< the last QP solution (either solver)
  std::vector<int> ipm_iterations;  ///< per interior-point solve (message statistics)
  long qp_solves = 0;               ///< QPs solved in the live run (constraint-generation rounds)
  Eigen::MatrixXd au, ax;
  mpc::JerkPlan plan;

  long k_final = 0;
  mpc::SolveSchedule schedule;
  bool has_plan = false, live = false;
  JointVector last_jerk;
  int seg = 0;
  long n_solves = 0, n_failed = 0, outside_samples = 0;
  std::string last_detail;
  long last_fail_k = -1;
  bool failed = false;
  std::vector<double> solve_times;
  double t_stop_go = 0.0;
  std::string info, first_why;
  double max_exit = 0.0;  // largest distance outside the chain's regions [rad]
  PluginPtr<CollisionChecker> checker;
  bool collided = false;
  // Whether the last check() failed because the QP at t = 0 found no plan (start() then adds
  // knots before lengthening T_F).
  enum class CheckFailure { kOther, kFirstQp };
  CheckFailure check_failure = CheckFailure::kOther;
  // refinement (start()): the last collision found by a check and what the cut may use
  std::unique_ptr<RegionGraph> graph;
  RefineStats rstats;
  Eigen::VectorXd hit_q;  // the first collision of the last check
  double hit_t = 0.0;
  bool hit_in_plan = false;
  // every colliding stretch of the last check (its first colliding configuration and time), so
  // one simulation yields all the cuts it can (at most kMaxHits)
  std::vector<std::pair<Eigen::VectorXd, double>> hits;
  bool in_hit = false;
  static constexpr std::size_t kMaxHits = 24;
  std::vector<Eigen::VectorXd> trace;       // checked free configurations of the last check
  std::vector<Eigen::VectorXd> plan_knots;  // the first plan's knot positions (free up to hit)
  std::vector<double> plan_knot_t;
  long plan_checks = 0;
  std::string refine_text;
  double chain_fraction_max = std::nan("");
  // limit rows between knots: (interval, tau, joint, 1 = velocity / 2 = acceleration)
  struct LimRow {
    int iota;
    double tau;
    int j;
    int kind;
  };
  std::vector<LimRow> lim_rows;

  // per solve scratch
  std::vector<int> assign;
  std::vector<double> switch_t;  // absolute time when segment i ends [s]
  int switch_seg = -1;           // the segment switch_t was decided from
  std::vector<Eigen::Triplet<double>> trip;

  double sync_time(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    double v = std::numeric_limits<double>::infinity(), ac = v, j = v;
    bool moves = false;
    const double m = 1.0 - opt.limit_margin_rel;
    for (int i = 0; i < n; ++i) {
      const double d = std::abs(b(i) - a(i));
      if (d < 1e-12) continue;
      moves = true;
      v = std::min(v, m * limits.velocity()[i] / d);
      ac = std::min(ac, m * limits.acceleration()[i] / d);
      j = std::min(j, limits.jerk()[i] / d);
    }
    return moves ? control::scurve_times(v, ac, j).total() : 0.0;
  }

  const Polytope& region_of_segment(int s) const {
    return set.regions[static_cast<std::size_t>(chain.regions[static_cast<std::size_t>(s)])];
  }

  // Terms of the position of joint `j` at fraction tau in (0, 1] of interval `iota`, plus the
  // constant part (hat variables, see qp_io.hpp).
  double point_terms(int iota, double tau, int j, Term* t, int& count) const {
    count = 0;
    if (tau >= 1.0) {
      t[count++] = {form.state_index(iota + 1, j), 1.0};
      return 0.0;
    }
    const double c1 = tau, c2 = 0.5 * tau * tau, t3 = tau * tau * tau, t4 = t3 * tau;
    double constant = 0.0;
    if (iota == 0) {
      constant = prob.x0(j) + c1 * prob.h_s * prob.x0(n + j) +
                 c2 * prob.h_s * prob.h_s * prob.x0(2 * n + j);
    } else {
      t[count++] = {form.state_index(iota, j), 1.0};
      t[count++] = {form.state_index(iota, n + j), c1};
      t[count++] = {form.state_index(iota, 2 * n + j), c2};
    }
    t[count++] = {form.input_index(iota, j), t3 / 6.0 - t4 / 24.0};
    t[count++] = {form.input_index(iota + 1, j), t4 / 24.0};
    return constant;
  }

  // Terms of h*qd (kind 1) or h^2*qdd (kind 2) of joint j at fraction tau of interval iota.
  double deriv_terms(int iota, double tau, int j, int kind, Term* t, int& count) const {
    count = 0;
    const double h = prob.h_s;
    double constant = 0.0;
    if (kind == 1) {
      if (iota == 0) {
        constant = h * prob.x0(n + j) + tau * h * h * prob.x0(2 * n + j);
      } else {
        t[count++] = {form.state_index(iota, n + j), 1.0};
        t[count++] = {form.state_index(iota, 2 * n + j), tau};
      }
      t[count++] = {form.input_index(iota, j), tau * tau / 2 - tau * tau * tau / 6};
      t[count++] = {form.input_index(iota + 1, j), tau * tau * tau / 6};
    } else {
      if (iota == 0)
        constant = h * h * prob.x0(2 * n + j);
      else
        t[count++] = {form.state_index(iota, 2 * n + j), 1.0};
      t[count++] = {form.input_index(iota, j), tau - tau * tau / 2};
      t[count++] = {form.input_index(iota + 1, j), tau * tau / 2};
    }
    return constant;
  }
  double eval_deriv(const Eigen::VectorXd& v, int iota, double tau, int j, int kind) const {
    Term t[5];
    int c = 0;
    double s = deriv_terms(iota, tau, j, kind, t, c);
    for (int i = 0; i < c; ++i) s += t[i].coef * v(t[i].var);
    return s;
  }
  double lim_bound(int j, int kind) const {
    const double h = prob.h_s;
    return kind == 1 ? h * prob.qd_max(j) : h * h * prob.qdd_max(j);
  }
  // Adds a row at every extremum of velocity / acceleration inside an interval that exceeds its
  // bound (exact extrema of the FOH motion: acceleration is quadratic, velocity cubic in tau).
  bool add_limit_rows(const Eigen::VectorXd& v) {
    bool added = false;
    for (int iota = 0; iota < horizon; ++iota)
      for (int j = 0; j < n; ++j) {
        const double a0 = eval_deriv(v, iota, 0.0, j, 2);
        const double u0 = v(form.input_index(iota, j)), u1 = v(form.input_index(iota + 1, j));
        double taus[3] = {0.0, 0.0, 0.0};
        int nt = 0;
        // acceleration: d/dtau = (1 - tau) u0 + tau u1
        if (u0 != u1) {
          const double ts = u0 / (u0 - u1);
          if (ts > 1e-6 && ts < 1 - 1e-6) taus[nt++] = ts;
        }
        for (int i = 0; i < nt; ++i) {
          const double val = eval_deriv(v, iota, taus[i], j, 2);
          if (std::abs(val) > lim_bound(j, 2) * (1 + 1e-7)) {
            lim_rows.push_back({iota, taus[i], j, 2});
            added = true;
          }
        }
        // velocity: d/dtau = a0 + tau u0 + tau^2 (u1 - u0) / 2
        nt = 0;
        const double qa = 0.5 * (u1 - u0), qb = u0, qc = a0;
        if (std::abs(qa) < 1e-300) {
          if (qb != 0.0) taus[nt++] = -qc / qb;
        } else {
          const double disc = qb * qb - 4 * qa * qc;
          if (disc >= 0) {
            const double sq = std::sqrt(disc);
            taus[nt++] = (-qb + sq) / (2 * qa);
            taus[nt++] = (-qb - sq) / (2 * qa);
          }
        }
        for (int i = 0; i < nt; ++i) {
          if (!(taus[i] > 1e-6 && taus[i] < 1 - 1e-6)) continue;
          const double val = eval_deriv(v, iota, taus[i], j, 1);
          if (std::abs(val) > lim_bound(j, 1) * (1 + 1e-7)) {
            lim_rows.push_back({iota, taus[i], j, 1});
            added = true;
          }
        }
      }
    return added;
  }

  Eigen::VectorXd eval_point(const Eigen::VectorXd& v, int iota, double tau) const {
    Eigen::VectorXd q(n);
    Term t[5];
    int c = 0;
    for (int j = 0; j < n; ++j) {
      double s = point_terms(iota, tau, j, t, c);
      for (int i = 0; i < c; ++i) s += t[i].coef * v(t[i].var);
      q(j) = s;
    }
    return q;
  }

  // One constrained point: (interval, tau, segment whose region holds it).
  struct Point {
    int iota;
    double tau;
    int segment;
  };
  std::vector<Point> points;

  // Knot -> chain segment. The time share of each remaining segment (its synchronised
  // rest-to-rest duration) fixes the switch times over the remaining time [t, T_F]; they are kept
  // across re-solves (so the previous plan stays a feasible guess) and re-decided whenever the
  // state enters the next region (the current segment advances).
  bool assign_knots(const Eigen::VectorXd& q, long k_now) {
    const int m = static_cast<int>(chain.regions.size());
    while (seg + 1 < m && region_of_segment(seg + 1).contains(q, 0.0)) ++seg;
    const double t_now = static_cast<double>(k_now) * dt;
    const double t_end = static_cast<double>(k_final) * dt;
    if (seg != switch_seg) {
      std::vector<double> d(static_cast<std::size_t>(m), 0.0);
      double total = 0.0;
      for (int i = seg; i < m; ++i) {
        d[static_cast<std::size_t>(i)] =
            i == seg ? sync_time(q, chain.waypoints[static_cast<std::size_t>(i + 1)])
                     : sync_time(chain.waypoints[static_cast<std::size_t>(i)],
                                 chain.waypoints[static_cast<std::size_t>(i + 1)]);
        total += d[static_cast<std::size_t>(i)];
      }
      switch_t.assign(static_cast<std::size_t>(m), t_end);
      double cum = 0.0;
      for (int i = seg; i + 1 < m; ++i) {
        cum += d[static_cast<std::size_t>(i)];
        switch_t[static_cast<std::size_t>(i)] =
            total > 0 ? t_now + (t_end - t_now) * cum / total : t_now;
      }
      switch_seg = seg;
    }
    assign.assign(static_cast<std::size_t>(horizon + 1), seg);
    for (int k = 1; k <= horizon; ++k) {
      const double tk = t_now + (t_end - t_now) * k / horizon;
      int s = seg;
      while (s + 1 < m && switch_t[static_cast<std::size_t>(s)] < tk - 1e-12) ++s;
      assign[static_cast<std::size_t>(k)] = s;
    }
    assign[1] = seg;
    assign[static_cast<std::size_t>(horizon)] = m - 1;
    for (int k = 2; k <= horizon; ++k) {
      auto& s = assign[static_cast<std::size_t>(k)];
      s = std::clamp(s, assign[static_cast<std::size_t>(k - 1)],
                     assign[static_cast<std::size_t>(k - 1)] + 1);
    }
    assign[static_cast<std::size_t>(horizon)] = m - 1;
    for (int k = horizon - 1; k >= 1; --k) {
      auto& s = assign[static_cast<std::size_t>(k)];
      s = std::max(s, assign[static_cast<std::size_t>(k + 1)] - 1);
    }
    if (assign[1] != seg) {
      last_detail = "more regions left in the chain than knots in the horizon";
      return false;
    }
    points.clear();
    const int ss = std::max(1, opt.substeps);
    for (int iota = 0; iota < horizon; ++iota) {
      const int s = assign[static_cast<std::size_t>(iota + 1)];
      for (int j = 1; j <= ss; ++j) {
        if (iota == horizon - 1 && j == ss) continue;  // the goal (terminal equality)
        points.push_back({iota, static_cast<double>(j) / ss, s});
      }
      if (iota >= 1 && s != assign[static_cast<std::size_t>(iota)])
        points.push_back({iota - 1, 1.0, s});  // the switch knot iota is in both regions
    }
    return true;
  }

  double rhs(const Polytope& p, int f, int segment, double delta, const Eigen::VectorXd& q0) const {
    double r = p.b(f) - delta;
    const int m = static_cast<int>(chain.regions.size());
    if (segment == seg) r = std::max(r, std::min(p.b(f), p.a.row(f).dot(q0)));
    if (segment == m - 1) r = std::max(r, std::min(p.b(f), p.a.row(f).dot(goal_qp.head(n))));
    return r;
  }

  bool solve_at(long k, const JointState& x) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = solve_impl(k, x);
    if (live)
      solve_times.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    ++n_solves;
    if (!ok) {
      ++n_failed;
      last_fail_k = k;
    }
    return ok;
  }

  // The measured state, the last jerk and the position bounds (widened to contain the state and
  // the goal) into the QP.
  void load_state(const JointState& x) {
    const double mg = opt.position_margin_rad;
    for (int j = 0; j < n; ++j) {
      prob.x0(j) = x.q[j];
      prob.x0(n + j) = x.qd[j];
      prob.x0(2 * n + j) = x.qdd[j];
      prob.u0(j) = last_jerk[j];
      prob.q_min(j) = std::min({limits.lower()[j] + mg, x.q[j], goal_qp[j]});
      prob.q_max(j) = std::max({limits.upper()[j] - mg, x.q[j], goal_qp[j]});
    }
  }

  // Deviation of the motion from the polyline through the constrained points; the regions' own
  // c-space margin (set.margin_rad) is credited when use_region_margin is on.
  double region_delta(double h) const {
    const double ss = std::max(1, opt.substeps);
    const double credit = opt.use_region_margin ? set.margin_rad : 0.0;
    return std::max(0.0, (h / ss) * (h / ss) / 8.0 * qdd_norm - credit) + opt.region_margin_rad;
  }

  // Constraint generation starts with the faces that are close at a reference position (the
  // current plan, else the current position).
  void initial_faces(std::vector<std::vector<char>>& use, bool have_ref,
                     const Eigen::VectorXd& q0) const {
    for (std::size_t p = 0; p < points.size(); ++p) {
      const Polytope& poly = region_of_segment(points[p].segment);
      use[p].assign(static_cast<std::size_t>(poly.faces()), 0);
      // reference point: the waypoint of the segment's end (coarse) or the previous plan
      Eigen::VectorXd ref = have_ref ? eval_point(ares.x, points[p].iota, points[p].tau) : q0;
      for (int f : active_faces[static_cast<std::size_t>(
               chain.regions[static_cast<std::size_t>(points[p].segment)])])
        if (poly.b(f) - poly.a.row(f).dot(ref) < 0.3) use[p][static_cast<std::size_t>(f)] = 1;
    }
  }

  // The standard form plus the selected region faces (upper bounds only) and the limit rows
  // into qp; m0 is the standard form's row count.
  void build_round_qp(const std::vector<std::vector<char>>& use, double delta,
                      const Eigen::VectorXd& q0, int m0, mpc::SparseQp& qp) {
    const int nv = static_cast<int>(form.qp.q.size());
    trip.clear();
    for (int c = 0; c < form.qp.a.outerSize(); ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(form.qp.a, c); it; ++it)
        trip.emplace_back(static_cast<int>(it.row()), static_cast<int>(it.col()), it.value());
    std::vector<double> upper;
    int row = m0;
    Term t[5];
    int cnt = 0;
    for (std::size_t p = 0; p < points.size(); ++p) {
      const Polytope& poly = region_of_segment(points[p].segment);
      for (int f = 0; f < poly.faces(); ++f) {
        if (!use[p][static_cast<std::size_t>(f)]) continue;
        double constant = 0.0;
        for (int j = 0; j < n; ++j) {
          const double a = poly.a(f, j);
          if (a == 0.0) continue;
          constant += a * point_terms(points[p].iota, points[p].tau, j, t, cnt);
          for (int i = 0; i < cnt; ++i) trip.emplace_back(row, t[i].var, a * t[i].coef);
        }
        upper.push_back(rhs(poly, f, points[p].segment, delta, q0) - constant);
        ++row;
      }
    }
    const int region_rows = row - m0;
    std::vector<double> lower_lim;
    for (const LimRow& lr : lim_rows) {
      const double constant = deriv_terms(lr.iota, lr.tau, lr.j, lr.kind, t, cnt);
      for (int i = 0; i < cnt; ++i) trip.emplace_back(row, t[i].var, t[i].coef);
      double bound = lim_bound(lr.j, lr.kind);
      if (lr.iota == 0)  // never tighter than what the measured state already forces
        bound =
            std::max(bound, std::abs(eval_deriv(Eigen::VectorXd::Zero(nv), 0, 0.0, lr.j, lr.kind)) *
                                (1 + 1e-9));
      lower_lim.push_back(-bound - constant);
      upper.push_back(bound - constant);
      ++row;
    }
    qp.p = form.qp.p;
    qp.q = form.qp.q;
    qp.a.resize(row, nv);
    qp.a.setFromTriplets(trip.begin(), trip.end());
    qp.l.resize(row);
    qp.u.resize(row);
    qp.l.head(m0) = form.qp.l;
    qp.u.head(m0) = form.qp.u;
    for (int r = m0; r < row; ++r) {
      qp.l(r) = r - m0 < region_rows ? -mpc::kAdmmInfinity
                                     : lower_lim[static_cast<std::size_t>(r - m0 - region_rows)];
      qp.u(r) = upper[static_cast<std::size_t>(r - m0)];
    }
  }

  // Interior point: converges in tens of iterations whatever the conditioning; no warm start
  // (it does not help an interior-point method), deterministic. The solution into ares.
  bool solve_round_ipm(const mpc::SparseQp& qp, int added_rows) {
    mpc::IpmSettings ist;
    ist.eps = 1e-9;
    // live re-solves give up early (the previous plan plays on; a QP that needs more is
    // nearly always infeasible); the start-up checks' solves may take longer (a first QP
    // with many region rows can need more)
    ist.max_iter = live ? 80 : 300;
    const mpc::IpmResult r = mpc::solve_ipm(qp, ist);
    if (live) ++qp_solves;
    ipm_iterations.push_back(r.iterations);
    if (r.status != mpc::IpmStatus::solved) {
      last_detail = std::string("interior point: ") + mpc::to_string(r.status) + " after " +
                    std::to_string(r.iterations) + " iterations (" + std::to_string(added_rows) +
                    " region rows)";
      return false;
    }
    ares.x = r.x;
    ares.status = mpc::AdmmStatus::solved;
    return true;
  }

  // ADMM, warm started from the previous plan; the end game's solve is tight. The solution
  // into ares.
  bool solve_round_admm(const mpc::SparseQp& qp, long k, bool have_ref, int added_rows) {
    const int nv = static_cast<int>(qp.q.size());
    const int row = static_cast<int>(qp.a.rows());
    const Eigen::VectorXd x_prev = have_ref ? ares.x : Eigen::VectorXd();
    mpc::AdmmSettings st_now = settings;
    if (k >= schedule.k_last()) {  // the end game's solve is played out to T_F: solve it tightly
      st_now.eps_abs = st_now.eps_rel = std::min(settings.eps_abs, 1e-7);
      st_now.max_iter = std::max(settings.max_iter, 100000);
      st_now.polish = true;
    }
    // a fresh solver per solve: its adaptive state never carries over (determinism)
    mpc::AdmmStatus st = mpc::AdmmStatus::invalid_input;
    for (int attempt = 0; attempt < 2; ++attempt) {
      admm = mpc::AdmmQpSolver();
      if (admm.setup(qp, st_now) != mpc::AdmmStatus::solved) {
        last_detail = "ADMM setup refused the problem";
        return false;
      }
      if (x_prev.size() == nv) admm.warm_start(x_prev, Eigen::VectorXd::Zero(row));
      st = admm.solve(ares);
      if (st == mpc::AdmmStatus::solved || k < schedule.k_last()) break;
      st_now = settings;  // the tight end-game solve did not converge: the normal tolerance
    }
    if (st != mpc::AdmmStatus::solved) {
      last_detail = std::string("ADMM: ") + mpc::to_string(st) + " (" + std::to_string(added_rows) +
                    " region rows)";
      return false;
    }
    return true;
  }

  // Every face of every constrained point against the solution: the violated ones are selected
  // for the next round. Returns whether any was.
  bool select_violated_faces(std::vector<std::vector<char>>& use, double delta,
                             const Eigen::VectorXd& q0) const {
    bool added = false;
    for (std::size_t p = 0; p < points.size(); ++p) {
      const Polytope& poly = region_of_segment(points[p].segment);
      const Eigen::VectorXd q = eval_point(ares.x, points[p].iota, points[p].tau);
      for (int f : active_faces[static_cast<std::size_t>(
               chain.regions[static_cast<std::size_t>(points[p].segment)])])
        if (!use[p][static_cast<std::size_t>(f)] &&
            poly.a.row(f).dot(q) > rhs(poly, f, points[p].segment, delta, q0) + 1e-6) {
          use[p][static_cast<std::size_t>(f)] = 1;
          added = true;
        }
    }
    return added;
  }

  // The accepted solution's jerks (clamped, the first one the fixed u0) become the plan.
  void store_plan(long k, long span) {
    mpc::jerk_solution_from_standard_form(form, ares.x, prob.x0, au, ax);
    for (int j = 0; j < n; ++j) {
      const double jm = prob.jerk_max(j);
      for (int i = 0; i <= horizon; ++i) au(j, i) = std::clamp(au(j, i), -jm, jm);
      au(j, 0) = prob.u0(j);
    }
    plan.u = au;
    plan.k0 = k;
    plan.span = span;
    has_plan = true;
  }

  bool solve_impl(long k, const JointState& x) {
    const long span = k_final - k;
    const double h = static_cast<double>(span) * dt / horizon;
    prob.h_s = h;
    load_state(x);
    const Eigen::VectorXd q0 = x.q.head(n);
    if (!assign_knots(q0, k)) return false;
    if (!mpc::build_jerk_qp_standard_form(prob, form)) {
      last_detail = "standard form: inconsistent sizes";
      return false;
    }
    const double delta = region_delta(h);
    const int nv = static_cast<int>(form.qp.q.size());
    const int m0 = static_cast<int>(form.qp.a.rows());
    // Constraint generation: start with the faces that are close at a reference position, add
    // every violated face after a solve, re-solve.
    std::vector<std::vector<char>> use(points.size());
    const bool have_ref = has_plan && ares.x.size() == nv;
    initial_faces(use, have_ref, q0);
    // limit rows persist across re-solves (they were needed at these interval fractions; the
    // limits must hold everywhere, so they stay valid): fewer constraint-generation rounds
    if (lim_rows.size() > static_cast<std::size_t>(4 * horizon * n)) lim_rows.clear();
    for (int round = 0; round < 12; ++round) {
      mpc::SparseQp qp;
      build_round_qp(use, delta, q0, m0, qp);
      const int added_rows = static_cast<int>(qp.a.rows()) - m0;
      const bool solved = opt.qp_solver == "ipm" ? solve_round_ipm(qp, added_rows)
                                                 : solve_round_admm(qp, k, have_ref, added_rows);
      if (!solved) return false;
      bool added = select_violated_faces(use, delta, q0);
      if (opt.limits_between_knots && add_limit_rows(ares.x)) added = true;
      if (!added) {
        store_plan(k, span);
        return true;
      }
    }
    last_detail = "region or limit rows still violated after 12 constraint-generation rounds";
    return false;
  }

  void begin_run(long k_f) {
    k_final = k_f;
    schedule = mpc::SolveSchedule(k_f, horizon, dt, opt.final_solve_below_s, opt.recalc_period_s);
    has_plan = false;
    last_jerk.setZero(n);
    seg = 0;
    switch_seg = -1;
    n_solves = n_failed = outside_samples = 0;
    qp_solves = 0;
    max_exit = 0.0;
    failed = false;
    last_fail_k = -1;
    ares = mpc::AdmmResult{};
    solve_times.clear();
    ipm_iterations.clear();
    lim_rows.clear();
  }

  // Largest depth of q in a chain region (< 0: outside every one by that much) [rad].
  double chain_depth(const JointVector& q) const {
    const Eigen::VectorXd v = q.head(n);
    double best = -std::numeric_limits<double>::infinity();
    for (int r : chain.regions)
      best = std::max(best, set.regions[static_cast<std::size_t>(r)].depth(v));
    return best;
  }
  bool in_chain(const JointVector& q) {
    const double d = chain_depth(q);
    max_exit = std::max(max_exit, -d);
    return d >= -opt.region_tolerance_rad;
  }

  void hold(Command& out) const {
    out.jerk_begin.setZero(n);
    out.jerk_end.setZero(n);
    out.q_ref = goal_qp;
    out.qd_ref.setZero(n);
    out.qdd_ref.setZero(n);
  }

  ControlStatus step_impl(long k, const JointState& x, Command& out) {
    out.jerk_begin.resize(n);  // fixed-capacity vectors: no allocation
    out.jerk_end.resize(n);
    if (failed || x.q.size() != n || !x.q.allFinite() || !x.qd.allFinite() || !x.qdd.allFinite()) {
      failed = true;
      hold(out);
      if (x.q.size() == n && x.q.allFinite()) out.q_ref = x.q;
      return ControlStatus::kFailed;
    }
    if (!in_chain(x.q)) ++outside_samples;
    if (k >= k_final) {
      hold(out);
      return ControlStatus::kFinished;
    }
    if (schedule.due(k)) {
      solve_at(k, x);
      schedule.solved_at(k);
    }
    if (!has_plan) {
      failed = true;
      hold(out);
      out.q_ref = x.q;
      return ControlStatus::kFailed;
    }
    plan.jerk_at(k, out.jerk_begin);
    plan.jerk_at(k + 1, out.jerk_end);
    JointState s = x;
    integrate_linear_jerk(s, out.jerk_begin, out.jerk_end, dt);
    out.q_ref = s.q;
    out.qd_ref = s.qd;
    out.qdd_ref = s.qdd;
    last_jerk = out.jerk_end;
    return ControlStatus::kRunning;
  }

  /// Closed loop on the exact kinematic model; "" when it reaches the goal within the limits,
  /// every QP solved and every sample inside the chain's regions.
  // Dense collision check of the piecewise-linear motion q_last -> q (every
  // check_resolution_rad); records the first configuration of every colliding stretch in `hits`
  // (the first one also in hit_q / hit_t) and goes on. True: something in this piece collides.
  bool dense_hit(Eigen::VectorXd& q_last, const Eigen::VectorXd& q, double t_s, bool force) {
    const double len = (q - q_last).cwiseAbs().maxCoeff();
    const double res = opt.check_resolution_rad;
    if (!force && len < res) return false;
    const int steps = std::max(1, static_cast<int>(std::ceil(len / res)));
    bool any = false;
    for (int i = 1; i <= steps; ++i) {
      const Eigen::VectorXd y = q_last + (q - q_last) * (static_cast<double>(i) / steps);
      ++plan_checks;
      JointVector v = y;
      if (checker.get()->in_collision(v)) {
        any = true;
        if (!in_hit && hits.size() < kMaxHits) {
          if (hits.empty()) {
            hit_q = y;
            hit_t = t_s;
          }
          hits.emplace_back(y, t_s);
        }
        in_hit = true;
        collided = true;
      } else {
        in_hit = false;
      }
    }
    if (!any) trace.push_back(q);
    q_last = q;
    return any;
  }
  std::string hits_text() const {
    return std::to_string(hits.size()) + " colliding stretch(es), the first at t = " + fmt(hit_t) +
           " s inside region(s)" + where_text(hit_q);
  }

  std::string where_text(const Eigen::VectorXd& v) const {
    std::string where;
    const double tol = (opt.use_region_margin ? set.margin_rad : 0.0) + opt.region_tolerance_rad;
    for (int r : chain.regions) {
      const Polytope& p = set.regions[static_cast<std::size_t>(r)];
      if (p.depth(v) >= -tol)
        where += " " + p.name + " (collision fraction bound " + fmt(p.collision_fraction_bound) +
                 ", depth " + fmt(p.depth(v), 3) + " rad)";
    }
    return where.empty() ? " none" : where;
  }

  // The first plan (open loop, 1 kHz, exact FOH integration) checked densely: "" when free.
  std::string check_plan() {
    plan_knots.clear();
    plan_knot_t.clear();
    for (int i = 0; i <= horizon; ++i) {
      plan_knots.push_back(ax.col(i).head(n));
      plan_knot_t.push_back(static_cast<double>(k_final) * dt * i / horizon);
    }
    JointState s = start_state;
    JointVector j0(n), j1(n);
    Eigen::VectorXd q_last = s.q.head(n);
    for (long k = 0; k < k_final; ++k) {
      plan.jerk_at(k, j0);
      plan.jerk_at(k + 1, j1);
      integrate_linear_jerk(s, j0, j1, dt);
      dense_hit(q_last, s.q.head(n), (k + 1) * dt, k + 1 == k_final);
    }
    if (hits.empty()) return "";
    hit_in_plan = true;
    return "the planned motion collides: " + hits_text();
  }

  std::string check(long k_f) {
    live = false;
    begin_run(k_f);
    JointState x = start_state;
    trace.clear();
    hits.clear();
    in_hit = false;
    hit_in_plan = false;
    collided = false;
    check_failure = CheckFailure::kOther;
    const bool dense = checker.get() != nullptr;
    auto collision_first = [&](std::string why) {  // cuts before T_F retries
      return hits.empty()
                 ? why
                 : "the motion collides: " + hits_text() + ": a region contains an obstacle";
    };
    Eigen::VectorXd q_last = x.q.head(n);
    if (dense) {
      JointVector v = x.q;
      ++plan_checks;
      if (checker.get()->in_collision(v)) {
        hit_q = q_last;
        collided = true;
        return "the start is in collision";
      }
      trace.push_back(q_last);
    }
    Command cmd = Command::zeros(n);
    for (long k = 0; k < k_f; ++k) {
      const ControlStatus st = step_impl(k, x, cmd);
      // a failed re-solve plays on the previous plan, which satisfies every constraint to T_F
      // (counted and reported); only "no plan at all" fails here, the rest is checked below
      if (st == ControlStatus::kFailed) {
        // the message then starts "the QP at t = 0 s failed"
        if (hits.empty() && last_fail_k == 0) check_failure = CheckFailure::kFirstQp;
        return collision_first("the QP at t = " + fmt(static_cast<double>(last_fail_k) * dt) +
                               " s failed (" + last_detail + ")");
      }
      if (k == 0 && dense) {  // the planned motion first: one QP instead of the whole loop
        const std::string w = check_plan();
        if (!w.empty()) return w;
        trace.clear();
        trace.push_back(start_state.q.head(n));
      }
      for (int j = 0; j < n; ++j)
        if (std::max(std::abs(cmd.jerk_begin[j]), std::abs(cmd.jerk_end[j])) >
            limits.jerk()[j] * (1 + 1e-9))
          return collision_first("jerk limit of joint " + std::to_string(j + 1) +
                                 " at t = " + fmt(k * dt) + " s");
      integrate_linear_jerk(x, cmd.jerk_begin, cmd.jerk_end, dt);
      const double v = limits.worst_violation(x);
      if (!(v <= 1e-9))
        return collision_first("a limit is exceeded (relative " + fmt(v, 3) +
                               ") at t = " + fmt((k + 1) * dt) + " s");
      if (!in_chain(x.q))
        return collision_first("the motion leaves the chain's regions at t = " + fmt((k + 1) * dt) +
                               " s");
      if (dense) dense_hit(q_last, x.q.head(n), (k + 1) * dt, k + 1 == k_f);
    }
    if (!hits.empty()) return collision_first("");
    // ADMM meets the terminal equality to its tolerance in hat units (h^2 qdd): the position and
    // velocity must be within terminal_tolerance, the acceleration within 100x that
    double term = 0.0, term_a = 0.0;
    for (int j = 0; j < n; ++j) {
      term = std::max({term, std::abs(x.q[j] - goal_qp[j]), std::abs(x.qd[j])});
      term_a = std::max(term_a, std::abs(x.qdd[j]));
    }
    if (!(term <= opt.terminal_tolerance) || !(term_a <= 100 * opt.terminal_tolerance))
      return "misses the goal by " + fmt(term, 3) + " (rad, rad/s), " + fmt(term_a, 3) +
             " rad/s^2 at T_F";
    return "";
  }

  RefineOptions ropt;

  void refine_fail(const std::string& what) const {
    throw TaskError(name + ": refinement failed (" + to_string(rstats.status) + ", " +
                    std::to_string(rstats.cuts) + " cuts, " + std::to_string(rstats.regrown) +
                    " regions regrown, " + std::to_string(rstats.iterations) + " iterations, " +
                    fmt(rstats.elapsed_s(), 3) + " s): " + what);
  }

  // Chain (refined at its segments when refinement is on) and what depends on it.
  void derive_chain() {
    const Eigen::VectorXd s0 = start_state.q.head(n), g0 = goal.head(n);
    if (checker.get() != nullptr && opt.refine) {
      const RefineStatus st =
          refine_chain(*checker.get(), set, *graph, s0, g0, ropt, chain, rstats);
      if (st == RefineStatus::kNoChain && rstats.cuts == 0)
        throw TaskError(name + ": " + chain.message);
      if (st != RefineStatus::kCollisionFree) refine_fail(rstats.message);
    } else {
      chain = graph->shortest_chain(s0, g0);
      if (!chain.found) throw TaskError(name + ": " + chain.message);
    }
    active_faces.assign(set.regions.size(), {});
    for (std::size_t r = 0; r < set.regions.size(); ++r) {
      const Polytope& p = set.regions[r];
      for (int f = 0; f < p.faces(); ++f) {
        int nz = 0, jj = -1;
        for (int j = 0; j < n; ++j)
          if (p.a(f, j) != 0.0) {
            ++nz;
            jj = j;
          }
        const bool limit_face =
            nz == 1 && ((p.a(f, jj) > 0 && p.b(f) >= limits.upper()[jj] - 1e-12) ||
                        (p.a(f, jj) < 0 && p.b(f) >= -limits.lower()[jj] - 1e-12));
        if (!limit_face) active_faces[r].push_back(f);
      }
    }
    std::ostringstream cs;
    cs.precision(6);
    cs << "chain";
    for (int r : chain.regions) {
      const Polytope& p = set.regions[static_cast<std::size_t>(r)];
      cs << " " << p.name << "(faces " << p.faces() << ", collision fraction < "
         << (p.collision_fraction_bound >= 0 ? fmt(p.collision_fraction_bound)
                                             : "uncertified/refined")
         << ")";
    }
    cs << ", chain length " << chain.length_rad << " rad";
    chain_text = cs.str();
    t_stop_go = 0.0;
    for (std::size_t i = 0; i + 1 < chain.waypoints.size(); ++i)
      t_stop_go += sync_time(chain.waypoints[i], chain.waypoints[i + 1]);
  }
  std::string chain_text;

  // Cuts the last collision (hit_q) out of every chain region that may hold it; false when no
  // region could be cut (then rstats says why).
  bool refine_at_hit() {
    ++rstats.iterations;
    const std::string where = (hit_in_plan ? "the planned motion" : "the closed loop") +
                              std::string(" collides: ") + hits_text();
    if (rstats.cuts >= opt.refine_max_cuts) {
      rstats.status = RefineStatus::kCutLimit;
      rstats.message = where + " (max_cuts reached)";
      return false;
    }
    if (rstats.elapsed_s() >= opt.refine_time_limit_s) {
      rstats.status = RefineStatus::kTimeLimit;
      rstats.message = where + " (time limit reached)";
      return false;
    }
    const double tol = (opt.use_region_margin ? set.margin_rad : 0.0) + opt.region_tolerance_rad;
    const Eigen::VectorXd s0 = start_state.q.head(n), g0 = goal.head(n);
    int cut = 0;
    // free plan knots (kept inside when possible)
    std::vector<Eigen::VectorXd> free_knots;
    for (const auto& kq : plan_knots) {
      JointVector v = kq;
      ++rstats.checks;
      if (!checker.get()->in_collision(v)) free_knots.push_back(kq);
    }
    for (const auto& [hq, ht] : hits) {
      if (rstats.cuts >= opt.refine_max_cuts) break;
      cut += cut_hit(hq, free_knots, s0, g0, tol);
    }
    if (cut == 0) {
      rstats.status = RefineStatus::kCannotCut;
      rstats.message = where + ": no chain region holding it could be cut";
      return false;
    }
    rstats.message = where;
    return true;
  }

  // Cuts hit_q out of the chain regions that may hold it; the number of faces added.
  int cut_hit(const Eigen::VectorXd& hq, const std::vector<Eigen::VectorXd>& free_knots,
              const Eigen::VectorXd& s0, const Eigen::VectorXd& g0, double tol) {
    int cut = 0;
    for (std::size_t ci = 0; ci < chain.regions.size(); ++ci) {
      const int r = chain.regions[ci];
      Polytope& p = set.regions[static_cast<std::size_t>(r)];
      if (p.depth(hq) < -tol) continue;
      // free points of r: its seed, its chain waypoints, free plan knots and free samples of the
      // motion at least 0.05 rad from the collision (nearer ones give a cut across the motion)
      std::vector<Eigen::VectorXd> cand{p.seed}, must, keep;
      for (std::size_t w = 0; w < chain.waypoints.size(); ++w)
        if ((w == ci || w == ci + 1) && p.contains(chain.waypoints[w])) {
          cand.push_back(chain.waypoints[w]);
          must.push_back(chain.waypoints[w]);
        }
      if (p.contains(s0)) must.push_back(s0);
      if (p.contains(g0)) must.push_back(g0);
      std::vector<std::pair<double, Eigen::VectorXd>> near;
      for (const auto& kq : free_knots) {
        if (!p.contains(kq)) continue;
        keep.push_back(kq);
        const double d = (kq - hq).cwiseAbs().maxCoeff();
        if (d >= 0.05) near.emplace_back(d, kq);
      }
      for (std::size_t i = 0; i < trace.size(); i += 10)
        if (p.contains(trace[i])) {
          keep.push_back(trace[i]);
          const double d = (trace[i] - hq).cwiseAbs().maxCoeff();
          if (d >= 0.05) near.emplace_back(d, trace[i]);
        }
      std::stable_sort(near.begin(), near.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      for (std::size_t i = 0; i < near.size() && i < 3; ++i) cand.push_back(near[i].second);
      std::vector<const Polytope*> nbs;
      if (ci > 0) nbs.push_back(&set.regions[static_cast<std::size_t>(chain.regions[ci - 1])]);
      if (ci + 1 < chain.regions.size())
        nbs.push_back(&set.regions[static_cast<std::size_t>(chain.regions[ci + 1])]);
      if (cut_region(*checker.get(), p, hq, cand, must, keep, ropt, &rstats.checks, nbs)) {
        ++cut;
        ++rstats.cuts;
        graph->update_region(r);
      }
    }
    return cut;
  }

  // The task's limits, period, start and goal into the controller; throws on an invalid task.
  void take_task(const ControlTask& task) {
    if (task.limits == nullptr) throw TaskError(name + ": the task has no joint limits");
    if (!(task.control_period_s > 0)) throw TaskError(name + ": the control period must be > 0");
    limits = *task.limits;
    n = limits.dof();
    dt = task.control_period_s;
    horizon = opt.horizon;
    if (task.path.size() < 2) throw TaskError(name + ": the path needs a start and a goal");
    goal = task.path.back();
    start_state = task.start;
    if (goal.size() != n || start_state.q.size() != n || !goal.allFinite() ||
        !start_state.q.allFinite())
      throw TaskError(name + ": the start or goal has the wrong number of joints or is not finite");
    if (!limits.contains(goal)) throw TaskError(name + ": the goal is outside the joint limits");
    for (const auto& r : set.regions)
      if (r.dim() != n)
        throw TaskError(name + ": region '" + r.name + "' has dimension " +
                        std::to_string(r.dim()) + " but the robot has " + std::to_string(n) +
                        " joints");
  }

  // Graph and chain (refined at the chain's segments when a checker is set).
  void set_up_chain() {
    qdd_norm = limits.acceleration().head(n).norm();
    rstats = RefineStats{};
    plan_checks = 0;
    ropt = RefineOptions{};
    ropt.resolution_rad = opt.check_resolution_rad;
    ropt.margin_rad = set.margin_rad;
    ropt.interior_margin_rad = opt.interior_margin_rad;
    ropt.max_cuts = opt.refine_max_cuts;
    ropt.time_limit_s = opt.refine_time_limit_s;
    ropt.max_regrow = opt.refine_max_regrow;
    ropt.grow.margin_rad = set.margin_rad;
    ropt.grow.epsilon = 0.05;
    for (const Polytope& p : set.regions)  // the certificate the file's regions were grown with
      if (p.collision_fraction_bound > 0)
        ropt.grow.epsilon = std::min(ropt.grow.epsilon, p.collision_fraction_bound);
    ropt.lower = limits.lower().head(n);
    ropt.upper = limits.upper().head(n);
    graph = std::make_unique<RegionGraph>(set, opt.interior_margin_rad);
    derive_chain();
  }

  // The jerk QP's fixed data (limits, weights, goal) and the ADMM settings.
  void set_up_qp() {
    prob.n_joints = n;
    prob.horizon = horizon;
    prob.x0 = Eigen::VectorXd::Zero(3 * n);
    prob.x_goal = Eigen::VectorXd::Zero(3 * n);
    // A goal on a position limit (MBM box_0001: joint 2 = 1.7628 = its upper limit) makes the
    // bound active at T_F and the terminal equality's last 1e-9 an overshoot past the limit; the
    // QP aims at the goal moved goal_limit_margin_rad inside (far below terminal_tolerance).
    goal_qp = goal;
    for (int j = 0; j < n; ++j) {
      const double lo = limits.lower()[j], hi = limits.upper()[j];
      const double m = std::min(opt.goal_limit_margin_rad, 0.25 * (hi - lo));
      goal_qp[j] = std::clamp(goal[j], lo + m, hi - m);
    }
    prob.x_goal.head(n) = goal_qp.head(n);
    prob.q_min = limits.lower().head(n);
    prob.q_max = limits.upper().head(n);
    prob.qd_max = (1.0 - opt.limit_margin_rel) * limits.velocity().head(n);
    prob.qdd_max = (1.0 - opt.limit_margin_rel) * limits.acceleration().head(n);
    prob.jerk_max = limits.jerk().head(n);
    prob.q_weight = Eigen::MatrixXd::Zero(3, 3 * n);
    for (int j = 0; j < n; ++j)
      for (int c = 0; c < 3; ++c)
        prob.q_weight(c, 3 * j + c) = opt.q_weight[static_cast<std::size_t>(c)];
    prob.r_weight = Eigen::MatrixXd::Constant(n, 1, opt.r_weight);
    prob.u0_fixed = true;
    prob.u0 = Eigen::VectorXd::Zero(n);
    prob.x_ref.resize(0, 0);
    settings = mpc::AdmmSettings{};
    settings.eps_abs = settings.eps_rel = opt.admm_eps;
    settings.max_iter = opt.admm_max_iter;
    settings.polish = opt.admm_polish;
    last_jerk = JointVector::Zero(n);
    plan.u = Eigen::MatrixXd::Zero(n, horizon + 1);
  }

  // The configured final time (or the stop-and-go time's multiple) in control steps.
  long initial_final_steps() const {
    const double t_f = opt.final_time_s > 0 ? opt.final_time_s : opt.time_factor * t_stop_go;
    return std::max<long>(horizon, std::lround(t_f / dt));
  }

  struct FinalTime {
    long k_f;     // the final time in control steps
    int attempt;  // the number of 1.25x lengthenings
  };

  // The first final time whose closed-loop check passes: after a collision the chain is refined,
  // a failing first QP gets more knots, anything else a 1.25x longer T_F. Throws if none passes.
  FinalTime search_final_time() {
    long k_f = initial_final_steps();
    std::string why;
    first_why.clear();
    collided = false;
    long k_tried = k_f;
    int attempt = 0;
    if (!opt.check_closed_loop) return FinalTime{k_f, attempt};
    while (attempt < opt.max_time_attempts) {
      k_tried = k_f;
      why = check(k_f);
      if (why.empty()) break;
      if (first_why.empty()) first_why = why;
      if (collided) {
        // a longer T_F does not take an obstacle out of a region: cut it out, re-derive the
        // chain (refined at its segments) and check again from its own T_F
        if (!opt.refine) break;
        if (!refine_at_hit()) refine_fail(rstats.message);
        derive_chain();
        k_f = initial_final_steps();
        attempt = 0;
        continue;
      }
      if (check_failure == CheckFailure::kFirstQp && horizon < 2 * opt.horizon) {
        // the first QP itself fails (long chains: map 4's 5 regions in 20 knots): more knots
        // before a longer T_F (at most 2x the configured horizon)
        horizon = std::min(2 * opt.horizon, (3 * horizon + 1) / 2);
        prob.horizon = horizon;
        plan.u = Eigen::MatrixXd::Zero(n, horizon + 1);
        continue;
      }
      ++attempt;
      if (attempt < opt.max_time_attempts)
        k_f = static_cast<long>(std::ceil(static_cast<double>(k_f) * 1.25));
    }
    if (!why.empty())
      throw TaskError(
          name + ": " + chain_text + "; no final time passed the closed-loop check (last T_F = " +
          fmt(static_cast<double>(k_tried) * dt) + " s: " + why + ")" +
          (rstats.cuts > 0 ? "; refinement: " + std::to_string(rstats.cuts) + " cuts" : ""));
    return FinalTime{k_f, attempt};
  }

  // The estimated collision fraction of the chain's regions (fresh hit-and-run samples) and the
  // refinement summary into refine_text.
  void summarise_refinement() {
    chain_fraction_max = std::nan("");
    std::string fractions;
    if (checker.get() != nullptr && opt.collision_fraction_samples > 0) {
      chain_fraction_max = 0.0;
      for (int r : chain.regions) {
        const Polytope& p = set.regions[static_cast<std::size_t>(r)];
        const double f =
            estimate_collision_fraction(*checker.get(), p, opt.collision_fraction_samples,
                                        0x5eedULL + static_cast<std::uint64_t>(r));
        if (std::isfinite(f)) chain_fraction_max = std::max(chain_fraction_max, f);
        fractions += " " + p.name + " " + fmt(f, 3);
      }
    }
    if (checker.get() == nullptr) {
      refine_text = "refinement: off (no collision checker)";
      return;
    }
    std::ostringstream rs;
    rs.precision(6);
    rs << "refinement: refine_cuts=" << rstats.cuts << " refine_iterations=" << rstats.iterations
       << " refine_regrown=" << rstats.regrown << " refine_time_s=" << rstats.time_s
       << " refine_checks=" << rstats.checks + plan_checks
       << " chain_collision_fraction_max=" << chain_fraction_max << " (estimated, "
       << opt.collision_fraction_samples << " samples per region:" << fractions << ")";
    if (rstats.cuts > 0) rs << ", last cut for: " << rstats.message;
    refine_text = rs.str();
  }

  void start(const ControlTask& task) {
    started = false;
    take_task(task);
    set_up_chain();
    set_up_qp();
    const FinalTime ft = search_final_time();
    rstats.status = RefineStatus::kCollisionFree;
    rstats.time_s = rstats.elapsed_s();
    summarise_refinement();
    std::ostringstream os;
    os.precision(6);
    os << chain_text << ", stop-and-go " << t_stop_go << " s, T_F = " << ft.k_f * dt << " s ("
       << ft.attempt << " x 1.25" << (first_why.empty() ? "" : ", first check: " + first_why)
       << "), N = " << horizon << "; " << refine_text;
    info = os.str();
    live = true;
    begin_run(ft.k_f);
    started = true;
  }
};

ConvexRegionMpc::ConvexRegionMpc(ConvexMpcOptions options, RegionSet regions, std::string name)
    : impl_(std::make_unique<Impl>()) {
  impl_->opt = options;
  impl_->set = std::move(regions);
  impl_->name = std::move(name);
}

ConvexRegionMpc::~ConvexRegionMpc() = default;

void ConvexRegionMpc::start(const ControlTask& task) { impl_->start(task); }

ControlStatus ConvexRegionMpc::step(double t_s, const JointState& state, Command& out) noexcept {
  Impl& m = *impl_;
  if (!m.started || !std::isfinite(t_s)) {
    m.failed = true;
    return ControlStatus::kFailed;
  }
  try {
    return m.step_impl(std::lround(t_s / m.dt), state, out);
  } catch (...) {  // allocation failure inside the solver
    m.failed = true;
    m.last_detail = "exception in the solver";
    return ControlStatus::kFailed;
  }
}

std::string ConvexRegionMpc::message() const {
  const Impl& m = *impl_;
  std::string s = m.name + ": " + m.info;
  if (!m.started) return s + "; not started";
  s += "; " + std::to_string(m.n_solves) + " re-solves, " + std::to_string(m.n_failed) +
       " failed; solve_time_median_s=" + fmt(nearest_rank(m.solve_times, 0.5, 0.0)) +
       " solve_time_p99_s=" + fmt(nearest_rank(m.solve_times, 0.99, 0.0)) +
       "; samples outside the chain's regions (by > region_tolerance_rad): " +
       std::to_string(m.outside_samples) + ", largest excursion " + fmt(m.max_exit) + " rad";
  if (!m.ipm_iterations.empty()) {
    const auto [lo, hi] = std::minmax_element(m.ipm_iterations.begin(), m.ipm_iterations.end());
    s += "; qp_solver ipm, " + std::to_string(*lo) + "-" + std::to_string(*hi) +
         " iterations per QP, " +
         fmt(m.n_solves > 0 ? static_cast<double>(m.qp_solves) / m.n_solves : 0.0, 3) +
         " QPs per re-solve";
  } else {
    s += "; qp_solver " + m.opt.qp_solver;
  }
  if (m.n_failed > 0)
    s +=
        "; last failed re-solve at t = " + fmt(m.last_fail_k * m.dt) + " s (" + m.last_detail + ")";
  if (m.failed) s += "; failed";
  return s;
}

std::optional<double> ConvexRegionMpc::planned_duration_s() const {
  if (!impl_->started) return std::nullopt;
  return static_cast<double>(impl_->k_final) * impl_->dt;
}

const std::vector<int>& ConvexRegionMpc::chain() const noexcept { return impl_->chain.regions; }
const RegionSet& ConvexRegionMpc::regions() const noexcept { return impl_->set; }
void ConvexRegionMpc::set_collision_check(PluginPtr<CollisionChecker> checker) {
  impl_->checker = std::move(checker);
}
const std::vector<double>& ConvexRegionMpc::solve_times_s() const noexcept {
  return impl_->solve_times;
}

}  // namespace recede::regions
