#pragma once
// The spheres backend's hot kernel on plain arrays (no Eigen/FCL types cross this boundary, so the
// AVX2 translation unit cannot cause an ABI mismatch). Data layout: every robot/obstacle record is
// a short run of scalars; configurations are processed in lanes (structure of arrays per link:
// R[9][W], p[3][W]), so each lane loop is a straight SIMD loop.
// Frames: robot spheres in link frames, obstacles in the base frame W; metres, radians.
#include <cstdint>

namespace recede::collision::kernel {

inline constexpr int kMaxLinks = 64;
inline constexpr int kMaxSpheres = 512;
inline constexpr int kLanes = 8;       ///< configurations per block in the AVX2 / portable kernel
inline constexpr int kWideLanes = 16;  ///< configurations per block in the AVX-512 kernel
inline constexpr int kMaxLanes = 16;
inline constexpr int kMaxTables = 16;  ///< self-pair tables (see ModelData::pair_table)
inline constexpr int kMaxClustersPerLink = 64;
inline constexpr int kNearKinds = 5;  ///< obstacle kinds in ModelData::near

enum JointKind : int { kFixed = 0, kRevoluteZ = 1, kRevoluteAxis = 2, kPrismatic = 3 };
enum CellState : std::uint8_t { kCellFree = 0, kCellMaybe = 1, kCellHit = 2 };

/// Views into arrays owned by the backend. Precondition: links in topological order (parents
/// first), num_links <= kMaxLinks, total spheres <= kMaxSpheres.
/// Frames: only links with a moving joint get a frame of their own; a link on a fixed joint uses
/// the frame of its nearest moving ancestor (owner), its spheres and bound expressed there, and
/// links fixed to the root use the world frame (owner -1, their spheres are constant in W, so
/// their scene test is done once by the backend: static_hit).
template <class T>
struct ModelData {
  int num_links = 0;                  ///< forward kinematics runs over links 0..num_links-1 only
  int dof = 0;                        ///< length of every q
  const int* dof_index = nullptr;     ///< per link, -1 if fixed
  const int* kind = nullptr;          ///< JointKind per link
  const int* owner = nullptr;         ///< per link: link whose frame carries it (-1 = world)
  const int* fk_parent = nullptr;     ///< per moving link: owner of its parent (-1 = world)
  const T* X_PJ = nullptr;            ///< 12 per link: R row-major (9), p (3), from fk_parent
  const int* perm = nullptr;          ///< 3 per link: X_PJ.R column b = sign_b e_{perm_b}, or -1
  const T* perm_sign = nullptr;       ///< 3 per link (+-1) when perm[0] >= 0
  const T* axis = nullptr;            ///< 3 per link (kRevoluteZ: axis[2] = +-1 is the sign)
  const int* sphere_begin = nullptr;  ///< num_links + 1 offsets into sphere
  const T* sphere = nullptr;          ///< 4 per sphere: centre in the OWNER frame, radius
  const T* bound = nullptr;           ///< 4 per link: bounding sphere of its spheres (owner frame)
  /// Clusters: link i's spheres are the contiguous runs of clusters cluster_begin[i] ..
  /// cluster_begin[i + 1]; cluster c holds spheres cluster_sphere[c] .. cluster_sphere[c + 1]
  /// and is gated by cluster_bound (4 per cluster, owner frame; radius < 0: no gate, the link's
  /// only cluster). At most kMaxClustersPerLink clusters per link.
  const int* cluster_begin = nullptr;  ///< num_links + 1
  const int* cluster_sphere = nullptr;
  const T* cluster_bound = nullptr;
  const int* self_begin = nullptr;  ///< num_links + 1: pairs whose later link is i
  const int* self_pairs = nullptr;  ///< 2 per pair (link a < link b)
  /// A world-fixed sphere overlaps an obstacle or another world-fixed sphere of a non-allowed
  /// pair (such pairs are not in self_pairs): every configuration collides.
  bool static_hit = false;
  /// Groups: the links one moving frame carries. The scene test of a group runs at the
  /// iteration of its last link i: its links are group[group_begin[i] .. group_begin[i + 1]).
  const int* group_begin = nullptr;  ///< num_links + 1
  const int* group = nullptr;
  const T* gbound = nullptr;  ///< 4 per link f: bound of all spheres frame f carries (frame f)
  const T* gaabb = nullptr;   ///< 6 per link i (lo, hi): world AABB of group i's near obstacles
  /// Obstacles a group can reach at all (distance from a world-fixed anchor of its frame
  /// origin, bounded over every configuration): indices into the primitive arrays below, for
  /// the group of link i and kind t (0 box, 1 cylinder, 2 sphere, 3 capsule, 4 box with
  /// u2 = +-e_z and u0, u1 horizontal, e.g. every MotionBenchMaker box: indices into box):
  /// near[near_begin[kNearKinds i + t] .. near_begin[kNearKinds i + t + 1]).
  const int* near_begin = nullptr;  ///< kNearKinds num_links + 1
  const int* near = nullptr;
  /// Optional BVH per near list (long lists, e.g. a mesh's surface boxes): the nodes of group
  /// i's kind-t list are bvh_begin[kNearKinds i + t] .. bvh_begin[kNearKinds i + t + 1] (empty:
  /// test the list in order), in depth-first order; node k has a world AABB (bvh_box, 6: lo,
  /// hi; it contains every obstacle of its subtree) and bvh_node (3: the node after its
  /// subtree, then its leaf's range of near indices, empty for inner nodes). nullptr: no BVHs.
  const int* bvh_begin = nullptr;
  const int* bvh_node = nullptr;
  const T* bvh_box = nullptr;
  /// Self-pair tables: for link pairs whose relative pose depends on two revolute joints only,
  /// a grid over those joints' limits says per cell whether every configuration in it is free
  /// (kCellFree), surely in collision (kCellHit) or undecided (kCellMaybe: test the spheres).
  /// Per pair: table id or -1. Indices come from the double q, so both kernels agree.
  const int* pair_table = nullptr;
  int num_tables = 0;
  const int* table_dof = nullptr;             ///< 2 per table
  const double* table_grid = nullptr;         ///< 6 per table: lo1, 1/step1, lo2, 1/step2, n1, n2
  const int* table_offset = nullptr;          ///< per table, into table_cells (n1 * n2 each)
  const std::uint8_t* table_cells = nullptr;  ///< row-major [i1][i2]
  int num_sph = 0;
  const T* sph = nullptr;  ///< 4 each: centre, radius
  int num_box = 0;
  const T* box = nullptr;  ///< 15 each: centre, local axes u0 u1 u2 (in W), half extents
  int num_cyl = 0;
  const T* cyl = nullptr;  ///< 8 each: centre, unit axis, radius, half length
  int num_cap = 0;
  const T* cap = nullptr;  ///< 8 each: centre, unit axis, radius, half length of the segment
  /// Added to every robot sphere and bound radius in the obstacle tests [m] (0: the model as
  /// is). When > 0 the pair tables are not used; obstacles were pruned with kMaxInflation_m to
  /// spare, so inflate_m must not exceed it.
  T inflate_m = 0;
  /// Per self pair: added to the pair's radius sum [m] (nullptr: 0); set with inflate_m.
  const T* pair_inflate = nullptr;
  /// check_block_any's sure bits: a lane is surely in collision when a sphere overlaps with its
  /// radius reduced by this [m] (twice the float radii's rounding slack: then the double kernel
  /// finds the same overlap), or a pair table cell says kCellHit. 0: sure = any overlap.
  T sure_margin_m = 0;
};
/// Largest inflate_m the reachability pruning allows for [m].
inline constexpr double kMaxInflation_m = 0.02;

/// One configuration (q: dof values), double precision, exact tests, early exit on the first hit.
bool check_one(const ModelData<double>& m, const double* q) noexcept;
/// count configurations (qs[i] -> dof values), float, kLanes per block; out[i] = in collision.
void check_batch_generic(const ModelData<float>& m, const double* const* qs, int count,
                         bool* out) noexcept;
void check_batch_avx2(const ModelData<float>& m, const double* const* qs, int count,
                      bool* out) noexcept;
/// One block of exactly kLanes configurations (qs[0..kLanes), each dof values; repeat a pointer
/// to pad), float, that stops as soon as any lane collides: returns 0 when every lane is free,
/// else a nonzero lane mask (bit l: lane l in collision; lanes not yet decided at the exit are 0).
/// A lane reported free is free by check_one (float slack, see SpheresChecker::kFloatSlack_m).
/// sure_bits (optional) receives the flagged lanes check_one surely finds in collision too
/// (ModelData::sure_margin_m); other flagged lanes may be float-slack false alarms.
unsigned check_block_any_generic(const ModelData<float>& m, const double* const* qs,
                                 unsigned* sure_bits = nullptr) noexcept;
unsigned check_block_any_avx2(const ModelData<float>& m, const double* const* qs,
                              unsigned* sure_bits = nullptr) noexcept;
/// The AVX-512 builds of the two batched entry points: blocks of kWideLanes configurations
/// (check_block_any_avx512 reads exactly kWideLanes pointers), otherwise the same contract.
void check_batch_avx512(const ModelData<float>& m, const double* const* qs, int count,
                        bool* out) noexcept;
unsigned check_block_any_avx512(const ModelData<float>& m, const double* const* qs,
                                unsigned* sure_bits = nullptr) noexcept;
/// True when this CPU runs the AVX2+FMA kernel (and it was compiled in).
bool avx2_available() noexcept;
/// True when this CPU runs the AVX-512 (F, DQ, VL) kernel (and it was compiled in).
bool avx512_available() noexcept;

}  // namespace recede::collision::kernel
