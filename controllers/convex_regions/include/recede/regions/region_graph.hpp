#pragma once
// The graph of intersecting regions and the shortest region chain from a start to a goal.
// Two regions are connected when a point lies in both with interior_margin_rad to spare: found by
// the small convex QP  min |q - (seed_i + seed_j)/2|^2  s.t.  A_i q <= b_i - m, A_j q <= b_j - m
// (ADMM, recede_qp); a primal-infeasibility certificate (or no convergence) means no edge.
// Shortest path: Dijkstra over the points {start, goal, one point per intersection}; two points
// are adjacent when one region contains both (the straight segment between them stays in that
// convex region), cost = Euclidean distance [rad]. The chain's waypoints are start, the
// intersection points passed, and the goal; segment i lies in region regions[i].
#include <string>
#include <vector>

#include <Eigen/Core>

#include "recede/regions/polytope.hpp"

namespace recede::regions {

struct RegionEdge {
  int i = -1, j = -1;     ///< region indices, i < j
  Eigen::VectorXd point;  ///< in both regions with the interior margin
};

struct RegionChain {
  bool found = false;
  std::vector<int> regions;                ///< region of each segment
  std::vector<Eigen::VectorXd> waypoints;  ///< regions.size() + 1 points: start ... goal
  double length_rad = 0.0;
  std::string message;  ///< why not found
};

class RegionGraph final {
 public:
  /// Tests every pair (F_i + F_j rows, n variables each).
  RegionGraph(const RegionSet& set, double interior_margin_rad = 1e-3);
  const std::vector<RegionEdge>& edges() const noexcept { return edges_; }
  /// Recomputes the edges of region r (after its polytope changed, e.g. a refinement cut);
  /// edges stay sorted by (i, j) as the constructor leaves them.
  void update_region(int r);
  /// Connected components of the region graph (component id per region).
  std::vector<int> components() const;
  /// Chain from `start` to `goal` (both must lie in some region, with tol_rad).
  RegionChain shortest_chain(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                             double tol_rad = 1e-9) const;

 private:
  const RegionSet* set_;
  double margin_rad_ = 1e-3;
  std::vector<RegionEdge> edges_;
};

/// A point in both polytopes with `margin_rad` to spare, near `target`; false when none.
bool intersection_point(const Polytope& p, const Polytope& q, double margin_rad,
                        const Eigen::VectorXd& target, Eigen::VectorXd& out);

}  // namespace recede::regions
