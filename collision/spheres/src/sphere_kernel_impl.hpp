// The kernel body, included by sphere_kernel_generic.cpp and sphere_kernel_avx2.cpp only. It sits
// in an anonymous namespace so the two instantiations (different -m flags) never merge at link.
// Lanes are GCC/Clang vector types (8 floats: one AVX register, two SSE registers in the portable
// build) or a plain double for the single-configuration path, so every lane operation is SIMD
// by construction, not by the auto-vectoriser's goodwill.
#pragma once
#include <cmath>
#include <cstdint>
#include <type_traits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "sphere_kernel.hpp"

namespace recede::collision::kernel {
namespace {

// The float block width: 8 (AVX2 / SSE2 TUs) or 16 (the AVX-512 TU defines it before including).
#ifndef RECEDE_KERNEL_LANES
#define RECEDE_KERNEL_LANES 8
#endif
inline constexpr int kBlock = RECEDE_KERNEL_LANES;
static_assert(kBlock == 8 || kBlock == 16, "the float kernel runs 8 or 16 lanes");
static_assert(kBlock <= kMaxLanes);
typedef float F8 __attribute__((vector_size(4 * kBlock)));
typedef std::int32_t I8 __attribute__((vector_size(4 * kBlock)));

template <class T>
struct Lanes;
template <>
struct Lanes<double> {  // one configuration, double precision
  using V = double;
  using M = bool;
  static constexpr int kWidth = 1;
  static V splat(double x) { return x; }
  static M le(V a, V b) { return a <= b; }
  static V sel(M m, V a, V b) { return m ? a : b; }
  static M andnot(M a, M b) { return a && !b; }  // a and not b
  static M from_bits(unsigned bits) { return (bits & 1u) != 0; }
  static M none() { return false; }
  static M every() { return true; }
  static bool any(M m) { return m; }
  static bool all(M m) { return m; }
  static V sqrt(V a) { return std::sqrt(a); }
  static V max0(V a) { return a > 0 ? a : 0.0; }
  static V abs(V a) { return std::abs(a); }
  static V load_q(const double* const* qs, int dof) { return qs[0][dof]; }
  static bool load_all_q(const double* const*, int, V*) { return false; }
  static void sincos(V x, V& s, V& c) { s = std::sin(x), c = std::cos(x); }
};
template <>
struct Lanes<float> {  // kBlock configurations, single precision
  using V = F8;
  using M = I8;
  static constexpr int kWidth = kBlock;
  static V splat(float x) { return V{} + x; }
  static M le(V a, V b) { return a <= b; }
  static V sel(M m, V a, V b) { return m ? a : b; }
  static M andnot(M a, M b) { return a & ~b; }  // a and not b
  static M from_bits(unsigned bits) {
    M r;
    for (int l = 0; l < kWidth; ++l) r[l] = ((bits >> l) & 1u) != 0 ? -1 : 0;
    return r;
  }
  static M none() { return M{}; }
  static M every() { return M{} - 1; }
  static bool any(M m) {
#if RECEDE_KERNEL_LANES == 16
    const __m512i x = reinterpret_cast<__m512i>(m);
    return _mm512_test_epi32_mask(x, x) != 0;
#elif defined(__AVX__)
    return _mm256_movemask_ps(reinterpret_cast<__m256>(m)) != 0;
#else
    std::int32_t a = 0;
    for (int l = 0; l < kWidth; ++l) a |= m[l];
    return a != 0;
#endif
  }
  static bool all(M m) {
#if RECEDE_KERNEL_LANES == 16
    const __m512i x = reinterpret_cast<__m512i>(m);
    return _mm512_test_epi32_mask(x, x) == 0xFFFF;
#elif defined(__AVX__)
    return _mm256_movemask_ps(reinterpret_cast<__m256>(m)) == 0xFF;
#else
    std::int32_t a = -1;
    for (int l = 0; l < kWidth; ++l) a &= m[l];
    return a != 0;
#endif
  }
  static V max0(V a) {
#if RECEDE_KERNEL_LANES == 16
    // The maskz forms: GCC 12 warns on the plain ones' _mm512_undefined_ps (a false positive).
    return reinterpret_cast<V>(
        _mm512_maskz_max_ps(0xFFFF, reinterpret_cast<__m512>(a), _mm512_setzero_ps()));
#elif defined(__AVX__)
    return reinterpret_cast<V>(_mm256_max_ps(reinterpret_cast<__m256>(a), _mm256_setzero_ps()));
#else
    return a > 0.0f ? a : V{};
#endif
  }
  static V abs(V a) {  // clears the sign bit (one AND)
    return reinterpret_cast<V>(reinterpret_cast<I8>(a) & 0x7fffffff);
  }
  static V sqrt(V a) {
#if RECEDE_KERNEL_LANES == 16
    return reinterpret_cast<V>(_mm512_maskz_sqrt_ps(0xFFFF, reinterpret_cast<__m512>(a)));
#elif defined(__AVX__)
    return reinterpret_cast<V>(_mm256_sqrt_ps(reinterpret_cast<__m256>(a)));
#elif defined(__SSE2__)
    const __m128 lo = _mm_sqrt_ps(_mm_set_ps(a[3], a[2], a[1], a[0]));
    const __m128 hi = _mm_sqrt_ps(_mm_set_ps(a[7], a[6], a[5], a[4]));
    V r;
    alignas(16) float t[8];
    _mm_store_ps(t, lo);
    _mm_store_ps(t + 4, hi);
    for (int l = 0; l < 8; ++l) r[l] = t[l];
    return r;
#else
    V r;
    for (int l = 0; l < 8; ++l) r[l] = std::sqrt(a[l]);
    return r;
#endif
  }
  static V load_q(const double* const* qs, int dof) {
    V v;
    for (int l = 0; l < kWidth; ++l) v[l] = static_cast<float>(qs[l][dof]);
    return v;
  }
  // Every dof of 8 configurations at once (out[d][lane]); false if dof > 8 (use load_q).
  static bool load_all_q(const double* const* qs, int dof, V* out) {
#if defined(__AVX2__)
    if (dof > 8 || dof < 5) return false;
    __m256 c[8];
    transpose8(qs, dof, c);
#if RECEDE_KERNEL_LANES == 16
    __m256 c_hi[8];
    transpose8(qs + 8, dof, c_hi);
    for (int d = 0; d < dof; ++d)
      out[d] = reinterpret_cast<V>(_mm512_insertf32x8(_mm512_castps256_ps512(c[d]), c_hi[d], 1));
#else
    for (int d = 0; d < dof; ++d) out[d] = reinterpret_cast<V>(c[d]);
#endif
    return true;
#else
    (void)qs, (void)dof, (void)out;
    return false;
#endif
  }
#if defined(__AVX2__)
  // c[d][l] = q[l][d] for 8 configurations (5 <= dof <= 8): rows q[l][0..7] as floats (the tail
  // beyond dof masked, never read), then an 8x8 transpose.
  static void transpose8(const double* const* qs, int dof, __m256* c) {
    const __m256i tail =
        _mm256_setr_epi64x(dof > 4 ? -1 : 0, dof > 5 ? -1 : 0, dof > 6 ? -1 : 0, dof > 7 ? -1 : 0);
    __m256 r[8];
    for (int l = 0; l < 8; ++l) {
      const __m128 lo = _mm256_cvtpd_ps(_mm256_loadu_pd(qs[l]));
      const __m128 hi = _mm256_cvtpd_ps(_mm256_maskload_pd(qs[l] + 4, tail));
      r[l] = _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
    }
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    const __m256 u4 = _mm256_shuffle_ps(t4, t6, 0x44), u5 = _mm256_shuffle_ps(t4, t6, 0xEE);
    const __m256 u6 = _mm256_shuffle_ps(t5, t7, 0x44), u7 = _mm256_shuffle_ps(t5, t7, 0xEE);
    c[0] = _mm256_permute2f128_ps(u0, u4, 0x20), c[1] = _mm256_permute2f128_ps(u1, u5, 0x20);
    c[2] = _mm256_permute2f128_ps(u2, u6, 0x20), c[3] = _mm256_permute2f128_ps(u3, u7, 0x20);
    c[4] = _mm256_permute2f128_ps(u0, u4, 0x31), c[5] = _mm256_permute2f128_ps(u1, u5, 0x31);
    c[6] = _mm256_permute2f128_ps(u2, u6, 0x31), c[7] = _mm256_permute2f128_ps(u3, u7, 0x31);
  }
#endif
  // Cody-Waite reduction to [-pi/4, pi/4], Cephes minimax polynomials (|error| ~1e-7).
  __attribute__((always_inline)) static void sincos(V x, V& s, V& c) {
    const V y = x * 0.63661977236758134f;
    const I8 qi = __builtin_convertvector(y + sel(y >= 0.0f, splat(0.5f), splat(-0.5f)), I8);
    const V j = __builtin_convertvector(qi, V);
    const V r = ((x - j * 1.5703125f) - j * 4.837512969970703125e-4f) - j * 7.549789954891882e-8f;
    const V r2 = r * r;
    const V sr =
        r + r * r2 * (-1.6666654611e-1f + r2 * (8.3321608736e-3f + r2 * -1.9515295891e-4f));
    const V cr =
        1.0f - 0.5f * r2 +
        r2 * r2 *
            (4.166664568298827e-2f + r2 * (-1.388731625493765e-3f + r2 * 2.443315711809948e-5f));
    const I8 swap = (qi & 1) != 0;
    const V ss = swap ? cr : sr, cc = swap ? sr : cr;
    s = ((qi & 2) != 0) ? -ss : ss;
    c = (((qi + 1) & 2) != 0) ? -cc : cc;
  }
};

inline constexpr int kWorld = kMaxLinks;  // scratch frame slot of the world (identity)

template <class T>
struct Scratch {
  using V = typename Lanes<T>::V;
  V R[kMaxLinks + 1][9];  // frames of moving links; slot kWorld = identity
  V P[kMaxLinks + 1][3];
  V B[kMaxLinks][3];                     // world bounding-sphere centres
  V G[kMaxLinks][3];                     // world group-bound centres (moving links)
  typename Lanes<T>::M gate[kMaxLinks];  // link a's bound vs the group bound of frame gate_of[a]
  int gate_of[kMaxLinks];
  typename Lanes<T>::M table_maybe[kMaxTables];
  bool table_done[kMaxTables];
  V S[kMaxSpheres][3];  // world sphere centres (valid once placed[link] or cplaced[cluster])
  V C[kMaxSpheres][3];  // world cluster-bound centres (valid once centred[cluster])
  bool placed[kMaxLinks];
  // Per link, bit (c - cluster_begin[link]): cluster c's spheres placed / its bound centred.
  std::uint64_t cplaced[kMaxLinks];
  std::uint64_t centred[kMaxLinks];
};

template <class T>
using Vt = typename Lanes<T>::V;
template <class T>
using Mt = typename Lanes<T>::M;

template <class T>
inline Vt<T> pos(Vt<T> a) {  // max(a, 0)
  return Lanes<T>::max0(a);
}
template <class T>
inline Vt<T> absv(Vt<T> a) {
  return Lanes<T>::abs(a);
}

// One sphere (centre X, radius r) against one obstacle: the overlap mask. The primitive tests are
// always inlined, as are group_vs and group_vs_kind: everything per obstacle stays in run_block
// (otherwise GCC outlines some of them, which costs instructions in every block).
template <class T>
__attribute__((always_inline)) inline Mt<T> vs_sphere(const Vt<T>* X, T r, const T* o) {
  const Vt<T> dx = X[0] - o[0], dy = X[1] - o[1], dz = X[2] - o[2];
  return Lanes<T>::le(dx * dx + dy * dy + dz * dz, Lanes<T>::splat((r + o[3]) * (r + o[3])));
}
template <class T>
__attribute__((always_inline)) inline Mt<T> vs_box(const Vt<T>* X, T r, const T* o) {
  const Vt<T> dx = X[0] - o[0], dy = X[1] - o[1], dz = X[2] - o[2];
  const Vt<T> a = pos<T>(absv<T>(o[3] * dx + o[4] * dy + o[5] * dz) - o[12]);
  const Vt<T> b = pos<T>(absv<T>(o[6] * dx + o[7] * dy + o[8] * dz) - o[13]);
  const Vt<T> c = pos<T>(absv<T>(o[9] * dx + o[10] * dy + o[11] * dz) - o[14]);
  return Lanes<T>::le(a * a + b * b + c * c, Lanes<T>::splat(r * r));
}
// A box whose u2 is +-e_z and u0, u1 horizontal (the same test with the zero terms dropped).
template <class T>
__attribute__((always_inline)) inline Mt<T> vs_zbox(const Vt<T>* X, T r, const T* o) {
  const Vt<T> dx = X[0] - o[0], dy = X[1] - o[1], dz = X[2] - o[2];
  const Vt<T> a = pos<T>(absv<T>(o[3] * dx + o[4] * dy) - o[12]);
  const Vt<T> b = pos<T>(absv<T>(o[6] * dx + o[7] * dy) - o[13]);
  const Vt<T> c = pos<T>(absv<T>(dz) - o[14]);
  return Lanes<T>::le(a * a + b * b + c * c, Lanes<T>::splat(r * r));
}
template <class T>
__attribute__((always_inline)) inline Mt<T> vs_cylinder(const Vt<T>* X, T r, const T* o) {
  const Vt<T> dx = X[0] - o[0], dy = X[1] - o[1], dz = X[2] - o[2];
  const Vt<T> t = o[3] * dx + o[4] * dy + o[5] * dz;
  const Vt<T> ex = dx - t * o[3], ey = dy - t * o[4], ez = dz - t * o[5];
  const Vt<T> a = pos<T>(Lanes<T>::sqrt(ex * ex + ey * ey + ez * ez) - o[6]);
  const Vt<T> b = pos<T>(absv<T>(t) - o[7]);
  return Lanes<T>::le(a * a + b * b, Lanes<T>::splat(r * r));
}
template <class T>
__attribute__((always_inline)) inline Mt<T> vs_capsule(const Vt<T>* X, T r, const T* o) {
  const Vt<T> dx = X[0] - o[0], dy = X[1] - o[1], dz = X[2] - o[2];
  Vt<T> t = o[3] * dx + o[4] * dy + o[5] * dz;
  const Vt<T> h = Lanes<T>::splat(o[7]);
  t = Lanes<T>::sel(Lanes<T>::le(h, t), h, t);
  t = Lanes<T>::sel(Lanes<T>::le(t, -h), -h, t);
  const Vt<T> ex = dx - t * o[3], ey = dy - t * o[4], ez = dz - t * o[5];
  return Lanes<T>::le(ex * ex + ey * ey + ez * ez, Lanes<T>::splat((r + o[6]) * (r + o[6])));
}

template <class T>
__attribute__((always_inline)) inline Mt<T> sphere_pair(const Vt<T>* X, T ra, const Vt<T>* Y,
                                                        T rb) {
  const Vt<T> dx = X[0] - Y[0], dy = X[1] - Y[1], dz = X[2] - Y[2];
  return Lanes<T>::le(dx * dx + dy * dy + dz * dz, Lanes<T>::splat((ra + rb) * (ra + rb)));
}

// Bounding sphere (centre X, radius r) against the scene's world AABB.
template <class T>
__attribute__((always_inline)) inline Mt<T> vs_aabb(const Vt<T>* X, T r, const T* lo, const T* hi) {
  Vt<T> d2 = Lanes<T>::splat(0);
  for (int a = 0; a < 3; ++a) {
    const Vt<T> e = pos<T>(lo[a] - X[a]) + pos<T>(X[a] - hi[a]);
    d2 = d2 + e * e;
  }
  return Lanes<T>::le(d2, Lanes<T>::splat(r * r));
}

template <class T>
inline int frame_slot(int owner) {
  return owner < 0 ? kWorld : owner;
}

// World centres of cluster c's spheres (once per block, on first use).
template <class T>
inline void place_cluster(const ModelData<T>& m, Scratch<T>& s, int link, int c) {
  const std::uint64_t bit = std::uint64_t{1} << (c - m.cluster_begin[link]);
  if ((s.cplaced[link] & bit) != 0) return;
  s.cplaced[link] |= bit;
  const int f = frame_slot<T>(m.owner[link]);
  const Vt<T>* R = s.R[f];
  const Vt<T>* P = s.P[f];
  for (int k = m.cluster_sphere[c]; k < m.cluster_sphere[c + 1]; ++k) {
    const T* x = m.sphere + 4 * k;
    for (int a = 0; a < 3; ++a)
      s.S[k][a] = R[3 * a] * x[0] + R[3 * a + 1] * x[1] + R[3 * a + 2] * x[2] + P[a];
  }
}

// World centres of every sphere of the link (once per block, on first use).
template <class T>
inline void ensure_placed(const ModelData<T>& m, Scratch<T>& s, int link) {
  if (s.placed[link]) return;
  s.placed[link] = true;
  for (int c = m.cluster_begin[link]; c < m.cluster_begin[link + 1]; ++c)
    place_cluster(m, s, link, c);
}

// World centre of cluster c's bound (once per block, on first use).
template <class T>
inline const Vt<T>* cluster_centre(const ModelData<T>& m, Scratch<T>& s, int link, int c) {
  const std::uint64_t bit = std::uint64_t{1} << (c - m.cluster_begin[link]);
  if ((s.centred[link] & bit) == 0) {
    s.centred[link] |= bit;
    const int f = frame_slot<T>(m.owner[link]);
    const Vt<T>* R = s.R[f];
    const Vt<T>* P = s.P[f];
    const T* x = m.cluster_bound + 4 * c;
    for (int a = 0; a < 3; ++a)
      s.C[c][a] = R[3 * a] * x[0] + R[3 * a + 1] * x[1] + R[3 * a + 2] * x[2] + P[a];
  }
  return s.C[c];
}

// One obstacle against a frame's group of links: the group bound (ng > 1), then each link's
// bound, then its spheres; only lanes that have not hit yet can open a gate.
// kSure: lanes whose sphere overlaps even with its radius reduced by sure_margin_m go to sure
// (re-tested only where a sphere hits, which is rare).
// kAny: returns true as soon as a cluster's spheres hit in some lane (the any-lane exit, at
// cluster granularity: the rest of the group's tests cannot change the answer).
template <class T, Mt<T> (*Test)(const Vt<T>*, T, const T*), bool kSure, bool kAny>
__attribute__((always_inline)) inline bool group_vs(const ModelData<T>& m, Scratch<T>& s, int f,
                                                    const int* g, int ng, const T* d, Mt<T>& hit,
                                                    Mt<T>& sure) {
  using L = Lanes<T>;
  if (ng > 1 && !L::any(L::andnot(Test(s.G[f], m.gbound[4 * f + 3] + m.inflate_m, d), hit)))
    return false;
  for (int j = 0; j < ng; ++j) {
    const int link = g[j];
    if (!L::any(L::andnot(Test(s.B[link], m.bound[4 * link + 3] + m.inflate_m, d), hit))) continue;
    for (int cl = m.cluster_begin[link]; cl < m.cluster_begin[link + 1]; ++cl) {
      const T rc = m.cluster_bound[4 * cl + 3];
      if (rc >= 0 &&
          !L::any(L::andnot(Test(cluster_centre(m, s, link, cl), rc + m.inflate_m, d), hit)))
        continue;
      place_cluster(m, s, link, cl);
      for (int k = m.cluster_sphere[cl]; k < m.cluster_sphere[cl + 1]; ++k) {
        const Mt<T> h = Test(s.S[k], m.sphere[4 * k + 3] + m.inflate_m, d);
        hit = hit | h;
        if constexpr (kSure) {
          const T rs = m.sphere[4 * k + 3] - m.sure_margin_m;
          if (rs > 0 && L::any(h)) sure = sure | Test(s.S[k], rs, d);
        }
      }
      if constexpr (kAny)
        if (L::any(hit)) return true;
    }
  }
  return false;
}

// Group i's near obstacles of kind t: in list order, or through the list's BVH, whose nodes
// are skipped (subtree and all) when no undecided lane's group bound touches their AABB. The
// skipped obstacles are exactly ones group_vs's first gate would reject for those lanes.
template <class T, Mt<T> (*Test)(const Vt<T>*, T, const T*), bool kSure, bool kAny>
__attribute__((always_inline)) inline bool group_vs_kind(const ModelData<T>& m, Scratch<T>& s,
                                                         int i, int f, const int* g, int ng, int t,
                                                         const T* data, int stride, Mt<T>& hit,
                                                         Mt<T>& sure) {
  using L = Lanes<T>;
  const int list = kNearKinds * i + t;
  const int nb = m.near_begin[list], ne = m.near_begin[list + 1];
  if (nb == ne) return false;
  const int b0 = m.bvh_begin != nullptr ? m.bvh_begin[list] : 0;
  const int b1 = m.bvh_begin != nullptr ? m.bvh_begin[list + 1] : 0;
  if (b0 == b1) {
    for (int n = nb; n < ne; ++n)
      if (group_vs<T, Test, kSure, kAny>(m, s, f, g, ng, data + stride * m.near[n], hit, sure))
        return true;
    return false;
  }
  const Vt<T>* C = ng > 1 ? s.G[f] : s.B[g[0]];
  const T r = (ng > 1 ? m.gbound[4 * f + 3] : m.bound[4 * g[0] + 3]) + m.inflate_m;
  for (int k = b0; k < b1;) {
    const T* bb = m.bvh_box + 6 * k;
    const int* nd = m.bvh_node + 3 * k;
    if (!L::any(L::andnot(vs_aabb<T>(C, r, bb, bb + 3), hit))) {
      k = nd[0];  // skip the subtree
      continue;
    }
    for (int n = nd[1]; n < nd[2]; ++n)
      if (group_vs<T, Test, kSure, kAny>(m, s, f, g, ng, data + stride * m.near[n], hit, sure))
        return true;
    ++k;
  }
  return false;
}

// Table t for every lane: marks surely-colliding lanes in hit and sure_mask, returns the
// undecided ones.
template <class T>
__attribute__((always_inline)) inline Mt<T> table_lookup(const ModelData<T>& m,
                                                         const double* const* qs, int t, Mt<T>& hit,
                                                         Mt<T>& sure_mask) {
  const double* g = m.table_grid + 6 * t;
  const int d1 = m.table_dof[2 * t], d2 = m.table_dof[2 * t + 1];
  const int n1 = static_cast<int>(g[4]), n2 = static_cast<int>(g[5]);
  const std::uint8_t* cells = m.table_cells + m.table_offset[t];
  unsigned maybe = 0, sure = 0;
  for (int l = 0; l < Lanes<T>::kWidth; ++l) {
    const double u1 = (qs[l][d1] - g[0]) * g[1], u2 = (qs[l][d2] - g[2]) * g[3];
    std::uint8_t c = kCellMaybe;  // outside the grid (or NaN): test the spheres
    if (u1 >= 0 && u1 < n1 && u2 >= 0 && u2 < n2)
      c = cells[static_cast<int>(u1) * n2 + static_cast<int>(u2)];
    maybe |= static_cast<unsigned>(c == kCellMaybe) << l;
    sure |= static_cast<unsigned>(c == kCellHit) << l;
  }
  hit = hit | Lanes<T>::from_bits(sure);
  sure_mask = sure_mask | Lanes<T>::from_bits(sure);
  return Lanes<T>::from_bits(maybe);
}

// Poses moving link i (its joint frame from the parent's pose, then the joint's motion q) in
// every lane; `qv` holds the block's joint values when have_q. Inlined into run_block.
template <class T>
[[gnu::always_inline]] inline void pose_link(const ModelData<T>& m, Scratch<T>& s, int i, int kind,
                                             const double* const* qs, bool have_q,
                                             const Vt<T>* qv) {
  using L = Lanes<T>;
  using V = Vt<T>;
  const T* X = m.X_PJ + 12 * i;
  V* Ri = s.R[i];
  V* Pi = s.P[i];
  const int par = frame_slot<T>(m.fk_parent[i]);
  const V* Rp = s.R[par];
  const V* Pp = s.P[par];
  const int* pm = m.perm + 3 * i;
  for (int a = 0; a < 3; ++a) {
    V p = Pp[a];
    for (int c = 0; c < 3; ++c)
      if (X[9 + c] != 0) p = p + Rp[3 * a + c] * X[9 + c];
    Pi[a] = p;
  }
  const T* ax = m.axis + 3 * i;
  V q = have_q ? qv[m.dof_index[i]] : L::load_q(qs, m.dof_index[i]);
  if (pm[0] >= 0 && kind == kRevoluteZ) {
    // Signed-permutation joint frame (every Panda joint) times Rz(q): column b of X_PJ.R is
    // sign_b e_{perm_b}, so R = Rp X_PJ.R Rz needs no products with X_PJ.R at all.
    const T* sg = m.perm_sign + 3 * i;
    V sn, cs;
    L::sincos(q * ax[2], sn, cs);
    const V cs0 = cs * sg[0], sn1 = sn * sg[1], cs1 = cs * sg[1], sn0 = sn * sg[0];
    for (int a = 0; a < 3; ++a) {
      const V c0 = Rp[3 * a + pm[0]], c1 = Rp[3 * a + pm[1]], c2 = Rp[3 * a + pm[2]];
      Ri[3 * a] = cs0 * c0 + sn1 * c1;
      Ri[3 * a + 1] = cs1 * c1 - sn0 * c0;
      Ri[3 * a + 2] = sg[2] > 0 ? c2 : -c2;
    }
  } else {
    if (pm[0] >= 0) {  // X_PJ.R is a signed permutation
      const T* sg = m.perm_sign + 3 * i;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) Ri[3 * a + b] = Rp[3 * a + pm[b]] * sg[b];
    } else {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          Ri[3 * a + b] = Rp[3 * a] * X[b] + Rp[3 * a + 1] * X[3 + b] + Rp[3 * a + 2] * X[6 + b];
    }
    if (kind == kPrismatic) {
      for (int a = 0; a < 3; ++a)
        Pi[a] = Pi[a] + (Ri[3 * a] * ax[0] + Ri[3 * a + 1] * ax[1] + Ri[3 * a + 2] * ax[2]) * q;
    } else {
      if (kind == kRevoluteZ) q = q * ax[2];
      V sn, cs;
      L::sincos(q, sn, cs);
      if (kind == kRevoluteZ) {
        for (int a = 0; a < 3; ++a) {
          const V c0 = Ri[3 * a], c1 = Ri[3 * a + 1];
          Ri[3 * a] = cs * c0 + sn * c1;
          Ri[3 * a + 1] = cs * c1 - sn * c0;
        }
      } else {  // Rodrigues: R_J = c I + s [k]x + (1 - c) k k^T; R = R R_J
        const T kx = ax[0], ky = ax[1], kz = ax[2];
        const V v = 1 - cs;
        const V J[9] = {cs + v * (kx * kx),      v * (kx * ky) - sn * kz, v * (kx * kz) + sn * ky,
                        v * (kx * ky) + sn * kz, cs + v * (ky * ky),      v * (ky * kz) - sn * kx,
                        v * (kx * kz) - sn * ky, v * (ky * kz) + sn * kx, cs + v * (kz * kz)};
        for (int a = 0; a < 3; ++a) {
          const V r0 = Ri[3 * a], r1 = Ri[3 * a + 1], r2 = Ri[3 * a + 2];
          for (int b = 0; b < 3; ++b) Ri[3 * a + b] = r0 * J[b] + r1 * J[3 + b] + r2 * J[6 + b];
        }
      }
    }
  }
}

// One block of configurations. Moving links are posed one by one (links on fixed joints reuse
// their owner's frame); each link's spheres are tested against the scene (scene AABB, then the
// link's bounding sphere per obstacle, then its spheres) and against already-posed non-allowed
// links; stops once every lane collides (kAny: once any lane collides, the "is some lane in
// collision" question of a motion check; then the mask is a subset of the colliding lanes).
// kSure: *sure_out receives the lanes found surely in collision (ModelData::sure_margin_m).
template <class T, bool kAny = false, bool kSure = false>
Mt<T> run_block(const ModelData<T>& m, const double* const* qs, Mt<T>* sure_out = nullptr) {
  using L = Lanes<T>;
  using V = Vt<T>;
  Mt<T> sure = L::none();
  auto done = [&](Mt<T> h) {
    if constexpr (kSure) *sure_out = sure;
    return h;
  };
  if (m.static_hit) {
    sure = L::every();
    return done(L::every());
  }
  Scratch<T> s;
  for (int a = 0; a < 9; ++a) s.R[kWorld][a] = L::splat(a % 4 == 0 ? 1 : 0);
  for (int a = 0; a < 3; ++a) s.P[kWorld][a] = L::splat(0);
  Mt<T> hit = L::none();
  for (int t = 0; t < m.num_tables; ++t) s.table_done[t] = false;
  V qv[8];
  const bool have_q = L::load_all_q(qs, m.dof, qv);
  for (int i = 0; i < m.num_links; ++i) {
    s.placed[i] = false;
    s.cplaced[i] = s.centred[i] = 0;
    const int kind = m.kind[i];
    if (kind != kFixed) pose_link<T>(m, s, i, kind, qs, have_q, qv);
    if (kind != kFixed && m.gbound[4 * i + 3] > 0) {
      const T* c = m.gbound + 4 * i;
      for (int a = 0; a < 3; ++a)
        s.G[i][a] =
            s.R[i][3 * a] * c[0] + s.R[i][3 * a + 1] * c[1] + s.R[i][3 * a + 2] * c[2] + s.P[i][a];
    }
    s.gate_of[i] = -1;
    const int sb = m.sphere_begin[i], se = m.sphere_begin[i + 1];
    if (sb == se) continue;
    const int fi = m.owner[i];
    {
      const int f = frame_slot<T>(fi);
      const V* R = s.R[f];
      const V* P = s.P[f];
      const T* c = m.bound + 4 * i;
      for (int a = 0; a < 3; ++a)
        s.B[i][a] = R[3 * a] * c[0] + R[3 * a + 1] * c[1] + R[3 * a + 2] * c[2] + P[a];
    }
    const int gb = m.group_begin[i], ge = m.group_begin[i + 1];
    if (gb < ge) {  // the scene test of frame fi's links (i is the last of them)
      const int* g = m.group + gb;
      const int ng = ge - gb;
      const T* box = m.gaabb + 6 * i;
      const Vt<T>* C = ng > 1 ? s.G[fi] : s.B[i];
      const T r = (ng > 1 ? m.gbound[4 * fi + 3] : m.bound[4 * i + 3]) + m.inflate_m;
      if (L::any(L::andnot(vs_aabb<T>(C, r, box, box + 3), hit))) {
        if (group_vs_kind<T, vs_zbox<T>, kSure, kAny>(m, s, i, fi, g, ng, 4, m.box, 15, hit,
                                                      sure) ||
            group_vs_kind<T, vs_box<T>, kSure, kAny>(m, s, i, fi, g, ng, 0, m.box, 15, hit, sure) ||
            group_vs_kind<T, vs_cylinder<T>, kSure, kAny>(m, s, i, fi, g, ng, 1, m.cyl, 8, hit,
                                                          sure) ||
            group_vs_kind<T, vs_sphere<T>, kSure, kAny>(m, s, i, fi, g, ng, 2, m.sph, 4, hit,
                                                        sure) ||
            group_vs_kind<T, vs_capsule<T>, kSure, kAny>(m, s, i, fi, g, ng, 3, m.cap, 8, hit,
                                                         sure))
          return done(hit);
      }
      if (kAny && L::any(hit)) return done(hit);
    }
    for (int p = m.self_begin[i]; p < m.self_begin[i + 1]; ++p) {
      const int a = m.self_pairs[2 * p], b = m.self_pairs[2 * p + 1];
      // Self pairs grow by the pair's relative motion bound (certificates), not by inflate_m.
      const T pinf = m.pair_inflate != nullptr ? m.pair_inflate[p] : T(0);
      const T rb = m.bound[4 * b + 3] + pinf;
      const int t = m.pair_inflate != nullptr ? -1 : m.pair_table[p];  // tables: exact q only
      if (t >= 0) {  // decided by a table except in undecided lanes
        if (!s.table_done[t]) {
          s.table_done[t] = true;
          s.table_maybe[t] = table_lookup(m, qs, t, hit, sure);
        }
        if (!L::any(L::andnot(s.table_maybe[t], hit))) continue;
      }
      const int fb = m.owner[b];       // >= 0: pairs of two world-fixed links are static
      if (m.gbound[4 * fb + 3] > 0) {  // frame fb carries several links
        if (s.gate_of[a] != fb) {      // a's bound vs all of them, once per block
          s.gate_of[a] = fb;
          s.gate[a] =
              sphere_pair<T>(s.B[a], m.bound[4 * a + 3], s.G[fb], m.gbound[4 * fb + 3] + pinf);
        }
        if (!L::any(L::andnot(s.gate[a], hit))) continue;
      }
      if (!L::any(L::andnot(sphere_pair<T>(s.B[a], m.bound[4 * a + 3], s.B[b], rb), hit))) continue;
      ensure_placed(m, s, a);
      ensure_placed(m, s, b);
      for (int ka = m.sphere_begin[a]; ka < m.sphere_begin[a + 1]; ++ka) {
        const T ra = m.sphere[4 * ka + 3];
        if (!L::any(L::andnot(sphere_pair<T>(s.S[ka], ra, s.B[b], rb), hit)))
          continue;  // this sphere is clear of link b's bounding sphere
        for (int kb = m.sphere_begin[b]; kb < m.sphere_begin[b + 1]; ++kb) {
          const Mt<T> h = sphere_pair<T>(s.S[ka], ra, s.S[kb], m.sphere[4 * kb + 3] + pinf);
          hit = hit | h;
          if constexpr (kSure) {
            const T rs = ra + m.sphere[4 * kb + 3] - 2 * m.sure_margin_m;
            if (rs > 0 && L::any(h)) sure = sure | sphere_pair<T>(s.S[ka], rs, s.S[kb], T(0));
          }
        }
      }
      if (kAny && L::any(hit)) return done(hit);
    }
    if (kAny ? L::any(hit) : L::all(hit)) return done(hit);
  }
  return done(hit);
}

inline void run_batch(const ModelData<float>& m, const double* const* qs, int count, bool* out) {
  for (int base = 0; base < count; base += kBlock) {
    const double* lane_q[kBlock];
    for (int l = 0; l < kBlock; ++l) lane_q[l] = qs[base + l < count ? base + l : count - 1];
    const I8 hit = run_block<float>(m, lane_q);
    for (int l = 0; l < kBlock && base + l < count; ++l) out[base + l] = hit[l] != 0;
  }
}

// One block of exactly kBlock configurations with the any-lane exit: bit l set = lane l flagged
// (0 = every lane free; nonzero = at least one lane in collision, not necessarily all of them).
// sure_bits (optional): the flagged lanes surely in collision.
inline unsigned run_block_any(const ModelData<float>& m, const double* const* qs,
                              unsigned* sure_bits) {
  I8 sure{};
  const I8 hit = sure_bits != nullptr ? run_block<float, true, true>(m, qs, &sure)
                                      : run_block<float, true>(m, qs);
  unsigned bits = 0, sbits = 0;
  for (int l = 0; l < kBlock; ++l) {
    bits |= static_cast<unsigned>(hit[l] != 0) << l;
    sbits |= static_cast<unsigned>(sure[l] != 0) << l;
  }
  if (sure_bits != nullptr) *sure_bits = sbits & bits;
  return bits;
}

}  // namespace
}  // namespace recede::collision::kernel
