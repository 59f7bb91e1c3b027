#include "recede/regions/region_graph.hpp"

#include <algorithm>
#include <limits>
#include <queue>

#include <recede/mpc/admm_qp.hpp>

namespace recede::regions {

bool intersection_point(const Polytope& p, const Polytope& q, double margin_rad,
                        const Eigen::VectorXd& target, Eigen::VectorXd& out) {
  const int n = p.dim();
  if (q.dim() != n || target.size() != n) return false;
  // cheap reject on the axis-aligned bounds implied by the box faces is left to the QP
  const int m = p.faces() + q.faces();
  mpc::SparseQp qp;
  qp.p.resize(n, n);
  qp.p.setIdentity();
  qp.q = -target;
  std::vector<Eigen::Triplet<double>> t;
  for (int r = 0; r < p.faces(); ++r)
    for (int c = 0; c < n; ++c)
      if (p.a(r, c) != 0.0) t.emplace_back(r, c, p.a(r, c));
  for (int r = 0; r < q.faces(); ++r)
    for (int c = 0; c < n; ++c)
      if (q.a(r, c) != 0.0) t.emplace_back(p.faces() + r, c, q.a(r, c));
  qp.a.resize(m, n);
  qp.a.setFromTriplets(t.begin(), t.end());
  qp.l = Eigen::VectorXd::Constant(m, -mpc::kAdmmInfinity);
  qp.u.resize(m);
  qp.u.head(p.faces()) = p.b.array() - margin_rad;
  qp.u.tail(q.faces()) = q.b.array() - margin_rad;
  mpc::AdmmSettings s;
  s.eps_abs = s.eps_rel = 1e-8;
  s.max_iter = 20000;
  s.polish = true;
  mpc::AdmmQpSolver solver;
  if (solver.setup(qp, s) != mpc::AdmmStatus::solved) return false;
  mpc::AdmmResult r;
  if (solver.solve(r) != mpc::AdmmStatus::solved) return false;
  // accept only a point that is in both regions (the margin absorbs ADMM's tolerance)
  if (!p.contains(r.x, 0.0) || !q.contains(r.x, 0.0)) return false;
  out = r.x;
  return true;
}

RegionGraph::RegionGraph(const RegionSet& set, double interior_margin_rad)
    : set_(&set), margin_rad_(interior_margin_rad) {
  const auto& rs = set.regions;
  for (std::size_t i = 0; i < rs.size(); ++i)
    for (std::size_t j = i + 1; j < rs.size(); ++j) {
      Eigen::VectorXd x;
      if (intersection_point(rs[i], rs[j], interior_margin_rad, 0.5 * (rs[i].seed + rs[j].seed), x))
        edges_.push_back({static_cast<int>(i), static_cast<int>(j), x});
    }
}

void RegionGraph::update_region(int r) {
  const auto& rs = set_->regions;
  if (r < 0 || r >= static_cast<int>(rs.size())) return;
  edges_.erase(std::remove_if(edges_.begin(), edges_.end(),
                              [r](const RegionEdge& e) { return e.i == r || e.j == r; }),
               edges_.end());
  for (int k = 0; k < static_cast<int>(rs.size()); ++k) {
    if (k == r) continue;
    const int i = std::min(k, r), j = std::max(k, r);
    Eigen::VectorXd x;
    const auto& pi = rs[static_cast<std::size_t>(i)];
    const auto& pj = rs[static_cast<std::size_t>(j)];
    if (intersection_point(pi, pj, margin_rad_, 0.5 * (pi.seed + pj.seed), x))
      edges_.push_back({i, j, x});
  }
  std::sort(edges_.begin(), edges_.end(), [](const RegionEdge& a, const RegionEdge& b) {
    return a.i < b.i || (a.i == b.i && a.j < b.j);
  });
}

std::vector<int> RegionGraph::components() const {
  const int r = static_cast<int>(set_->regions.size());
  std::vector<int> parent(r);
  for (int i = 0; i < r; ++i) parent[i] = i;
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& e : edges_) parent[find(e.i)] = find(e.j);
  std::vector<int> comp(r);
  for (int i = 0; i < r; ++i) comp[i] = find(i);
  return comp;
}

RegionChain RegionGraph::shortest_chain(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                        double tol_rad) const {
  RegionChain out;
  const auto& rs = set_->regions;
  // nodes: 0 start, 1 goal, 2 + e for edge e; each node lists the regions containing it
  const int v = 2 + static_cast<int>(edges_.size());
  std::vector<std::vector<int>> in(v);
  std::vector<Eigen::VectorXd> pos(v);
  pos[0] = start;
  pos[1] = goal;
  for (int r = 0; r < static_cast<int>(rs.size()); ++r) {
    if (rs[r].dim() != start.size()) {
      out.message = "region '" + rs[r].name + "' has dimension " + std::to_string(rs[r].dim()) +
                    ", the start has " + std::to_string(start.size());
      return out;
    }
    if (rs[r].contains(start, tol_rad)) in[0].push_back(r);
    if (rs[r].contains(goal, tol_rad)) in[1].push_back(r);
  }
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    in[2 + e] = {edges_[e].i, edges_[e].j};
    pos[2 + e] = edges_[e].point;
  }
  if (in[0].empty()) {
    out.message = "the start is in no region";
    return out;
  }
  if (in[1].empty()) {
    out.message = "the goal is in no region";
    return out;
  }
  auto shared = [&](int a, int b) {
    for (int x : in[a])
      if (std::find(in[b].begin(), in[b].end(), x) != in[b].end()) return x;
    return -1;
  };
  std::vector<double> dist(v, std::numeric_limits<double>::infinity());
  std::vector<int> prev(v, -1), via(v, -1);
  std::vector<bool> done(v, false);
  dist[0] = 0.0;
  for (int it = 0; it < v; ++it) {
    int u = -1;
    for (int i = 0; i < v; ++i)
      if (!done[i] && (u < 0 || dist[i] < dist[u])) u = i;
    if (u < 0 || !std::isfinite(dist[u])) break;
    done[u] = true;
    if (u == 1) break;
    for (int w = 0; w < v; ++w) {
      if (done[w]) continue;
      const int r = shared(u, w);
      if (r < 0) continue;
      const double d = dist[u] + (pos[u] - pos[w]).norm();
      if (d < dist[w]) {
        dist[w] = d;
        prev[w] = u;
        via[w] = r;
      }
    }
  }
  if (!std::isfinite(dist[1])) {
    out.message = "no chain of intersecting regions connects the start's region to the goal's (" +
                  std::to_string(rs.size()) + " regions, " + std::to_string(edges_.size()) +
                  " intersections)";
    return out;
  }
  std::vector<int> nodes;
  for (int x = 1; x >= 0; x = prev[x]) nodes.push_back(x);
  std::reverse(nodes.begin(), nodes.end());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    out.waypoints.push_back(pos[nodes[i]]);
    if (i > 0) out.regions.push_back(via[nodes[i]]);
  }
  out.length_rad = dist[1];
  out.found = true;
  return out;
}

}  // namespace recede::regions
