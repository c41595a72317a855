// The multipole method of the particles' FMM (fmm.hpp states it): the dual traversal, the
// passes up and down the trees with their translations, the leaves' L2P and P2P, and fmm(), which
// runs them for one tree at one set of targets (fmm_method.hpp). The front end that splits an
// evaluation into trees is fmm_evaluator.cpp; the kept source trees are fmm_sources.cpp.
#include "swirl/aero/fmm.hpp"

#include "fmm_expansions.hpp"
#include "fmm_method.hpp"
#include "fmm_tree.hpp"
#include "swirl/aero/kernels.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <vector>

namespace swirl::aero {

namespace {

using fmm_detail::BigVector;
using fmm_detail::build_clusters;
using fmm_detail::Cluster;
using fmm_detail::Clusters;
using fmm_detail::first_wide_level;
using fmm_detail::kTaskClusters;
using fmm_detail::Points;

using fmm_detail::Indices;
using fmm_detail::kBatch;
using fmm_detail::Lanes;
using fmm_detail::Shift;
using fmm_detail::seconds_since;
using fmm_detail::source_tree;
using fmm_detail::Sources;
using fmm_detail::SourceTree;

// ---- the evaluation ---------------------------------------------------------------------------------

struct Targets {
  // the targets' tree and their coordinates in tree order: their own, or the source tree's when
  // the targets are the sources (the wake's own velocities)
  Clusters own;
  BigVector<double> own_x, own_y, own_z;
  const Clusters* C = nullptr;
  std::span<const double> x, y, z;
  BigVector<double> L;                         // 3 nt per cluster of the top levels: locals (downward_and_leaves)
  std::vector<std::vector<std::int32_t>> m2l, p2p;  // per target cluster
  std::vector<char> has_local;                 // the cluster or an ancestor receives an M2L
  std::size_t n_m2l = 0, n_p2p = 0;
  double p2p_interactions = 0.0;
  Targets() = default;
  Targets(const Targets&) = delete;  // C and the spans may point into this object
  Targets& operator=(const Targets&) = delete;
};

// The dual tree traversal. It writes each target cluster's lists in a fixed order: run serially
// from the roots down to the first level of kTaskClusters target clusters or more, where each
// pair is deferred to its target; then each such target's subtree, from its deferred pairs in
// order, in parallel. Every pair below a deferred target comes from that target's pairs, and
// only its task writes the lists of its subtree, so the lists are those of one serial traversal.
struct Traversal {
  Targets& T;
  const Sources& S;
  double theta2, small_pair;
  int defer_level = std::numeric_limits<int>::max();
  std::vector<std::vector<std::int32_t>>* deferred = nullptr;  // per target cluster
  std::size_t n_m2l = 0, n_p2p = 0;
  double p2p_interactions = 0.0;  // a sum of integers: exact, whatever the order
  void pair(std::int32_t t, std::int32_t s) {
    if (T.C->level[static_cast<std::size_t>(t)] >= defer_level) {
      (*deferred)[static_cast<std::size_t>(t)].push_back(s);
      return;
    }
    const Cluster& ct = T.C->cl[static_cast<std::size_t>(t)];
    const Cluster& cs = S.C.cl[static_cast<std::size_t>(s)];
    const double dx = ct.c[0] - cs.c[0], dy = ct.c[1] - cs.c[1], dz = ct.c[2] - cs.c[2];
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double rt = std::sqrt(ct.R2), rs = std::sqrt(cs.R2);
    bool far = (rt + rs) * (rt + rs) < theta2 * d2;
    if (far && S.d4[static_cast<std::size_t>(s)] > 0.0) {
      const double gap = std::sqrt(d2) - rt - rs;
      far = 1.875 * S.d4[static_cast<std::size_t>(s)] <= 1e-5 * gap * gap * gap * gap;
    }
    const double work = static_cast<double>(ct.size()) * cs.size();
    if (ct.leaf() && (cs.leaf() || (far && work < small_pair))) {
      if (far && work >= small_pair) {
        T.m2l[static_cast<std::size_t>(t)].push_back(s);
        ++n_m2l;
      } else {
        T.p2p[static_cast<std::size_t>(t)].push_back(s);
        ++n_p2p;
        p2p_interactions += work;
      }
      return;
    }
    if (far) {
      T.m2l[static_cast<std::size_t>(t)].push_back(s);
      ++n_m2l;
      return;
    }
    if (!cs.leaf() && (ct.leaf() || cs.R2 >= ct.R2)) {
      for (int q = 0; q < cs.nchild; ++q) pair(t, cs.first_child + q);
    } else {
      for (int q = 0; q < ct.nchild; ++q) pair(ct.first_child + q, s);
    }
  }
};

void traverse(Targets& T, const Sources& S, double theta2, double small_pair) {
  const auto [wide, wide_end] = first_wide_level(*T.C);
  const int level = wide < T.C->cl.size() ? T.C->level[wide] : std::numeric_limits<int>::max();
  std::vector<std::vector<std::int32_t>> deferred(wide < T.C->cl.size() ? T.C->cl.size() : 0);
  Traversal top{T, S, theta2, small_pair, level, &deferred};
  top.pair(0, 0);
  T.n_m2l = top.n_m2l;
  T.n_p2p = top.n_p2p;
  T.p2p_interactions = top.p2p_interactions;
  if (deferred.empty()) return;
  std::vector<std::int32_t> roots;
  for (std::size_t k = 0; k < deferred.size(); ++k)
    if (!deferred[k].empty()) roots.push_back(static_cast<std::int32_t>(k));
  // each task's counts, added in the tasks' order (the traversal itself runs on a local object:
  // counters of neighbouring tasks would share cache lines)
  struct Counts {
    std::size_t m2l = 0, p2p = 0;
    double interactions = 0.0;
  };
  std::vector<Counts> parts(roots.size());
  const long nr = static_cast<long>(roots.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (long q = 0; q < nr; ++q) {
    const std::int32_t t = roots[static_cast<std::size_t>(q)];
    Traversal sub{T, S, theta2, small_pair};
    for (std::int32_t s : deferred[static_cast<std::size_t>(t)]) sub.pair(t, s);
    parts[static_cast<std::size_t>(q)] = {sub.n_m2l, sub.n_p2p, sub.p2p_interactions};
  }
  for (const Counts& p : parts) {
    T.n_m2l += p.m2l;
    T.n_p2p += p.p2p;
    T.p2p_interactions += p.interactions;
  }
}

// The translations along a tree, row by row: M2M (ByHi) adds to each parent coefficient hi the
// sum over lo <= hi of C(hi, lo) d^(hi - lo) times the child's lo; L2L adds to each child
// coefficient lo the sum over hi >= lo of the same times the parent's hi. Each row is summed in
// registers and added once (adding every term into memory chained read-modify-writes).
template <bool ByHi>
void shift_rows(const Indices& I, const double* pw, const double* src, double* dst) {
  const std::size_t nt = static_cast<std::size_t>(I.nt);
  const std::vector<int>& start = ByHi ? I.shift_hi_start : I.shift_lo_start;
  const std::vector<Shift>& shifts = ByHi ? I.shift : I.shift_lo;
  for (std::size_t out = 0; out < nt; ++out) {
    double a0 = 0.0, a1 = 0.0, a2 = 0.0;
    for (int e = start[out]; e < start[out + 1]; ++e) {
      const Shift& sh = shifts[static_cast<std::size_t>(e)];
      const double w = sh.coef * pw[static_cast<std::size_t>(sh.diff)];
      const std::size_t in = static_cast<std::size_t>(ByHi ? sh.lo : sh.hi);
      a0 += w * src[in];
      a1 += w * src[nt + in];
      a2 += w * src[2 * nt + in];
    }
    dst[out] += a0;
    dst[nt + out] += a1;
    dst[2 * nt + out] += a2;
  }
}

void upward(const Indices& I, Sources& S) {
  const std::size_t nt = static_cast<std::size_t>(I.nt);
  S.M.resize(3 * nt * S.C.cl.size());  // unset: P2M writes every leaf's, M2M zeroes its parents' first
  const long nc = static_cast<long>(S.C.cl.size());
  // P2M at the leaves: the particles eight at a time, one per SIMD lane (their powers d^k by the
  // recurrence, the multipoles summed lane by lane), the lanes added in a fixed order at the end
#pragma omp parallel
  {
    constexpr int B = kBatch;
    std::vector<double> store(4 * nt * B + B);
    double* base = store.data();
    while (reinterpret_cast<std::uintptr_t>(base) % 64 != 0) ++base;
    Lanes* P = reinterpret_cast<Lanes*>(base);
    Lanes* A = P + nt;  // 3 nt: the three components' sums, lane by lane
#pragma omp for schedule(dynamic, 4)
    for (long k = 0; k < nc; ++k) {
      const Cluster& c = S.C.cl[static_cast<std::size_t>(k)];
      if (!c.leaf()) continue;
      for (std::size_t q = 0; q < 3 * nt; ++q) A[q] = Lanes{};
      for (std::uint32_t j0 = c.begin; j0 < c.end; j0 += B) {
        const std::size_t nb = std::min<std::size_t>(B, c.end - j0);
        Lanes d[3] = {}, a0 = {}, a1 = {}, a2 = {};  // padding lanes: no strength
        for (std::size_t l = 0; l < nb; ++l) {
          const std::size_t j = j0 + l;
          d[0][l] = S.x[j] - c.c[0];
          d[1][l] = S.y[j] - c.c[1];
          d[2][l] = S.z[j] - c.c[2];
          a0[l] = S.ax[j];
          a1[l] = S.ay[j];
          a2[l] = S.az[j];
        }
        P[0] = Lanes{} + 1.0;
        for (std::size_t q = 1; q < nt; ++q) {
          const int i = I.dir[q];
          P[q] = P[I.m1[q][static_cast<std::size_t>(i)]] * d[i];
        }
        for (std::size_t q = 0; q < nt; ++q) {
          const Lanes w = I.sign[q] * P[q];
          A[q] += w * a0;
          A[nt + q] += w * a1;
          A[2 * nt + q] += w * a2;
        }
      }
      double* M = &S.M[3 * nt * static_cast<std::size_t>(k)];
      for (std::size_t q = 0; q < 3 * nt; ++q) {
        double acc = 0.0;
        for (int l = 0; l < B; ++l) acc += A[q][l];
        M[q] = acc;
      }
    }
  }
  const std::vector<std::size_t>& lb = S.C.level_begin;
  for (std::size_t l = lb.size() - 1; l-- > 0;) {  // M2M, deepest level first
    const long k0 = static_cast<long>(lb[l]), k1 = static_cast<long>(lb[l + 1]);
#pragma omp parallel for schedule(dynamic, 4)
    for (long q = k0; q < k1; ++q) {
      const std::size_t k = static_cast<std::size_t>(q);
      const Cluster& c = S.C.cl[k];
      if (c.leaf()) continue;
      double* M = &S.M[3 * nt * k];
      std::fill(M, M + 3 * nt, 0.0);
      std::vector<double> pw(nt);
      for (int ch = 0; ch < c.nchild; ++ch) {
        const std::size_t kc = static_cast<std::size_t>(c.first_child + ch);
        const Cluster& cc = S.C.cl[kc];
        const double d[3] = {-(cc.c[0] - c.c[0]), -(cc.c[1] - c.c[1]), -(cc.c[2] - c.c[2])};
        I.powers(d, pw.data());
        const double* Mc = &S.M[3 * nt * kc];
        shift_rows<true>(I, pw.data(), Mc, M);  // M_hi += sum_lo C(hi, lo) d^(hi - lo) Mc_lo
      }
    }
  }
  // the M2L's form: every multipole divided by k!, once all the shifts are done
#pragma omp parallel for schedule(static)
  for (long k = 0; k < nc; ++k) {
    double* M = &S.M[3 * nt * static_cast<std::size_t>(k)];
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t q = 0; q < nt; ++q) M[r * nt + q] *= I.inv_fact[q];
  }
}

// Per-thread work space of the downward pass and the leaves: the M2L lanes (64-byte aligned,
// lane-minor), the powers of one L2L shift, a leaf's derivative polynomials and L2P lanes, its
// merged direct ranges, and the locals of one subtree walk (one per level, from the walk's root down).
struct DownWork {
  std::vector<double> m2l_store, pw, leaf_store, stack, zeros;
  double *Db, *hb, *tb, *Mb, *Lb;
  double *cd, *ch, *lpw, *ub, *gb;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;
  DownWork(const Indices& I, std::size_t levels) {
    constexpr int B = kBatch;
    const std::size_t nt = static_cast<std::size_t>(I.nt);
    m2l_store.resize((nt * B) + 2 * ((nt + 1) * B) + 2 * (3 * nt * B) + B);
    double* base = m2l_store.data();
    while (reinterpret_cast<std::uintptr_t>(base) % 64 != 0) ++base;
    Db = base;
    hb = Db + nt * B;
    tb = hb + (nt + 1) * B;
    Mb = tb + (nt + 1) * B;
    Lb = Mb + 3 * nt * B;
    pw.resize(nt);
    leaf_store.resize(static_cast<std::size_t>(9 * I.nd + 18 * I.nh + (I.nd + 12) * kBatch) + 8);
    cd = leaf_store.data();
    ch = cd + 9 * I.nd;
    lpw = ch + 18 * I.nh;
    while (reinterpret_cast<std::uintptr_t>(lpw) % 64 != 0) ++lpw;
    ub = lpw + I.nd * kBatch;
    gb = ub + 3 * kBatch;
    stack.resize(3 * nt * levels);
    zeros.assign(3 * nt, 0.0);  // the M2L's padding lanes
  }
};

// 8 x 8 doubles transposed: src[l][i0 + i] (l, i < 8) -> dst[(i0 + i) kBatch + l], in registers
// (three rounds of two-vector shuffles), for the M2L's lane-minor copy of eight clusters' multipoles
inline void transpose8(const double* const* src, std::size_t i0, double* dst) {
  static_assert(kBatch == 8);
  Lanes v[8], a[8], b[8];
  for (int l = 0; l < 8; ++l) std::memcpy(&v[l], src[l] + i0, sizeof(Lanes));
  // rows 2q, 2q + 1 interleaved: a[2q] their even columns, a[2q + 1] the odd ones
  for (int q = 0; q < 4; ++q) {
    a[2 * q] = __builtin_shufflevector(v[2 * q], v[2 * q + 1], 0, 8, 2, 10, 4, 12, 6, 14);
    a[2 * q + 1] = __builtin_shufflevector(v[2 * q], v[2 * q + 1], 1, 9, 3, 11, 5, 13, 7, 15);
  }
  // four rows: b[4h + c] holds columns c and c + 4 of rows 4h .. 4h + 3 (c < 4)
  for (int h = 0; h < 2; ++h)
    for (int c = 0; c < 2; ++c) {
      b[4 * h + c] = __builtin_shufflevector(a[4 * h + c], a[4 * h + 2 + c], 0, 1, 8, 9, 4, 5, 12, 13);
      b[4 * h + 2 + c] = __builtin_shufflevector(a[4 * h + c], a[4 * h + 2 + c], 2, 3, 10, 11, 6, 7, 14, 15);
    }
  for (int c = 0; c < 4; ++c) {
    const Lanes x = __builtin_shufflevector(b[c], b[4 + c], 0, 1, 2, 3, 8, 9, 10, 11);
    const Lanes y = __builtin_shufflevector(b[c], b[4 + c], 4, 5, 6, 7, 12, 13, 14, 15);
    std::memcpy(dst + (i0 + static_cast<std::size_t>(c)) * kBatch, &x, sizeof(Lanes));
    std::memcpy(dst + (i0 + static_cast<std::size_t>(c) + 4) * kBatch, &y, sizeof(Lanes));
  }
}

// M2L: L_n += sum_k C(k + n, n) T_{k+n}(c_t - c_s) M_k, |k| + |n| <= p, over the source clusters
// of target cluster kt, added into its local L. With C(k + n, n) T_{k+n} = D^(k+n) G / (k! n!) it is
// summed as n! L_n = sum_k D^(k+n) G (M_k / k!): the multipoles are stored divided by k! (upward),
// derivatives_batch gives D^m G, and the sum is divided by n! at the end, so each term is one
// multiply-add a component. The sources go kBatch at a time, one per SIMD lane (lane-minor
// arrays: no gathers in the inner loop); the locals of one degree (the same multipoles k, the
// first row_len[n] in graded order) go kRows at a time, so each multipole loaded from memory
// serves kRows rows; the lanes are added in a fixed order at the end (results independent of threads).
constexpr int kRows = 4;

template <int NR>
inline void m2l_rows(const Indices& I, std::size_t n0, std::size_t nt, const Lanes* Dv, const Lanes* Mxv,
                     const Lanes* Myv, const Lanes* Mzv, Lanes* Lv) {
  const int len = I.row_len[n0];
  const int* kn[NR];
  for (int r = 0; r < NR; ++r) kn[r] = &I.row_kn[static_cast<std::size_t>(I.row_start[n0 + static_cast<std::size_t>(r)])];
  Lanes ax[NR] = {}, ay[NR] = {}, az[NR] = {};
  for (int j = 0; j < len; ++j) {
    Lanes mx = Mxv[j], my = Myv[j], mz = Mzv[j];
#if defined(__AVX512F__) && defined(__GNUC__)
    // keep the multipoles in registers (one 512-bit register each): otherwise GCC folds a load of
    // the same multipole into every multiply-add
    asm("" : "+v"(mx), "+v"(my), "+v"(mz));
#endif
    for (int r = 0; r < NR; ++r) {
      const Lanes d = Dv[kn[r][j]];
      ax[r] += d * mx;
      ay[r] += d * my;
      az[r] += d * mz;
    }
  }
  for (int r = 0; r < NR; ++r) {
    Lv[n0 + static_cast<std::size_t>(r)] += ax[r];
    Lv[nt + n0 + static_cast<std::size_t>(r)] += ay[r];
    Lv[2 * nt + n0 + static_cast<std::size_t>(r)] += az[r];
  }
}

void m2l_into(const Indices& I, const Sources& S, const Targets& T, std::size_t kt, double* L, DownWork& w) {
  constexpr int B = kBatch;
  const std::size_t nt = static_cast<std::size_t>(I.nt);
  const auto& list = T.m2l[kt];
  if (list.empty()) return;
  const Cluster& ct = T.C->cl[kt];
  double* const Db = w.Db;
  double* const Mb = w.Mb;
  double* const Lb = w.Lb;
  const Lanes* Dv = reinterpret_cast<const Lanes*>(Db);
  const Lanes* Mxv = reinterpret_cast<const Lanes*>(Mb);
  const Lanes* Myv = Mxv + nt;
  const Lanes* Mzv = Mxv + 2 * nt;
  Lanes* Lv = reinterpret_cast<Lanes*>(Lb);
  std::fill(Lb, Lb + 3 * nt * B, 0.0);
  for (std::size_t b0 = 0; b0 < list.size(); b0 += B) {
    const std::size_t nb = std::min<std::size_t>(B, list.size() - b0);
    alignas(64) double R[3 * B];
    const double* src[B];
    for (int l = 0; l < B; ++l) {
      // padding lanes repeat the first source with zero multipoles
      const bool live = static_cast<std::size_t>(l) < nb;
      const std::size_t q = live ? b0 + static_cast<std::size_t>(l) : b0;
      const Cluster& cs = S.C.cl[static_cast<std::size_t>(list[q])];
      for (int d = 0; d < 3; ++d) R[d * B + l] = ct.c[d] - cs.c[d];
      src[l] = live ? &S.M[3 * nt * static_cast<std::size_t>(list[q])] : w.zeros.data();
    }
    std::size_t i0 = 0;
    for (; i0 + B <= 3 * nt; i0 += B) transpose8(src, i0, Mb);
    for (; i0 < 3 * nt; ++i0)
      for (int l = 0; l < B; ++l) Mb[i0 * B + static_cast<std::size_t>(l)] = src[l][i0];
    I.derivatives_batch(R, S.sf2, Db, w.hb, w.tb);
    for (int d = 0; d <= I.p; ++d) {
      std::size_t n = static_cast<std::size_t>(I.deg_start[static_cast<std::size_t>(d)]);
      const std::size_t e = static_cast<std::size_t>(I.deg_start[static_cast<std::size_t>(d) + 1]);
      for (; n + kRows <= e; n += kRows) m2l_rows<kRows>(I, n, nt, Dv, Mxv, Myv, Mzv, Lv);
      switch (e - n) {
        case 3: m2l_rows<3>(I, n, nt, Dv, Mxv, Myv, Mzv, Lv); break;
        case 2: m2l_rows<2>(I, n, nt, Dv, Mxv, Myv, Mzv, Lv); break;
        case 1: m2l_rows<1>(I, n, nt, Dv, Mxv, Myv, Mzv, Lv); break;
        default: break;
      }
    }
  }
  for (std::size_t r = 0; r < 3; ++r)
    for (std::size_t q = 0; q < nt; ++q) {
      const std::size_t i = r * nt + q;
      double acc = 0.0;
      for (int l = 0; l < B; ++l) acc += Lb[i * B + static_cast<std::size_t>(l)];
      L[i] += acc * I.inv_fact[q];
    }
}

// L2L: the parent's local Lp shifted to the child's centre, added into the child's L
void l2l_into(const Indices& I, const Cluster& c, const Cluster& cp, const double* Lp, double* L, DownWork& w) {
  const double d[3] = {c.c[0] - cp.c[0], c.c[1] - cp.c[1], c.c[2] - cp.c[2]};
  I.powers(d, w.pw.data());
  shift_rows<false>(I, w.pw.data(), Lp, L);  // L_lo += sum_hi C(hi, lo) d^(hi - lo) Lp_hi
}

// L2P. The velocity is the curl of psi = sum_k L_k d^k (d = x - c) and its gradient follows from
// the Hessian of psi, so each leaf's local expansion is first turned into the polynomials of its
// derivatives: dpsi_r/dd_l = sum_q (q_l + 1) L_{q + e_l} d^q (degree p - 1; nine: component r,
// direction l) and d2psi_r/dd_l dd_m (degree p - 2; eighteen: r and the six pairs l <= m). Then the
// targets go kBatch at a time, one per SIMD lane: their powers d^q, and the 9 (27) dot products
// with the polynomials' coefficients. cd: nd x 9, ch: nh x 18, coefficient-major.
constexpr int kPair[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};

void derivative_polys(const Indices& I, const double* L, bool grad, double* cd, double* ch) {
  const std::size_t nt = static_cast<std::size_t>(I.nt);
  for (int q = 0; q < I.nd; ++q) {
    const auto& kq = I.k[static_cast<std::size_t>(q)];
    for (int r = 0; r < 3; ++r)
      for (int l = 0; l < 3; ++l)
        cd[9 * q + 3 * r + l] = (kq[static_cast<std::size_t>(l)] + 1) *
                                L[static_cast<std::size_t>(r) * nt + static_cast<std::size_t>(I.up[static_cast<std::size_t>(l)][static_cast<std::size_t>(q)])];
  }
  if (!grad) return;
  for (int q = 0; q < I.nh; ++q) {
    const auto& kq = I.k[static_cast<std::size_t>(q)];
    for (int l = 0; l < 3; ++l)
      for (int m = l; m < 3; ++m) {
        const int idx = I.up[static_cast<std::size_t>(m)][static_cast<std::size_t>(I.up[static_cast<std::size_t>(l)][static_cast<std::size_t>(q)])];
        const double f = l == m ? (kq[static_cast<std::size_t>(l)] + 1.0) * (kq[static_cast<std::size_t>(l)] + 2.0)
                                : (kq[static_cast<std::size_t>(l)] + 1.0) * (kq[static_cast<std::size_t>(m)] + 1.0);
        for (int r = 0; r < 3; ++r)
          ch[18 * q + 6 * r + kPair[l][m]] = f * L[static_cast<std::size_t>(r) * nt + static_cast<std::size_t>(idx)];
      }
  }
}

// The local expansion at nb <= kBatch targets (x, y, z) about c: u[3 kBatch] and, with grad,
// g[9 kBatch] (lane-minor) are overwritten. pw: nd kBatch work entries, 64-byte aligned.
void l2p_batch(const Indices& I, const double* cd, const double* ch, bool grad, const double c[3],
               const double* x, const double* y, const double* z, std::size_t nb, double* pw,
               double* u, double* g) {
  constexpr int B = kBatch;
  Lanes dx = {}, dy = {}, dz = {};
  for (std::size_t l = 0; l < static_cast<std::size_t>(B); ++l) {
    const std::size_t j = l < nb ? l : 0;  // padding lanes repeat the first target
    dx[l] = x[j] - c[0];
    dy[l] = y[j] - c[1];
    dz[l] = z[j] - c[2];
  }
  const Lanes d[3] = {dx, dy, dz};
  Lanes* P = reinterpret_cast<Lanes*>(pw);
  P[0] = Lanes{} + 1.0;
  for (int q = 1; q < I.nd; ++q) {
    const int i = I.dir[static_cast<std::size_t>(q)];
    P[q] = P[I.m1[static_cast<std::size_t>(q)][static_cast<std::size_t>(i)]] * d[i];
  }
  Lanes D[9] = {};
  for (int q = 0; q < I.nd; ++q) {
    const Lanes pq = P[q];
    const double* cf = cd + 9 * q;
    for (int o = 0; o < 9; ++o) D[o] += cf[o] * pq;
  }
  // D[3 r + l] = dpsi_r / dd_l
  const Lanes U[3] = {D[7] - D[5], D[2] - D[6], D[3] - D[1]};
  for (int r = 0; r < 3; ++r)
    for (int l = 0; l < B; ++l) u[r * B + l] = U[r][l];
  if (!grad) return;
  Lanes H[18] = {};
  for (int q = 0; q < I.nh; ++q) {
    const Lanes pq = P[q];
    const double* cf = ch + 18 * q;
    for (int o = 0; o < 18; ++o) H[o] += cf[o] * pq;
  }
  // H[6 r + pair(l, m)] = d2psi_r / dd_l dd_m; g_im = d u_i / dx_m
  for (int m = 0; m < 3; ++m) {
    const Lanes g0 = H[12 + kPair[1][m]] - H[6 + kPair[2][m]];
    const Lanes g1 = H[kPair[2][m]] - H[12 + kPair[0][m]];
    const Lanes g2 = H[6 + kPair[0][m]] - H[kPair[1][m]];
    for (int l = 0; l < B; ++l) {
      g[(0 * 3 + m) * B + l] = g0[l];
      g[(1 * 3 + m) * B + l] = g1[l];
      g[(2 * 3 + m) * B + l] = g2[l];
    }
  }
}

// The results of one evaluation, indexed as the targets were given
struct Outputs {
  BigVector<double>&u, &v, &w, &g;
  bool grad;
};

// L2P and P2P at target leaf kt: its local L (null: no far field reaches it) at its targets,
// eight at a time, then the direct sources, as ranges of the sorted particles with neighbours
// merged (fewer, longer loops)
void leaf_into(const Indices& I, const Sources& S, const Targets& T, std::size_t kt, const double* L, Outputs& out,
               DownWork& w) {
  const Cluster& c = T.C->cl[kt];
  auto& ranges = w.ranges;
  ranges.clear();
  for (std::int32_t s : T.p2p[kt]) {
    const Cluster& cs = S.C.cl[static_cast<std::size_t>(s)];
    ranges.emplace_back(cs.begin, cs.end);
  }
  std::sort(ranges.begin(), ranges.end());
  std::size_t nr = 0;
  for (std::size_t r = 0; r < ranges.size(); ++r) {
    if (nr > 0 && ranges[nr - 1].second == ranges[r].first)
      ranges[nr - 1].second = ranges[r].second;
    else
      ranges[nr++] = ranges[r];
  }
  ranges.resize(nr);
  const bool grad = out.grad;
  double *ub = w.ub, *gb = w.gb;
  if (L) derivative_polys(I, L, grad, w.cd, w.ch);
  static_assert(kernels::kTargetLanes == kBatch, "the L2P lanes are the P2P lanes");
  for (std::uint32_t j0 = c.begin; j0 < c.end; j0 += kBatch) {
    const std::size_t nb = std::min<std::size_t>(kBatch, c.end - j0);
    if (L) {
      l2p_batch(I, w.cd, w.ch, grad, c.c, &T.x[j0], &T.y[j0], &T.z[j0], nb, w.lpw, ub, gb);
    } else {
      std::fill(ub, ub + 3 * kBatch, 0.0);
      std::fill(gb, gb + 9 * kBatch, 0.0);
    }
    double tx[kBatch], ty[kBatch], tz[kBatch];  // padding lanes repeat the first target
    for (std::size_t l = 0; l < static_cast<std::size_t>(kBatch); ++l) {
      const std::size_t j = j0 + (l < nb ? l : 0);
      tx[l] = T.x[j];
      ty[l] = T.y[j];
      tz[l] = T.z[j];
    }
    for (const auto& [b, e] : ranges)
      kernels::particles_lanes(tx, ty, tz, &S.x[b], &S.y[b], &S.z[b], &S.ax[b], &S.ay[b], &S.az[b], &S.s[b], e - b,
                               ub, grad ? gb : nullptr);
    for (std::size_t l = 0; l < nb; ++l) {
      const std::size_t i = T.C->perm[j0 + l];
      out.u[i] += ub[l];
      out.v[i] += ub[kBatch + l];
      out.w[i] += ub[2 * kBatch + l];
      if (grad)
        for (std::size_t r = 0; r < 9; ++r) out.g[9 * i + r] += gb[r * kBatch + l];
    }
  }
}

// The target tree's locals and leaves. Locals are kept only above the first level of
// kTaskClusters clusters or more (the top: M2L, then L2L level by level, as a whole); below it each
// subtree is walked depth first by one thread, a cluster's local (its M2L into zeros, then its
// parent's shifted in: the order of the top) on a stack of one local per level, used by its
// children and its leaves' L2P and dropped. So the locals' memory is that of the top, not one per
// cluster (at 1e6 particles with leaves of 64: 130 MB), and every sum has the same fixed order at
// any thread count. The pass's wall time is split between downward (M2L, L2L) and leaves (L2P,
// P2P) in the ratio of the threads' own time in each (an estimate: waits count in neither).
void downward_and_leaves(const Indices& I, const Sources& S, Targets& T, Outputs& out, double& down_s,
                         double& leaves_s) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const std::size_t nt = static_cast<std::size_t>(I.nt);
  const std::size_t ncl = T.C->cl.size();
  // the top: the clusters above the first level of kTaskClusters clusters (BFS order)
  const auto [top, top_end] = first_wide_level(*T.C);
  // where each level of the top begins, and one past the last
  std::vector<std::size_t> level_start;
  for (const std::size_t k : T.C->level_begin)
    if (k < top) level_start.push_back(k);
  level_start.push_back(top);
  T.L.assign(3 * nt * top, 0.0);
  const long ntop = static_cast<long>(top);
  double t_down = 0.0, t_leaves = 0.0;
#pragma omp parallel reduction(+ : t_down, t_leaves)
  {
    DownWork w(I, static_cast<std::size_t>(T.C->depth - (top < ncl ? T.C->level[top] : 0) + 1));
    auto t = clock::now();
    auto lap = [&](double& acc) {
      const auto now = clock::now();
      acc += std::chrono::duration<double>(now - t).count();
      t = now;
    };
#pragma omp for schedule(dynamic, 2)
    for (long k = 0; k < ntop; ++k) m2l_into(I, S, T, static_cast<std::size_t>(k), &T.L[3 * nt * static_cast<std::size_t>(k)], w);
    lap(t_down);
    // L2L within the top, level by level from the root's children (each level's parents are
    // complete before their children)
    for (std::size_t lv = 1; lv + 1 < level_start.size(); ++lv) {
      const long k0 = static_cast<long>(level_start[lv]), k1 = static_cast<long>(level_start[lv + 1]);
#pragma omp for schedule(dynamic, 4)
      for (long k = k0; k < k1; ++k) {
        const std::size_t kc = static_cast<std::size_t>(k);
        const Cluster& c = T.C->cl[kc];
        const std::size_t kp = static_cast<std::size_t>(c.parent);
        if (!T.has_local[kp]) continue;
        l2l_into(I, c, T.C->cl[kp], &T.L[3 * nt * kp], &T.L[3 * nt * kc], w);
      }
    }
    lap(t_down);
    // the top's own leaves
#pragma omp for schedule(dynamic, 4)
    for (long k = 0; k < ntop; ++k) {
      const std::size_t kc = static_cast<std::size_t>(k);
      if (!T.C->cl[kc].leaf()) continue;
      leaf_into(I, S, T, kc, T.has_local[kc] ? &T.L[3 * nt * kc] : nullptr, out, w);
    }
    lap(t_leaves);
    // the subtrees below, depth first
    const int root_level = top < ncl ? T.C->level[top] : 0;
    auto walk = [&](auto&& self, std::size_t k, const double* Lp) -> void {
      const Cluster& c = T.C->cl[k];
      double* L = nullptr;
      if (T.has_local[k]) {
        L = &w.stack[3 * nt * static_cast<std::size_t>(T.C->level[k] - root_level)];
        std::fill(L, L + 3 * nt, 0.0);
        m2l_into(I, S, T, k, L, w);
        if (Lp) l2l_into(I, c, T.C->cl[static_cast<std::size_t>(c.parent)], Lp, L, w);
        lap(t_down);
      }
      if (c.leaf()) {
        leaf_into(I, S, T, k, L, out, w);
        lap(t_leaves);
        return;
      }
      for (int q = 0; q < c.nchild; ++q) self(self, static_cast<std::size_t>(c.first_child + q), L);
    };
    const long nroot = static_cast<long>(top_end - top);
#pragma omp for schedule(dynamic, 1)
    for (long q = 0; q < nroot; ++q) {
      const std::size_t k = top + static_cast<std::size_t>(q);
      const std::size_t kp = static_cast<std::size_t>(T.C->cl[k].parent);
      walk(walk, k, T.has_local[kp] ? &T.L[3 * nt * kp] : nullptr);
    }
  }
  const double wall = std::chrono::duration<double>(clock::now() - t0).count();
  const double busy = t_down + t_leaves;
  down_s = busy > 0.0 ? wall * t_down / busy : 0.0;
  leaves_s = wall - down_s;
}

}  // namespace

namespace fmm_detail {

void fmm(const Indices& I, const FmmOptions& o, const ParticleSpan& P, std::size_t n_direct,
         std::span<const double> qx, std::span<const double> qy, std::span<const double> qz,
         bool want_grad, BigVector<double>& qu, BigVector<double>& qv, BigVector<double>& qw,
         BigVector<double>& qg, FmmStats& st, FmmSourceCache* cache) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = P.size(), nq = qx.size(), nt = static_cast<std::size_t>(I.nt);
  bool reused = false;
  const std::shared_ptr<SourceTree> tree = source_tree(cache, I, P, o.leaf_size, reused);
  st.source_trees_reused = reused ? 1 : 0;
  Sources& S = tree->S;

  Targets T;
  // targets at the particles themselves (the wake's own velocities): the same points give the same
  // tree, so the source tree is reused (exactly what building it again would give)
  const bool at_sources = nq == n && std::equal(qx.begin(), qx.end(), P.x.begin()) &&
                          std::equal(qy.begin(), qy.end(), P.y.begin()) && std::equal(qz.begin(), qz.end(), P.z.begin());
  if (at_sources) {
    T.C = &S.C;
    T.x = S.x;
    T.y = S.y;
    T.z = S.z;
  } else {
    T.own = build_clusters(Points{qx, qy, qz}, o.leaf_size);
    T.own_x = std::move(T.own.x);
    T.own_y = std::move(T.own.y);
    T.own_z = std::move(T.own.z);
    T.C = &T.own;
    T.x = T.own_x;
    T.y = T.own_y;
    T.z = T.own_z;
  }
  T.m2l.resize(T.C->cl.size());
  T.p2p.resize(T.C->cl.size());
  // The cost model, in units of one direct interaction with gradient (about 1.2 ns on one core
  // here), measured by profiling swirl bench's fast-summation case: an M2L costs 0.3 per entry of
  // its table (900 at p = 8; 0.8 before the translations went eight at a time, one per SIMD
  // lane), an L2P 5 per expansion term at each target, a P2M 1 per term at each particle. A pair of leaves cheaper than one M2L is summed directly.
  // (Kept when the M2L became one multiply-add a term, session 17: in runs an M2L, with its L2L
  // share, now costs about 560 direct interactions at 1e6 particles in a cube and about 1600 in the
  // fully coupled wake of 16 000, against 1300-2100 before; 900 lies between. These figures were
  // measured at p = 8; at the default p = 9 the weight is about 1500, for dearer translations.)
  // (Since L2P went eight targets at a time its own cost is nearer 0.3 per term; the weight is kept
  // because it also stands for the tree build and the work per leaf that the model does not count:
  // with it the choice flips between 2000 particles (a sheet) and 5000 (a cube), where the two
  // sums measured within 15 % of each other.)
  const double m2l_cost = 0.3 * static_cast<double>(I.row_kn.size());
  traverse(T, S, o.theta * o.theta, m2l_cost);
  // which expansions are needed: locals of M2L targets and everything below them (L2L, L2P); BFS
  // order puts parents first (multipoles: all, once per source tree, see source_tree())
  T.has_local.assign(T.C->cl.size(), 0);
  for (std::size_t k = 0; k < T.C->cl.size(); ++k)
    T.has_local[k] = !T.m2l[k].empty() || (k > 0 && T.has_local[static_cast<std::size_t>(T.C->cl[k].parent)]);
  st.build_s = seconds_since(t0);
  // when the plan costs more than summing everything directly (few particles), sum directly (in
  // the input order, so still independent of the thread count)
  const double direct_cost = static_cast<double>(n) * static_cast<double>(nq);
  const double fmm_cost = T.p2p_interactions + static_cast<double>(T.n_m2l) * m2l_cost +
                          static_cast<double>(nq) * 5.0 * static_cast<double>(nt) +
                          static_cast<double>(n) * static_cast<double>(nt);
  st.direct = fmm_cost >= direct_cost;
  if (st.direct) {
    const long nql = static_cast<long>(nq);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < nql; ++i) {
      const double X[3] = {qx[static_cast<std::size_t>(i)], qy[static_cast<std::size_t>(i)], qz[static_cast<std::size_t>(i)]};
      double u[3] = {0, 0, 0}, g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      kernels::particles(P.x.data(), P.y.data(), P.z.data(), P.ax.data(), P.ay.data(), P.az.data(),
                         P.sigma.data(), n_direct, false, X, u, want_grad ? g : nullptr);
      const std::size_t a = static_cast<std::size_t>(i);
      qu[a] += u[0];
      qv[a] += u[1];
      qw[a] += u[2];
      if (want_grad)
        for (std::size_t r = 0; r < 9; ++r) qg[9 * a + r] += g[r];
    }
    st.source_clusters = S.C.cl.size();
    st.target_clusters = T.C->cl.size();
    st.source_depth = S.C.depth;
    st.bytes = 7 * S.x.capacity() * 8 + S.C.cl.capacity() * sizeof(Cluster) + T.own.cl.capacity() * sizeof(Cluster);
    return;
  }
  auto tp = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(tree->m);
    if (!tree->multipoles) {
      upward(I, S);
      tree->multipoles = true;
    }
  }
  st.upward_s = seconds_since(tp);
  Outputs out{qu, qv, qw, qg, want_grad};
  downward_and_leaves(I, S, T, out, st.downward_s, st.leaves_s);
  st.source_clusters = S.C.cl.size();
  st.target_clusters = T.C->cl.size();
  st.source_depth = S.C.depth;
  st.m2l = T.n_m2l;
  st.p2p_pairs = T.n_p2p;
  st.p2p_interactions = T.p2p_interactions;
  std::size_t lists = 0;
  for (const auto& v : T.m2l) lists += v.capacity() * 4 + sizeof(v);
  for (const auto& v : T.p2p) lists += v.capacity() * 4 + sizeof(v);
  st.bytes = 7 * S.x.capacity() * 8 + S.C.perm.capacity() * 4 + S.C.cl.capacity() * sizeof(Cluster) +
             S.M.capacity() * 8 + S.d4.capacity() * 8 + 3 * T.own_x.capacity() * 8 +
             T.own.perm.capacity() * 4 + T.own.cl.capacity() * sizeof(Cluster) + T.L.capacity() * 8 + lists +
             (S.C.level.capacity() + T.own.level.capacity()) * sizeof(int);
}

}  // namespace fmm_detail

}  // namespace swirl::aero
