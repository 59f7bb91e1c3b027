// SpheresChecker construction: validates the options, folds the robot's fixed joints into kernel
// frames, lays out each link's spheres (clusters and bounds), lists the self pairs, adds the
// obstacles and near lists, builds the pair tables, lever arms and static verdicts.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include <recede/error.hpp>

#include "near_obstacles.hpp"
#include "obstacle_geometry.hpp"
#include "primitive_distance.hpp"
#include "sphere_bounds.hpp"
#include "spheres_model.hpp"

namespace recede::collision {

namespace {
using detail::Arrays;
using detail::Isa;
using detail::push;
using detail::SpheresModel;
using detail::Vec;

constexpr double kFloatSlack_m = SpheresChecker::kFloatSlack_m;
constexpr double kSnapSlack_m = SpheresChecker::kSnapSlack_m;

void validate_options(const RobotModel& robot, const SpheresOptions& options) {
  const int L = robot.num_links();
  if (L > kernel::kMaxLinks)
    throw ConfigError("spheres backend: robot has " + std::to_string(L) + " links (max " +
                          std::to_string(kernel::kMaxLinks) + ")",
                      {robot.urdf_path().string(), 0, 0});
  if (!(options.padding_m >= 0.0)) throw ConfigError("padding_m must be >= 0", {});
  if (!(options.mesh_voxel_m >= kMinMeshVoxel_m && options.mesh_voxel_m <= 1.0))
    throw ConfigError(
        "mesh_voxel_m must be in [0.001, 1] m, got " + std::to_string(options.mesh_voxel_m), {});
  if (!(options.mesh_slab_m >= 0.0 && options.mesh_slab_m <= 0.1))
    throw ConfigError(
        "mesh_slab_m must be in [0, 0.1] m, got " + std::to_string(options.mesh_slab_m), {});
}

// Each link's sphere set (nullptr: none); *nl = 1 + the last link with spheres. Throws for a
// link with collision geometry but no spheres unless allow_missing_links.
std::vector<const LinkSphereSet*> link_sphere_sets(const RobotModel& robot,
                                                   const SphereModel& spheres,
                                                   const SpheresOptions& options, int* nl) {
  const int L = robot.num_links();
  std::vector<const LinkSphereSet*> per_link(static_cast<std::size_t>(L), nullptr);
  for (const auto& s : spheres.links)
    per_link[static_cast<std::size_t>(robot.link_index(s.link))] = &s;
  int last = -1;
  for (int i = 0; i < L; ++i) {
    const Link& link = robot.links()[static_cast<std::size_t>(i)];
    const auto* set = per_link[static_cast<std::size_t>(i)];
    if (set != nullptr && !set->spheres.empty()) last = i;
    if (!link.collision.empty() && (set == nullptr || set->spheres.empty()) &&
        !options.allow_missing_links)
      throw ConfigError("sphere model " + options.model.string() + " has no spheres for link '" +
                            link.name + "', which has collision geometry (set allow_missing_links)",
                        {options.model.string(), 0, 0}, "links." + link.name);
  }
  *nl = last + 1;
  return per_link;
}

// Kernel frames: a link on a fixed joint is carried by its nearest moving ancestor (owner) or
// by the world (-1); X_OL = its pose in the owner frame. A moving link's joint frame is given
// relative to its parent's owner (X_PJ folded with the parent's X_OL).
struct Frames {
  explicit Frames(int L)
      : X_OL(static_cast<std::size_t>(L)),
        anchor(static_cast<std::size_t>(L), Vec::Zero()),
        reach(static_cast<std::size_t>(L), 0.0),
        X_fold(static_cast<std::size_t>(L)) {}
  std::vector<Pose> X_OL;
  // Reach: the origin of moving frame f stays within reach[f] of the world point anchor[f] for
  // every configuration, inside or outside the limits (revolute joints keep the origin;
  // below a prismatic joint the reach is unbounded).
  std::vector<Vec> anchor;
  std::vector<double> reach;
  std::vector<Pose> X_fold;  // moving links: from fk_parent's frame
  bool snapped = false;      // a rotation entry within 1e-9 of 0/+-1 was rounded (see kSnapSlack_m)
};

// The kernel's joint kind of a link; a revolute joint about +-z gets the exact axis.
int joint_kind(const Link& link, Vec& axis) {
  int kind = kernel::kFixed;
  if (link.parent >= 0 && link.dof_index >= 0) {
    if (link.joint_type == JointType::kPrismatic) {
      kind = kernel::kPrismatic;
    } else if (link.joint_type == JointType::kRevolute) {
      kind = kernel::kRevoluteAxis;
      if (std::abs(std::abs(axis.z()) - 1.0) < 1e-12 && std::abs(axis.x()) < 1e-12 &&
          std::abs(axis.y()) < 1e-12) {
        kind = kernel::kRevoluteZ;
        axis = Vec(0, 0, axis.z() > 0 ? 1.0 : -1.0);
      }
    }
  }
  return kind;
}

// Link i's owner, fk_parent, X_OL and (moving links) folded joint frame, anchor and reach.
// Returns the folded joint frame (identity for fixed links).
Pose fold_link_frame(SpheresModel& m, const Link& link, int i, int kind, Frames& fr) {
  Pose X;  // folded joint frame (moving links only)
  int fkp = -1;
  if (link.parent < 0) {
    m.owner.push_back(-1);
    fr.X_OL[static_cast<std::size_t>(i)] = link.X_PJ;
  } else {
    const int par = link.parent;
    const int po = m.owner[static_cast<std::size_t>(par)];
    const Pose X_OJ = fr.X_OL[static_cast<std::size_t>(par)] * link.X_PJ;
    if (kind == kernel::kFixed) {
      m.owner.push_back(po);
      fr.X_OL[static_cast<std::size_t>(i)] = X_OJ;
    } else {
      m.owner.push_back(i);
      fr.X_OL[static_cast<std::size_t>(i)] = Pose{};
      X = X_OJ;
      fkp = po;
      const auto f = static_cast<std::size_t>(i);
      if (po < 0) {
        fr.anchor[f] = X.p;
      } else {
        fr.anchor[f] = fr.anchor[static_cast<std::size_t>(po)];
        fr.reach[f] = fr.reach[static_cast<std::size_t>(po)] + X.p.norm();
      }
      // A prismatic joint's stroke is bounded only by its limits, and queries outside the
      // limits must stay correct: no pruning below it.
      if (kind == kernel::kPrismatic) fr.reach[f] = std::numeric_limits<double>::infinity();
    }
  }
  m.fk_parent.push_back(fkp);
  fr.X_fold[static_cast<std::size_t>(i)] = X;
  return X;
}

// Is R a signed permutation (column b = sign_b e_{perm_b}, entries within 1e-9)? Else perm =
// -1 and sign = 1. Sets *snapped when an entry was rounded.
void signed_permutation(const Eigen::Matrix3d& R, std::array<int, 3>& perm,
                        std::array<double, 3>& sign, bool* snapped) {
  bool ok = true;
  for (int b = 0; b < 3 && ok; ++b) {
    int row = -1;
    for (int r = 0; r < 3; ++r) {
      const double v = R(r, b);
      if (std::abs(std::abs(v) - 1.0) <= 1e-9) {
        if (row >= 0) ok = false;
        row = r;
        sign[static_cast<std::size_t>(b)] = v > 0 ? 1.0 : -1.0;
      } else if (std::abs(v) > 1e-9) {
        ok = false;
      }
    }
    if (row < 0) ok = false;
    perm[static_cast<std::size_t>(b)] = row;
  }
  if (ok) {
    for (int b = 0; b < 3; ++b)
      for (int r = 0; r < 3; ++r) {
        const double exact =
            r == perm[static_cast<std::size_t>(b)] ? sign[static_cast<std::size_t>(b)] : 0.0;
        if (R(r, b) != exact) *snapped = true;
      }
  } else {
    perm = {-1, -1, -1};
    sign = {1, 1, 1};
  }
}

// The kernel's joint data of one link: folded frame, permutation, axis (double and float).
void push_joint(SpheresModel& m, const Pose& X, int kind, const Vec& axis, bool* snapped) {
  std::array<int, 3> perm = {-1, -1, -1};
  std::array<double, 3> sign = {1, 1, 1};
  if (kind != kernel::kFixed) signed_permutation(X.R, perm, sign, snapped);
  for (int b = 0; b < 3; ++b) m.perm.push_back(perm[static_cast<std::size_t>(b)]);
  const auto& R = X.R;
  const auto& p = X.p;
  auto put_x = [&](auto& a) {
    push(a.X_PJ, {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2),
                  p.x(), p.y(), p.z()});
    push(a.perm_sign, {sign[0], sign[1], sign[2]});
    push(a.axis, {axis.x(), axis.y(), axis.z()});
  };
  put_x(m.d);
  put_x(m.f);
}

// Link i's spheres in cluster order (cluster_runs), each cluster a contiguous run with its
// bound; T = the link's pose in its owner frame. Returns the number of spheres added.
int push_link_clusters(SpheresModel& m, const Link& link, int i, const LinkSphereSet& set,
                       const Pose& T, const SpheresOptions& options) {
  int k = 0;
  const std::vector<std::vector<int>> runs = detail::cluster_runs(
      set.spheres, std::max({options.cluster_spheres, 1,
                             static_cast<int>((set.spheres.size() + 31) / 32)}));  // <= 32 runs
  const bool gate = runs.size() > 1;  // a single cluster is the link bound itself
  for (const auto& run : runs) {
    std::vector<Vec> cs;
    std::vector<double> rs;
    for (int j : run) {
      const auto& s = set.spheres[static_cast<std::size_t>(j)];
      const double r = s.radius_m + options.padding_m;
      const Vec co = T * s.center_L;
      push(m.d.sphere, {s.center_L.x(), s.center_L.y(), s.center_L.z(), r});
      push(m.d.ksphere, {co.x(), co.y(), co.z(), r});
      push(m.f.ksphere, {co.x(), co.y(), co.z(), r + kFloatSlack_m});
      m.sphere_link.push_back(i);
      m.sphere_names.push_back(link.name + "/" + std::to_string(j));
      cs.push_back(s.center_L), rs.push_back(r);
      ++k;
    }
    const Vec cc = detail::ball_centre(cs, rs);
    double cr = 0.0;
    for (std::size_t q = 0; q < cs.size(); ++q) cr = std::max(cr, (cs[q] - cc).norm() + rs[q]);
    const Vec co = T * cc;
    push(m.d.kcluster, {co.x(), co.y(), co.z(), gate ? cr * (1 + 1e-9) + 1e-12 : -1.0});
    push(m.f.kcluster, {co.x(), co.y(), co.z(), gate ? cr * (1 + 1e-6) + 2 * kFloatSlack_m : -1.0});
    m.cluster_sphere.push_back(static_cast<int>(m.sphere_link.size()));
  }
  return k;
}

// The link bound (owner frame) over all its spheres; {0, 0, 0, -1} for a link without any.
void push_link_bound(SpheresModel& m, const LinkSphereSet* set, int k, const Pose& T,
                     const SpheresOptions& options) {
  if (k > 0) {
    std::vector<Vec> cs;
    std::vector<double> rs;
    for (const auto& s : set->spheres) cs.push_back(s.center_L), rs.push_back(s.radius_m);
    const Vec c = detail::ball_centre(cs, rs);
    double br = 0.0;
    for (const auto& s : set->spheres)
      br = std::max(br, (s.center_L - c).norm() + s.radius_m + options.padding_m);
    const Vec co = T * c;
    push(m.d.kbound, {co.x(), co.y(), co.z(), br * (1 + 1e-9) + 1e-12});
    push(m.f.kbound, {co.x(), co.y(), co.z(), br * (1 + 1e-6) + 2 * kFloatSlack_m});
  } else {
    push(m.d.kbound, {0, 0, 0, -1});
    push(m.f.kbound, {0, 0, 0, -1});
  }
}

// Every link's kernel frame, joint and spheres, in link order.
void add_links(SpheresModel& m, const RobotModel& robot,
               const std::vector<const LinkSphereSet*>& per_link, const SpheresOptions& options,
               Frames& fr) {
  m.sphere_begin.push_back(0);
  m.cluster_begin.push_back(0);
  m.cluster_sphere.push_back(0);
  for (int i = 0; i < robot.num_links(); ++i) {
    const Link& link = robot.links()[static_cast<std::size_t>(i)];
    m.dof_index.push_back(link.dof_index);
    Vec axis = link.axis;
    const int kind = joint_kind(link, axis);
    m.kind.push_back(kind);
    const Pose X = fold_link_frame(m, link, i, kind, fr);
    push_joint(m, X, kind, axis, &fr.snapped);
    const auto* set = per_link[static_cast<std::size_t>(i)];
    const Pose& T = fr.X_OL[static_cast<std::size_t>(i)];
    const int k = set != nullptr ? push_link_clusters(m, link, i, *set, T, options) : 0;
    m.cluster_begin.push_back(static_cast<int>(m.cluster_sphere.size()) - 1);
    push_link_bound(m, set, k, T, options);
    m.sphere_begin.push_back(static_cast<int>(m.sphere_link.size()));
  }
}

// Rounding a joint rotation to a signed permutation moves a point by < 1e-9 * (lever arms),
// far below this; the double kernel's radii absorb it (the float kernel has kFloatSlack_m).
void add_snap_slack(SpheresModel& m) {
  for (auto* v : {&m.d.ksphere, &m.d.kbound, &m.d.kcluster})
    for (std::size_t k = 3; k < v->size(); k += 4)
      if ((*v)[k] > 0) (*v)[k] += kSnapSlack_m;
}

// Self-collision pairs, grouped by the later link (checked as soon as it is posed). Returns the
// pairs of two world-fixed links (decided once, by static_hit).
std::vector<std::pair<int, int>> add_self_pairs(SpheresModel& m, const RobotModel& robot,
                                                const SpheresOptions& options) {
  std::vector<std::pair<int, int>> extra;
  for (const auto& [a, b] : options.extra_allowed_pairs) {
    const int ia = robot.link_index(a), ib = robot.link_index(b);
    if (ia < 0 || ib < 0)
      throw ConfigError("extra_allowed_pairs: robot '" + robot.name() + "' has no link '" +
                            (ia < 0 ? a : b) + "'",
                        {options.model.string(), 0, 0});
    extra.emplace_back(std::min(ia, ib), std::max(ia, ib));
  }
  std::vector<std::pair<int, int>> static_pairs;
  m.self_begin.push_back(0);
  for (int b = 0; b < robot.num_links(); ++b) {
    for (int a = 0; a < b && options.self_collision; ++a) {
      const bool sa = m.sphere_begin[a + 1] > m.sphere_begin[a];
      const bool sb = m.sphere_begin[b + 1] > m.sphere_begin[b];
      if (sa && sb && !robot.collision_allowed(a, b) &&
          std::find(extra.begin(), extra.end(), std::make_pair(a, b)) == extra.end()) {
        if (m.owner[static_cast<std::size_t>(a)] < 0 && m.owner[static_cast<std::size_t>(b)] < 0) {
          static_pairs.emplace_back(a, b);  // both world-fixed: decided once, below
          continue;
        }
        m.self_pairs.push_back(a);
        m.self_pairs.push_back(b);
      }
    }
    m.self_begin.push_back(static_cast<int>(m.self_pairs.size() / 2));
  }
  return static_pairs;
}

// Lever arms: a sphere centre carried (directly or through later joints) by moving frame f is
// at most lever[f] from f's origin, which lies on f's joint axis: the chain of joint offsets
// from f to the sphere's frame plus |c| (double radii; configuration independent).
void compute_levers(SpheresModel& m, int nl, const std::vector<Pose>& X_fold) {
  m.lever.assign(static_cast<std::size_t>(nl), 0.0);
  for (int k = 0; k < static_cast<int>(m.sphere_link.size()); ++k) {
    const auto u = 4 * static_cast<std::size_t>(k);
    const double c =
        Vec(m.d.ksphere[u], m.d.ksphere[u + 1], m.d.ksphere[u + 2]).norm() * (1 + 1e-9);
    double chain = 0.0;
    for (int g = m.owner[static_cast<std::size_t>(m.sphere_link[static_cast<std::size_t>(k)])];
         g >= 0; g = m.fk_parent[static_cast<std::size_t>(g)]) {
      auto& l = m.lever[static_cast<std::size_t>(g)];
      l = std::max(l, chain + c);
      chain += X_fold[static_cast<std::size_t>(g)].p.norm() * (1 + 1e-9);
    }
  }
}

// A joint above both links of a pair rotates their difference vector without changing its
// length, so only the frames above one link but not the other move a pair apart or together.
void compute_pair_frames(SpheresModel& m) {
  auto ancestors = [&](int link) {
    std::uint64_t bits = 0;
    for (int g = m.owner[static_cast<std::size_t>(link)]; g >= 0;
         g = m.fk_parent[static_cast<std::size_t>(g)])
      bits |= std::uint64_t{1} << g;
    return bits;
  };
  for (std::size_t p = 0; p < m.self_pairs.size(); p += 2)
    m.pair_frames.push_back(ancestors(m.self_pairs[p]) ^ ancestors(m.self_pairs[p + 1]));
}

// World-fixed spheres against the scene and against each other (static pairs), exactly in
// double; the float flag uses the float radii (which include kFloatSlack_m).
template <class KSphere>
bool static_hit(const SpheresModel& m, const KSphere& ksphere,
                const std::vector<std::pair<int, int>>& static_pairs) {
  auto centre = [&](int k) {
    const auto u = 4 * static_cast<std::size_t>(k);
    return Vec(ksphere[u], ksphere[u + 1], ksphere[u + 2]);
  };
  auto radius = [&](int k) { return double(ksphere[4 * static_cast<std::size_t>(k) + 3]); };
  for (std::size_t k = 0; k < m.sphere_link.size(); ++k) {
    if (m.owner[static_cast<std::size_t>(m.sphere_link[k])] >= 0) continue;
    for (int t = 0; t < 4; ++t) {
      const auto& v = detail::prims(m.d, t);
      for (std::size_t o = 0; o * detail::kStride[t] < v.size(); ++o)
        if (detail::prim_sd(t, &v[o * detail::kStride[t]], centre(static_cast<int>(k))) <=
            radius(static_cast<int>(k)))
          return true;
    }
  }
  for (const auto& [a, b] : static_pairs)
    for (int ka = m.sphere_begin[static_cast<std::size_t>(a)];
         ka < m.sphere_begin[static_cast<std::size_t>(a) + 1]; ++ka)
      for (int kb = m.sphere_begin[static_cast<std::size_t>(b)];
           kb < m.sphere_begin[static_cast<std::size_t>(b) + 1]; ++kb)
        if ((centre(ka) - centre(kb)).norm() <= radius(ka) + radius(kb)) return true;
  return false;
}

Isa select_isa(SpheresOptions::Simd simd) {
  using Simd = SpheresOptions::Simd;
  Isa isa = Isa::kPortable;
  if (simd != Simd::kPortable && kernel::avx2_available()) isa = Isa::kAvx2;
  if (simd == Simd::kAuto && kernel::avx512_available()) isa = Isa::kAvx512;
  return isa;
}
}  // namespace

SpheresChecker::SpheresChecker(const RobotModel& robot, const Scene& scene,
                               const SpheresOptions& options)
    : SpheresChecker(robot, scene, load_sphere_model(options.model), options) {}

SpheresChecker::SpheresChecker(const RobotModel& robot, const Scene& scene,
                               const SphereModel& spheres, const SpheresOptions& options) {
  check_sphere_model(spheres, robot);
  auto m = std::make_shared<Model>(robot);
  m->dof = robot.dof();
  validate_options(robot, options);
  int nl = 0;
  const std::vector<const LinkSphereSet*> per_link = link_sphere_sets(robot, spheres, options, &nl);
  Frames fr(robot.num_links());
  add_links(*m, robot, per_link, options, fr);
  if (fr.snapped) add_snap_slack(*m);
  if (static_cast<int>(m->sphere_link.size()) > kernel::kMaxSpheres)
    throw ConfigError("sphere model has " + std::to_string(m->sphere_link.size()) +
                          " spheres (max " + std::to_string(kernel::kMaxSpheres) + ")",
                      {options.model.string(), 0, 0});
  const std::vector<std::pair<int, int>> static_pairs = add_self_pairs(*m, robot, options);
  detail::add_scene_obstacles(*m, scene, options);
  detail::build_near_lists(*m, nl, fr.anchor, fr.reach, options);
  build_pair_tables(*m, robot, fr.X_fold);
  compute_levers(*m, nl, fr.X_fold);
  compute_pair_frames(*m);
  m->md = m->view(m->d, nl);
  m->mf = m->view(m->f, nl);
  m->mf.sure_margin_m = static_cast<float>(2 * kFloatSlack_m);
  m->md.static_hit = static_hit(*m, m->d.ksphere, static_pairs);
  m->mf.static_hit = static_hit(*m, m->f.ksphere, static_pairs);
  m->isa = select_isa(options.simd);
  m->lanes = m->isa == Isa::kAvx512 ? kernel::kWideLanes : kernel::kLanes;
  pair_inflate_.assign(m->pair_frames.size(), 0.0f);
  m->batched_motion = options.batched_motion;
  m->certify = options.interval_certificates &&
               std::find(m->kind.begin(), m->kind.end(), int(kernel::kPrismatic)) == m->kind.end();
  model_ = std::move(m);
}

SpheresChecker::SpheresChecker(std::shared_ptr<const Model> model)
    : model_(std::move(model)), pair_inflate_(model_->pair_frames.size()) {}
SpheresChecker::~SpheresChecker() = default;

}  // namespace recede::collision
