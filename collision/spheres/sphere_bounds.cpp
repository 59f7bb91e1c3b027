// Bounding balls (Badoiu-Clarkson centres) and a link's spheres split into clusters.
#include "sphere_bounds.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <utility>

namespace recede::collision::detail {

Vec ball_centre(const std::vector<Vec>& c, const std::vector<double>& r) {
  Vec x = Vec::Zero();
  for (const Vec& v : c) x += v;
  x /= static_cast<double>(std::max<std::size_t>(c.size(), 1));
  auto radius = [&](const Vec& y, std::size_t* far) {
    double best = -1;
    for (std::size_t k = 0; k < c.size(); ++k) {
      const double e = (c[k] - y).norm() + r[k];
      if (e > best) best = e, *far = k;
    }
    return best;
  };
  Vec best = x;
  std::size_t far = 0;
  double best_r = radius(x, &far);
  for (int it = 1; it < 2000 && c.size() > 1; ++it) {  // far: the farthest sphere from x
    const Vec d = c[far] - x;
    const double n = d.norm();
    const Vec target = n > 1e-12 ? Vec(c[far] + d / n * r[far]) : c[far];
    x += (target - x) / (it + 1.0);
    const double rx = radius(x, &far);
    if (rx < best_r) best_r = rx, best = x;
  }
  return best;
}

// A link's spheres split into runs of at most max_size for the kernel's middle level (a cluster
// bound gates its spheres): recursive halving at the median centre along the widest axis of the
// centres' box, so a run's spheres sit close together. Indices into spheres, in run order.
std::vector<std::vector<int>> cluster_runs(const std::vector<Sphere>& spheres, int max_size) {
  std::vector<std::vector<int>> out;
  std::vector<int> all(spheres.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  if (all.empty()) return out;
  auto split = [&](auto&& self, std::vector<int> idx) -> void {
    if (static_cast<int>(idx.size()) <= max_size) {
      out.push_back(std::move(idx));
      return;
    }
    Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int k : idx) {
      lo = lo.cwiseMin(spheres[static_cast<std::size_t>(k)].center_L);
      hi = hi.cwiseMax(spheres[static_cast<std::size_t>(k)].center_L);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    // Stable, so equal coordinates keep the model's order (deterministic runs).
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
      return spheres[static_cast<std::size_t>(a)].center_L[axis] <
             spheres[static_cast<std::size_t>(b)].center_L[axis];
    });
    const auto mid = idx.begin() + static_cast<std::ptrdiff_t>(idx.size() / 2);
    self(self, std::vector<int>(idx.begin(), mid));
    self(self, std::vector<int>(mid, idx.end()));
  };
  split(split, std::move(all));
  return out;
}

}  // namespace recede::collision::detail
