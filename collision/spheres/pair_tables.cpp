// Self-pair tables (kernel::ModelData::pair_table). A pair (a, b) qualifies when b's frame
// hangs from a's frame through exactly two revolute joints with finite limits (Panda: link5 vs
// link7 / hand / fingers over q6, q7). Each cell of a grid over the two joints is classified
// from its centre with a Lipschitz bound: moving joint 1 by d moves a sphere centre of b by at
// most (|p_J2| + |c|) d, joint 2 by at most |c| d (distances to the axes), so every gap in the
// cell is within margin of the centre's. Free: every sphere pair's gap (float radii, the larger)
// exceeds the margin; hit: some gap (double radii) is below -margin; else maybe. The grid is
// classified as a quadtree: a block whose centre decides it with the block's margin is filled
// at once (the same argument over a larger box) and passes only its undecided pairs down, so
// only the cells near the free/hit boundary are classified one by one (the same result as one by
// one everywhere, for far fewer evaluations: the tables are a large part of a checker's
// construction).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "spheres_model.hpp"

namespace recede::collision {

namespace {
using detail::SpheresModel;
using detail::Vec;

constexpr double kStep_rad = 0.015;

// Frame `link` turns about a revolute joint with finite, non-empty limits.
bool revolute(const SpheresModel& m, const RobotModel& robot, int link) {
  const int k = m.kind[static_cast<std::size_t>(link)];
  const int dof = m.dof_index[static_cast<std::size_t>(link)];
  return (k == kernel::kRevoluteZ || k == kernel::kRevoluteAxis) && dof >= 0 &&
         std::isfinite(robot.limits().lower()[dof]) && std::isfinite(robot.limits().upper()[dof]) &&
         robot.limits().upper()[dof] > robot.limits().lower()[dof];
}

// m.pair_table: per self pair its table (-1: none); returns the tables' keys (a, frame of b).
std::vector<std::pair<int, int>> assign_pair_tables(SpheresModel& m, const RobotModel& robot) {
  const int np = static_cast<int>(m.self_pairs.size() / 2);
  m.pair_table.assign(static_cast<std::size_t>(np), -1);
  std::vector<std::pair<int, int>> keys;  // (a, frame of b)
  for (int p = 0; p < np; ++p) {
    const int a = m.self_pairs[2 * static_cast<std::size_t>(p)];
    const int b = m.self_pairs[2 * static_cast<std::size_t>(p) + 1];
    const int fa = m.owner[static_cast<std::size_t>(a)], fb = m.owner[static_cast<std::size_t>(b)];
    if (fa < 0 || fb < 0) continue;
    const int j1 = m.fk_parent[static_cast<std::size_t>(fb)];
    if (j1 < 0 || m.fk_parent[static_cast<std::size_t>(j1)] != fa || !revolute(m, robot, j1) ||
        !revolute(m, robot, fb))
      continue;
    auto it = std::find(keys.begin(), keys.end(), std::make_pair(a, fb));
    if (it == keys.end()) {
      if (static_cast<int>(keys.size()) >= kernel::kMaxTables) continue;
      keys.emplace_back(a, fb);
      it = keys.end() - 1;
    }
    m.pair_table[static_cast<std::size_t>(p)] = static_cast<int>(it - keys.begin());
  }
  return keys;
}

// A sphere pair (ka of a, kb of a link b in frame fb) of a table.
struct SpherePair {
  Vec ca;
  int ib;         // index into TableSpheres::cbs
  double hit2;    // surely overlapping when |ca - cb|^2 < hit2 (-1: never)
  double maybe2;  // possibly overlapping when |ca - cb|^2 <= maybe2
  double r_hit, r_free;
};

// The sphere pairs of table t and b's sphere centres (frame fb) with their Lipschitz factors.
struct TableSpheres {
  std::vector<SpherePair> sp;
  std::vector<Vec> cbs;
  std::vector<double> lip_a, lip_b;  // per cb: its Lipschitz factors for joints 1 and 2
};

// The table's grid over joints 1 and 2: n cells of width s from lo.
struct TableGrid {
  double lo1, s1, lo2, s2;
  int n1, n2;
};

TableGrid table_grid(double lo1, double hi1, double lo2, double hi2) {
  const int n1 = std::clamp(static_cast<int>(std::ceil((hi1 - lo1) / kStep_rad)), 1, 1024);
  const int n2 = std::clamp(static_cast<int>(std::ceil((hi2 - lo2) / kStep_rad)), 1, 1024);
  return {lo1, (hi1 - lo1) / n1, lo2, (hi2 - lo2) / n2, n1, n2};
}

TableSpheres table_spheres(const SpheresModel& m, int t, int a, const Pose& X2,
                           const TableGrid& g) {
  const double h1 = 0.5 * g.s1 + 1e-6, h2 = 0.5 * g.s2 + 1e-6;  // + index rounding
  TableSpheres ts;
  for (int p = 0; p < static_cast<int>(m.pair_table.size()); ++p) {
    if (m.pair_table[static_cast<std::size_t>(p)] != t) continue;
    const int b = m.self_pairs[2 * static_cast<std::size_t>(p) + 1];
    for (int kb = m.sphere_begin[static_cast<std::size_t>(b)];
         kb < m.sphere_begin[static_cast<std::size_t>(b) + 1]; ++kb) {
      const auto ub = 4 * static_cast<std::size_t>(kb);
      const Vec cb(m.d.ksphere[ub], m.d.ksphere[ub + 1], m.d.ksphere[ub + 2]);
      ts.cbs.push_back(cb);
      ts.lip_a.push_back(X2.p.norm() + cb.norm());
      ts.lip_b.push_back(cb.norm());
      const double lip = (X2.p.norm() + cb.norm()) * h1 + cb.norm() * h2 + 1e-7;
      for (int ka = m.sphere_begin[static_cast<std::size_t>(a)];
           ka < m.sphere_begin[static_cast<std::size_t>(a) + 1]; ++ka) {
        const auto ua = 4 * static_cast<std::size_t>(ka);
        SpherePair x;
        x.ca = Vec(m.d.ksphere[ua], m.d.ksphere[ua + 1], m.d.ksphere[ua + 2]);
        x.ib = static_cast<int>(ts.cbs.size()) - 1;
        x.r_free = std::max(double(m.f.ksphere[ua + 3]), m.d.ksphere[ua + 3]) +
                   std::max(double(m.f.ksphere[ub + 3]), m.d.ksphere[ub + 3]);
        x.r_hit = m.d.ksphere[ua + 3] + m.d.ksphere[ub + 3];
        x.hit2 = x.r_hit - lip > 0 ? (x.r_hit - lip) * (x.r_hit - lip) : -1.0;
        x.maybe2 = (x.r_free + lip) * (x.r_free + lip);
        ts.sp.push_back(x);
      }
    }
  }
  return ts;
}

// Fills a table's cells (n1 x n2, row-major) by the quadtree described at the top.
class TableClassifier {
 public:
  TableClassifier(const TableSpheres& ts, const TableGrid& g, const Pose& X1, const Vec& ax1,
                  const Pose& X2, const Vec& ax2, std::uint8_t* cells)
      : ts_(ts), g_(g), X1_(X1), ax1_(ax1), X2_(X2), ax2_(ax2), cells_(cells), xb_(ts.cbs.size()) {}

  void run() {
    std::vector<int> all(ts_.sp.size());
    for (std::size_t i = 0; i < ts_.sp.size(); ++i) all[i] = static_cast<int>(i);
    classify(0, g_.n1, 0, g_.n2, all);
  }

 private:
  // b's sphere centres in frame fa at (q1, q2): X1 Rot(ax1, q1) X2 Rot(ax2, q2).
  void place(double q1, double q2) {
    const Eigen::Matrix3d R1 = X1_.R * Eigen::AngleAxisd(q1, ax1_).toRotationMatrix();
    const Eigen::Matrix3d R = R1 * X2_.R * Eigen::AngleAxisd(q2, ax2_).toRotationMatrix();
    const Vec pfb = R1 * X2_.p + X1_.p;
    for (std::size_t k = 0; k < ts_.cbs.size(); ++k) xb_[k] = R * ts_.cbs[k] + pfb;
  }
  // One cell, from its centre (the pairs' thresholds), over the pairs `active`.
  std::uint8_t cell_state(int i1, int i2, const std::vector<int>& active) {
    place(g_.lo1 + (i1 + 0.5) * g_.s1, g_.lo2 + (i2 + 0.5) * g_.s2);
    std::uint8_t cell = kernel::kCellFree;
    for (const int i : active) {
      const SpherePair& x = ts_.sp[static_cast<std::size_t>(i)];
      const double d2 = (x.ca - xb_[static_cast<std::size_t>(x.ib)]).squaredNorm();
      if (d2 < x.hit2) return std::uint8_t{kernel::kCellHit};
      if (d2 <= x.maybe2) cell = kernel::kCellMaybe;
    }
    return cell;
  }
  // A block of cells [a1, b1) x [a2, b2), from its centre with the block's half widths in
  // the Lipschitz margin: every configuration in it free (kCellFree) or surely in collision
  // (kCellHit), else kCellMaybe, with the pairs still undecided over the block in `undecided`
  // (the others are free everywhere in it, so its sub-blocks test only these).
  std::uint8_t block_state(int a1, int b1, int a2, int b2, const std::vector<int>& active,
                           std::vector<int>& undecided) {
    const double H1 = 0.5 * (b1 - a1) * g_.s1 + 1e-6, H2 = 0.5 * (b2 - a2) * g_.s2 + 1e-6;
    place(g_.lo1 + 0.5 * (a1 + b1) * g_.s1, g_.lo2 + 0.5 * (a2 + b2) * g_.s2);
    undecided.clear();
    for (const int i : active) {
      const SpherePair& x = ts_.sp[static_cast<std::size_t>(i)];
      const auto k = static_cast<std::size_t>(x.ib);
      const double lip = ts_.lip_a[k] * H1 + ts_.lip_b[k] * H2 + 1e-7;
      const double d = (x.ca - xb_[k]).norm();
      if (d < x.r_hit - lip) return std::uint8_t{kernel::kCellHit};
      if (d <= x.r_free + lip) undecided.push_back(i);
    }
    return undecided.empty() ? std::uint8_t{kernel::kCellFree} : std::uint8_t{kernel::kCellMaybe};
  }
  void fill(int a1, int b1, int a2, int b2, std::uint8_t v) {
    for (int i1 = a1; i1 < b1; ++i1)
      std::fill(cells_ + static_cast<std::ptrdiff_t>(i1) * g_.n2 + a2,
                cells_ + static_cast<std::ptrdiff_t>(i1) * g_.n2 + b2, v);
  }
  // Quadtree over the grid; single cells by cell_state (the per-cell classification).
  void classify(int a1, int b1, int a2, int b2, const std::vector<int>& active) {
    if (b1 - a1 <= 2 && b2 - a2 <= 2) {
      for (int i1 = a1; i1 < b1; ++i1)
        for (int i2 = a2; i2 < b2; ++i2)
          cells_[static_cast<std::ptrdiff_t>(i1) * g_.n2 + i2] = cell_state(i1, i2, active);
      return;
    }
    std::vector<int> undecided;
    const std::uint8_t v = block_state(a1, b1, a2, b2, active, undecided);
    if (v != kernel::kCellMaybe) return fill(a1, b1, a2, b2, v);
    const int m1 = b1 - a1 > 1 ? (a1 + b1) / 2 : b1, m2 = b2 - a2 > 1 ? (a2 + b2) / 2 : b2;
    classify(a1, m1, a2, m2, undecided);
    if (m2 < b2) classify(a1, m1, m2, b2, undecided);
    if (m1 < b1) {
      classify(m1, b1, a2, m2, undecided);
      if (m2 < b2) classify(m1, b1, m2, b2, undecided);
    }
  }

  const TableSpheres& ts_;
  const TableGrid& g_;
  const Pose& X1_;
  const Vec& ax1_;
  const Pose& X2_;
  const Vec& ax2_;
  std::uint8_t* cells_;
  std::vector<Vec> xb_;  // b's sphere centres at the last place()
};
}  // namespace

void SpheresChecker::build_pair_tables(Model& m, const RobotModel& robot,
                                       const std::vector<Pose>& X_fold) {
  const std::vector<std::pair<int, int>> keys = assign_pair_tables(m, robot);
  for (std::size_t t = 0; t < keys.size(); ++t) {
    const auto [a, fb] = keys[t];
    const int j1 = m.fk_parent[static_cast<std::size_t>(fb)];
    const int d1 = m.dof_index[static_cast<std::size_t>(j1)];
    const int d2 = m.dof_index[static_cast<std::size_t>(fb)];
    const TableGrid g = table_grid(robot.limits().lower()[d1], robot.limits().upper()[d1],
                                   robot.limits().lower()[d2], robot.limits().upper()[d2]);
    const Pose& X2 = X_fold[static_cast<std::size_t>(fb)];
    const TableSpheres ts = table_spheres(m, static_cast<int>(t), a, X2, g);
    const Pose& X1 = X_fold[static_cast<std::size_t>(j1)];
    const Vec ax1 = robot.links()[static_cast<std::size_t>(j1)].axis;
    const Vec ax2 = robot.links()[static_cast<std::size_t>(fb)].axis;
    const auto offset = m.table_cells.size();
    m.table_offset.push_back(static_cast<int>(offset));
    m.table_cells.resize(offset + static_cast<std::size_t>(g.n1) * static_cast<std::size_t>(g.n2));
    TableClassifier(ts, g, X1, ax1, X2, ax2, m.table_cells.data() + offset).run();
    m.table_dof.push_back(d1);
    m.table_dof.push_back(d2);
    detail::push(m.table_grid, {g.lo1, 1.0 / g.s1, g.lo2, 1.0 / g.s2, double(g.n1), double(g.n2)});
  }
}

}  // namespace recede::collision
