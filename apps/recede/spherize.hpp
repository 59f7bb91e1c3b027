#pragma once
// `recede spherize`: a covering sphere model (per link, link frames, metres) for a URDF.
#include <string>
#include <vector>

namespace recede::cli {

struct SpherizeArgs {
  std::string urdf;
  int spheres = 64;                        ///< total budget over the links with collision geometry
  std::string limits;                      ///< optional limits.yaml (not needed for geometry)
  std::vector<std::string> package_paths;  ///< roots for package:// mesh paths
  std::string out;                         ///< output YAML
  double element_size_m = 0.01;            ///< surface element size used for the fit [m]
  bool by_area = false;  ///< split the budget by surface area instead of the greedy excess rule
  std::string method = "kcentre";  ///< "kcentre" (default) or "cover" (excess-bounded set cover)
  double max_excess_m = 0.005;     ///< cover: target bound on how far spheres stick out [m]
  double grid_m = 0.01;            ///< cover: interior candidate grid spacing (upper bound) [m]
};

/// Writes args.out and prints per-link counts and the max over-approximation. Returns 0.
int spherize(const SpherizeArgs& args);

}  // namespace recede::cli
