// Which obstacles each moving frame's link group can reach: group bounds, near lists sorted by
// distance from the frame's anchor, a BVH over long lists, and the group's obstacle AABB.
#include "near_obstacles.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <utility>

#include "primitive_distance.hpp"
#include "sphere_bounds.hpp"

namespace recede::collision::detail {

namespace {
constexpr double kFloatSlack_m = SpheresChecker::kFloatSlack_m;

// Near lists at least this long get a BVH (kernel::ModelData::bvh_begin): below it, the list's
// own gate tests are cheaper than a walk.
constexpr std::size_t kBvhMinObstacles = 16;
constexpr int kBvhLeafSize = 4;

// A BVH over items (their AABBs), leaves of at most kBvhLeafSize: median splits along the
// longest axis of the items' centres. Appends nodes in depth-first order (skip = the absolute
// index of the node after the subtree; leaves: item positions in `order`, offset by base).
struct BvhBuild {
  std::vector<Vec> lo, hi;  // per item
  std::vector<int> order;   // items in leaf order
  std::vector<int> node;    // 3 per node
  std::vector<double> box;  // 6 per node
  int base = 0;             // index of order[0] in the near array
  int first_node = 0;       // index of node[0] in the model's node array
  void build(std::vector<int>& items, std::size_t b, std::size_t e) {
    const std::size_t k = node.size() / 3;
    node.insert(node.end(), {0, 0, 0});
    Vec l = Vec::Constant(std::numeric_limits<double>::infinity()), h = -l;
    Vec cl = l, ch = h;
    for (std::size_t i = b; i < e; ++i) {
      const auto it = static_cast<std::size_t>(items[i]);
      l = l.cwiseMin(lo[it]), h = h.cwiseMax(hi[it]);
      const Vec c = 0.5 * (lo[it] + hi[it]);
      cl = cl.cwiseMin(c), ch = ch.cwiseMax(c);
    }
    const double pad = 1e-6 * (1.0 + std::max(l.cwiseAbs().maxCoeff(), h.cwiseAbs().maxCoeff()));
    box.insert(box.end(),
               {l.x() - pad, l.y() - pad, l.z() - pad, h.x() + pad, h.y() + pad, h.z() + pad});
    if (e - b <= static_cast<std::size_t>(kBvhLeafSize)) {
      node[3 * k + 1] = base + static_cast<int>(order.size());
      for (std::size_t i = b; i < e; ++i) order.push_back(items[i]);
      node[3 * k + 2] = base + static_cast<int>(order.size());
    } else {
      int axis = 0;
      (ch - cl).maxCoeff(&axis);
      const std::size_t mid = b + (e - b) / 2;
      std::nth_element(
          items.begin() + static_cast<std::ptrdiff_t>(b),
          items.begin() + static_cast<std::ptrdiff_t>(mid),
          items.begin() + static_cast<std::ptrdiff_t>(e), [&](int x, int y) {
            const auto ux = static_cast<std::size_t>(x);
            const auto uy = static_cast<std::size_t>(y);
            return lo[ux][axis] + hi[ux][axis] < lo[uy][axis] + hi[uy][axis] ||
                   (lo[ux][axis] + hi[ux][axis] == lo[uy][axis] + hi[uy][axis] && x < y);
          });
      build(items, b, mid);
      build(items, mid, e);
    }
    node[3 * k] = first_node + static_cast<int>(node.size() / 3);
  }
};

// The moving frames' groups: members[f] = the links frame f carries (with spheres), and
// last_of[i] = the frame whose scene test runs at link i (its last member), else -1.
void group_members(const SpheresModel& m, int nl, std::vector<std::vector<int>>& members,
                   std::vector<int>& last_of) {
  members.assign(static_cast<std::size_t>(nl), {});
  for (int i = 0; i < nl; ++i)
    if (m.owner[static_cast<std::size_t>(i)] >= 0 &&
        m.sphere_begin[static_cast<std::size_t>(i) + 1] >
            m.sphere_begin[static_cast<std::size_t>(i)])
      members[static_cast<std::size_t>(m.owner[static_cast<std::size_t>(i)])].push_back(i);
  last_of.assign(static_cast<std::size_t>(nl), -1);
  for (int f = 0; f < nl; ++f)
    if (!members[static_cast<std::size_t>(f)].empty())
      last_of[static_cast<std::size_t>(members[static_cast<std::size_t>(f)].back())] = f;
}

// Group bound of a frame (only when it carries several links, else -1), in the frame, from the
// double (dd) or the float (ff) kernel spheres.
void push_group_bound(SpheresModel& m, const std::vector<int>& mem, Arrays<double>* dd,
                      Arrays<float>* ff) {
  const auto& ks = dd ? dd->ksphere : std::vector<double>();
  std::vector<double> kf;
  if (ff) kf.assign(ff->ksphere.begin(), ff->ksphere.end());
  const std::vector<double>& k = dd ? ks : kf;
  Vec c = Vec::Zero();
  double br = 0;
  {
    std::vector<Vec> cs;
    std::vector<double> rs;
    for (int l : mem)
      for (int q = m.sphere_begin[static_cast<std::size_t>(l)];
           q < m.sphere_begin[static_cast<std::size_t>(l) + 1]; ++q) {
        const auto u = 4 * static_cast<std::size_t>(q);
        cs.emplace_back(k[u], k[u + 1], k[u + 2]);
        rs.push_back(k[u + 3]);
      }
    c = ball_centre(cs, rs);
  }
  for (int l : mem)
    for (int q = m.sphere_begin[static_cast<std::size_t>(l)];
         q < m.sphere_begin[static_cast<std::size_t>(l) + 1]; ++q) {
      const auto u = 4 * static_cast<std::size_t>(q);
      br = std::max(br, (Vec(k[u], k[u + 1], k[u + 2]) - c).norm() + k[u + 3]);
    }
  if (mem.size() < 2)
    br = -1.0;  // singleton: the link bound is the group bound
  else
    br = dd ? br * (1 + 1e-9) + 1e-12 : br * (1 + 1e-6) + kFloatSlack_m;
  if (dd) push(dd->gbound, {c.x(), c.y(), c.z(), br});
  if (ff) push(ff->gbound, {c.x(), c.y(), c.z(), br});
}

// Largest |c| + r over the group's spheres (float radii: the larger).
double group_extent(const SpheresModel& m, const std::vector<int>& g) {
  double extent = 0;
  for (int l : g)
    for (int q = m.sphere_begin[static_cast<std::size_t>(l)];
         q < m.sphere_begin[static_cast<std::size_t>(l) + 1]; ++q) {
      const auto u = 4 * static_cast<std::size_t>(q);
      extent = std::max(extent, Vec(m.d.ksphere[u], m.d.ksphere[u + 1], m.d.ksphere[u + 2]).norm() +
                                    std::max(m.d.ksphere[u + 3], double(m.f.ksphere[u + 3])));
    }
  return extent;
}

// The near list of obstacle kind kt of a group whose anchor is within reach_m of its spheres:
// every primitive of that kind it may touch, nearest to the anchor first (a BVH over long
// lists); lo/hi grow by their AABBs.
void add_near_kind(SpheresModel& m, int kt, const Vec& anchor, double reach_m, Vec& lo, Vec& hi,
                   const SpheresOptions& options) {
  const int t = kt == 4 ? 0 : kt;  // kind 4: z-aligned boxes, from the box array
  const auto& v = prims(m.d, t);
  // Nearest to the anchor first: those the group reaches in more configurations, so a
  // colliding block tends to exit at the first obstacles (verdicts do not depend on it).
  std::vector<std::pair<double, int>> near_kind;
  for (std::size_t o = 0; o * kStride[t] < v.size(); ++o) {
    const double* p = &v[o * kStride[t]];
    if (t == 0 && z_aligned(p) != (kt == 4)) continue;
    const double sd = prim_sd(t, p, anchor);
    if (sd > reach_m * (1 + 1e-9) + 1e-6) continue;
    near_kind.emplace_back(sd, static_cast<int>(o));
    prim_aabb(t, p, lo, hi);
  }
  std::sort(near_kind.begin(), near_kind.end());
  if (options.obstacle_bvh && near_kind.size() >= kBvhMinObstacles) {  // see the kernel
    BvhBuild bvh;
    bvh.base = static_cast<int>(m.near.size());
    bvh.first_node = static_cast<int>(m.bvh_node.size() / 3);
    std::vector<int> items;
    for (const auto& [sd, o] : near_kind) {
      items.push_back(static_cast<int>(bvh.lo.size()));
      Vec l = Vec::Constant(std::numeric_limits<double>::infinity()), h = -l;
      prim_aabb(t, &v[static_cast<std::size_t>(o) * kStride[t]], l, h);
      bvh.lo.push_back(l);
      bvh.hi.push_back(h);
    }
    bvh.build(items, 0, items.size());
    for (const int it : bvh.order) m.near.push_back(near_kind[static_cast<std::size_t>(it)].second);
    m.bvh_node.insert(m.bvh_node.end(), bvh.node.begin(), bvh.node.end());
    for (const double x : bvh.box) {
      m.d.bvh_box.push_back(x);
      m.f.bvh_box.push_back(static_cast<float>(x));
    }
  } else {
    for (const auto& [sd, o] : near_kind) m.near.push_back(o);
  }
  m.near_begin.push_back(static_cast<int>(m.near.size()));
  m.bvh_begin.push_back(static_cast<int>(m.bvh_node.size() / 3));
}

// The group's obstacle AABB, padded (nothing reachable: a box that never passes).
void push_group_aabb(SpheresModel& m, Vec lo, Vec hi) {
  if (!(lo.x() <= hi.x())) lo = hi = Vec::Constant(1e30);  // nothing reachable: never passes
  const double pad = 1e-6 * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()));
  push(m.d.gaabb,
       {lo.x() - pad, lo.y() - pad, lo.z() - pad, hi.x() + pad, hi.y() + pad, hi.z() + pad});
  push(m.f.gaabb,
       {lo.x() - pad, lo.y() - pad, lo.z() - pad, hi.x() + pad, hi.y() + pad, hi.z() + pad});
}
}  // namespace

void build_near_lists(SpheresModel& m, int nl, const std::vector<Vec>& anchor,
                      const std::vector<double>& reach, const SpheresOptions& options) {
  m.group_begin.assign(1, 0);
  m.near_begin.assign(1, 0);
  m.bvh_begin.assign(1, 0);
  std::vector<std::vector<int>> members;
  std::vector<int> last_of;
  group_members(m, nl, members, last_of);
  for (int i = 0; i < nl; ++i) {
    const auto fi = static_cast<std::size_t>(i);
    push_group_bound(m, members[fi], &m.d, nullptr);
    push_group_bound(m, members[fi], nullptr, &m.f);
    // Scene test of a frame's group at the iteration of its last link.
    const int f = last_of[fi];
    Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    if (f >= 0) {
      const auto& g = members[static_cast<std::size_t>(f)];
      m.group.insert(m.group.end(), g.begin(), g.end());
      // (+ kMaxInflation_m: motion_valid's interval certificates inflate the spheres)
      const double reach_m =
          reach[static_cast<std::size_t>(f)] + group_extent(m, g) + kernel::kMaxInflation_m;
      for (int kt = 0; kt < kernel::kNearKinds; ++kt)
        add_near_kind(m, kt, anchor[static_cast<std::size_t>(f)], reach_m, lo, hi, options);
    } else {
      for (int t = 0; t < kernel::kNearKinds; ++t) {
        m.near_begin.push_back(static_cast<int>(m.near.size()));
        m.bvh_begin.push_back(static_cast<int>(m.bvh_node.size() / 3));
      }
    }
    m.group_begin.push_back(static_cast<int>(m.group.size()));
    push_group_aabb(m, lo, hi);
  }
}

}  // namespace recede::collision::detail
