#pragma once
// Private to the spheres backend: the immutable model a SpheresChecker and its clones share
// (robot frames, spheres, obstacle primitives, near lists, self-pair tables) in double and float
// copies, and the dispatch to the float kernel of an ISA.
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spheres_backend.hpp"
#include "src/sphere_kernel.hpp"

namespace recede::collision::detail {

using Vec = Eigen::Vector3d;

template <class T>
struct Arrays {
  std::vector<T> X_PJ, perm_sign, axis, sphere, sph, box, cyl, cap;  // sphere: link frames
  // Kernel copies in OWNER frames (sphere above stays in link frames for distance()).
  std::vector<T> ksphere, kbound, gbound, gaabb;
  std::vector<T> kcluster;  // 4 per cluster: bound of its spheres (owner frame), -1: no test
  std::vector<T> bvh_box;   // 6 per BVH node (kernel::ModelData::bvh_box)
};

enum class Isa { kPortable, kAvx2, kAvx512 };
// motion_valid: checks with fewer samples run 8-lane blocks only (see there).
inline constexpr long kWideMinSamples = 17;
// The float kernel of an ISA (data: the model's, or a copy with inflated radii).
inline void check_batch(Isa isa, const kernel::ModelData<float>& data, const double* const* qs,
                        int count, bool* out) {
  switch (isa) {
    case Isa::kAvx512:
      return kernel::check_batch_avx512(data, qs, count, out);
    case Isa::kAvx2:
      return kernel::check_batch_avx2(data, qs, count, out);
    case Isa::kPortable:
      break;
  }
  kernel::check_batch_generic(data, qs, count, out);
}
// One block of exactly lanes(isa) configurations with the any-lane exit (see kernel::).
inline unsigned check_block_any(Isa isa, const kernel::ModelData<float>& data,
                                const double* const* qs, unsigned* sure) {
  switch (isa) {
    case Isa::kAvx512:
      return kernel::check_block_any_avx512(data, qs, sure);
    case Isa::kAvx2:
      return kernel::check_block_any_avx2(data, qs, sure);
    case Isa::kPortable:
      break;
  }
  return kernel::check_block_any_generic(data, qs, sure);
}

template <class T>
void push(std::vector<T>& v, std::initializer_list<double> xs) {
  for (double x : xs) v.push_back(static_cast<T>(x));
}

// The model's data (SpheresChecker::Model is this; the construction steps take it by name).
struct SpheresModel {
  RobotModel robot;
  int dof = 0;
  // Shared integer data.
  std::vector<int> dof_index, kind, sphere_begin, self_begin, self_pairs;
  std::vector<int> cluster_begin, cluster_sphere;  // see kernel::ModelData
  std::vector<int> owner, fk_parent, perm;         // see kernel::ModelData
  std::vector<int> group_begin, group, near_begin, near;
  std::vector<int> bvh_begin, bvh_node;  // see kernel::ModelData
  std::vector<int> pair_table, table_dof, table_offset;
  std::vector<double> table_grid;
  std::vector<std::uint8_t> table_cells;
  std::vector<int> sphere_link;                         // link of each global sphere
  std::vector<std::string> sphere_names;                // "link/k"
  std::vector<std::string> obstacle_names;              // scene order
  std::vector<int> sph_obs, box_obs, cyl_obs, cap_obs;  // primitive -> scene obstacle
  Arrays<double> d;
  Arrays<float> f;
  kernel::ModelData<double> md;
  kernel::ModelData<float> mf;
  Isa isa = Isa::kPortable;
  int lanes = kernel::kLanes;  // configurations per float block (kWideLanes with kAvx512)
  bool batched_motion = true;
  bool certify = true;        // interval certificates in motion_valid (no prismatic joint)
  std::vector<double> lever;  // per link: see the constructor (0 for non-moving links)
  // Per self pair: the moving frames whose joints change the pair's distance (bit f).
  std::vector<std::uint64_t> pair_frames;

  explicit SpheresModel(const RobotModel& r) : robot(r) {}

  void add_box(const Pose& X, const Eigen::Vector3d& half, int obstacle) {
    const auto& R = X.R;
    const std::initializer_list<double> v = {X.p.x(), X.p.y(), X.p.z(),  R(0, 0),  R(1, 0),
                                             R(2, 0), R(0, 1), R(1, 1),  R(2, 1),  R(0, 2),
                                             R(1, 2), R(2, 2), half.x(), half.y(), half.z()};
    for (double x : v) d.box.push_back(x), f.box.push_back(static_cast<float>(x));
    box_obs.push_back(obstacle);
  }

  template <class T>
  kernel::ModelData<T> view(const Arrays<T>& a, int num_links) const {
    kernel::ModelData<T> m;
    m.num_links = num_links;
    m.dof = dof;
    m.dof_index = dof_index.data();
    m.kind = kind.data();
    m.owner = owner.data();
    m.fk_parent = fk_parent.data();
    m.X_PJ = a.X_PJ.data();
    m.perm = perm.data();
    m.perm_sign = a.perm_sign.data();
    m.axis = a.axis.data();
    m.sphere_begin = sphere_begin.data();
    m.sphere = a.ksphere.data();
    m.bound = a.kbound.data();
    m.cluster_begin = cluster_begin.data();
    m.cluster_sphere = cluster_sphere.data();
    m.cluster_bound = a.kcluster.data();
    m.group_begin = group_begin.data();
    m.group = group.data();
    m.gbound = a.gbound.data();
    m.gaabb = a.gaabb.data();
    m.near_begin = near_begin.data();
    m.near = near.data();
    m.bvh_begin = bvh_begin.data();
    m.bvh_node = bvh_node.data();
    m.bvh_box = a.bvh_box.data();
    m.pair_table = pair_table.data();
    m.num_tables = static_cast<int>(table_offset.size());
    m.table_dof = table_dof.data();
    m.table_grid = table_grid.data();
    m.table_offset = table_offset.data();
    m.table_cells = table_cells.data();
    m.self_begin = self_begin.data();
    m.self_pairs = self_pairs.data();
    m.num_sph = static_cast<int>(sph_obs.size());
    m.sph = a.sph.data();
    m.num_box = static_cast<int>(box_obs.size());
    m.box = a.box.data();
    m.num_cyl = static_cast<int>(cyl_obs.size());
    m.cyl = a.cyl.data();
    m.num_cap = static_cast<int>(cap_obs.size());
    m.cap = a.cap.data();
    return m;
  }
};

}  // namespace recede::collision::detail

namespace recede::collision {
struct SpheresChecker::Model : detail::SpheresModel {
  using SpheresModel::SpheresModel;
};
}  // namespace recede::collision
