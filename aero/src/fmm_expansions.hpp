#pragma once
// Internal to swirl_aero: the algebra of the particles' FMM (fmm.hpp states the method): the
// multi-indices of the Cartesian expansions in graded order, the tables of the shifts (M2M, L2L)
// and of the M2L's rows, the L2P's derivative indices, and the kernel's derivatives by the
// recurrence of fmm.hpp, eight separations at a time. Included by the FMM's sources, which are built
// for the host's vector instructions (aero/CMakeLists.txt).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

namespace swirl::aero::fmm_detail {

constexpr double inv4pi = 0.25 / std::numbers::pi;
// M2L translations evaluated together (one SIMD lane each): the source clusters of one target
constexpr int kBatch = 8;
// one value per lane (GCC/Clang vector extension: the compiler keeps the sums in registers and
// splits the vector where the machine's are narrower)
typedef double Lanes __attribute__((vector_size(kBatch * sizeof(double))));

// ---- multi-indices ---------------------------------------------------------------------------------
// All k = (k1, k2, k3) with |k| <= p in graded order, and the tables of the translations.

struct Shift {
  int hi, lo, diff;  // indices of k, m (m <= k) and k - m
  double coef;       // C(k, m) = prod_d k_d! / (m_d! (k_d - m_d)!)
};

inline double binom(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

struct Indices {
  int p = 0, nt = 0;
  std::vector<std::array<int, 3>> k;
  std::vector<int> lut;
  std::vector<int> dir;                     // recurrence direction i (k_i >= 1)
  std::vector<std::array<int, 3>> m1, m2;   // index of k - e_j and k - 2 e_j, or -1
  std::vector<double> c1h, c2h, c1t, c2t;   // (2k_i - 2 + 2nu)/k_i, (k_i - 2 + 2nu)/k_i, nu = 1/2, 3/2
  // the recurrence without branches: the own direction i and the two others j1, j2, with
  // missing neighbours pointing at the zero entry nt of the work arrays
  std::vector<std::array<int, 8>> rec;      // i, j1, j2, a_i, b_i, a_j1, b_j1, a_j2 ... see derivatives_batch()
  std::vector<int> rec_b2;
  std::vector<double> sign;                 // (-1)^|k|
  std::vector<Shift> shift;                 // grouped by hi (M2M sums each row in registers)
  std::vector<int> shift_hi_start;          // row of hi: shift[shift_hi_start[hi] .. [hi + 1])
  std::vector<Shift> shift_lo;              // the same grouped by lo (L2L)
  std::vector<int> shift_lo_start;
  // M2L by rows: local n takes the multipoles k that are the first row_len[n] indices (graded
  // order: |k| <= p - |n|, the same for every n of one degree); row_kn holds the index of k + n,
  // row-major from row_start[n]
  std::vector<int> row_start, row_len, row_kn;
  // L2P: the terms of degree <= p - 1 (nd, the first derivatives' polynomials) and <= p - 2 (nh,
  // the second derivatives'), the first ones in graded order; up[l][q]: the index of k_q + e_l
  int nd = 0, nh = 0;
  std::array<std::vector<int>, 3> up;
  // 1 / k! (k! = k1! k2! k3!) and inv4pi k!, which scales the recurrence's Taylor coefficients
  // into the M2L's derivatives D^k G (derivatives_batch); deg_start[d]: the first index of
  // degree d (graded order)
  std::vector<double> inv_fact, d_scale;
  std::vector<int> deg_start;

  int at(int a, int b, int c) const {
    if (a < 0 || b < 0 || c < 0 || a + b + c > p) return -1;
    return lut[static_cast<std::size_t>((a * (p + 1) + b) * (p + 1) + c)];
  }

  explicit Indices(int order) : p(order) {
    lut.assign(static_cast<std::size_t>((p + 1) * (p + 1) * (p + 1)), -1);
    for (int n = 0; n <= p; ++n)
      for (int a = n; a >= 0; --a)
        for (int b = n - a; b >= 0; --b) {
          const int c = n - a - b;
          lut[static_cast<std::size_t>((a * (p + 1) + b) * (p + 1) + c)] = static_cast<int>(k.size());
          k.push_back({a, b, c});
        }
    nt = static_cast<int>(k.size());
    dir.resize(k.size());
    m1.resize(k.size());
    m2.resize(k.size());
    c1h.resize(k.size()); c2h.resize(k.size()); c1t.resize(k.size()); c2t.resize(k.size());
    sign.resize(k.size());
    for (std::size_t q = 0; q < k.size(); ++q) {
      const auto& v = k[q];
      sign[q] = ((v[0] + v[1] + v[2]) % 2) ? -1.0 : 1.0;
      int i = 0;
      while (i < 3 && v[static_cast<std::size_t>(i)] == 0) ++i;
      dir[q] = i;
      for (int j = 0; j < 3; ++j) {
        std::array<int, 3> a = v, b = v;
        a[static_cast<std::size_t>(j)] -= 1;
        b[static_cast<std::size_t>(j)] -= 2;
        m1[q][static_cast<std::size_t>(j)] = at(a[0], a[1], a[2]);
        m2[q][static_cast<std::size_t>(j)] = at(b[0], b[1], b[2]);
      }
      if (i < 3) {
        const double ki = v[static_cast<std::size_t>(i)];
        c1h[q] = (2 * ki - 2 + 1.0) / ki;
        c2h[q] = (ki - 2 + 1.0) / ki;
        c1t[q] = (2 * ki - 2 + 3.0) / ki;
        c2t[q] = (ki - 2 + 3.0) / ki;
      }
    }
    rec.resize(k.size());
    rec_b2.resize(k.size());
    for (std::size_t q = 1; q < k.size(); ++q) {
      const int i = dir[q], j1 = (i + 1) % 3, j2 = (i + 2) % 3;
      auto z = [&](int v) { return v < 0 ? nt : v; };
      rec[q] = {i, j1, j2, z(m1[q][static_cast<std::size_t>(i)]), z(m2[q][static_cast<std::size_t>(i)]),
                z(m1[q][static_cast<std::size_t>(j1)]), z(m2[q][static_cast<std::size_t>(j1)]),
                z(m1[q][static_cast<std::size_t>(j2)])};
      rec_b2[q] = z(m2[q][static_cast<std::size_t>(j2)]);
    }
    for (int hi = 0; hi < nt; ++hi)
      for (int lo = 0; lo < nt; ++lo) {
        const auto& K = k[static_cast<std::size_t>(hi)];
        const auto& M = k[static_cast<std::size_t>(lo)];
        if (M[0] > K[0] || M[1] > K[1] || M[2] > K[2]) continue;
        const double c = binom(K[0], M[0]) * binom(K[1], M[1]) * binom(K[2], M[2]);
        shift.push_back({hi, lo, at(K[0] - M[0], K[1] - M[1], K[2] - M[2]), c});
      }
    // the shifts grouped by hi (the loops above run hi outermost) and, for L2L, by lo
    shift_hi_start.assign(static_cast<std::size_t>(nt) + 1, 0);
    for (const Shift& sh : shift) ++shift_hi_start[static_cast<std::size_t>(sh.hi) + 1];
    for (int q = 0; q < nt; ++q) shift_hi_start[static_cast<std::size_t>(q) + 1] += shift_hi_start[static_cast<std::size_t>(q)];
    shift_lo = shift;
    std::stable_sort(shift_lo.begin(), shift_lo.end(), [](const Shift& a, const Shift& b) { return a.lo < b.lo; });
    shift_lo_start.assign(static_cast<std::size_t>(nt) + 1, 0);
    for (const Shift& sh : shift_lo) ++shift_lo_start[static_cast<std::size_t>(sh.lo) + 1];
    for (int q = 0; q < nt; ++q) shift_lo_start[static_cast<std::size_t>(q) + 1] += shift_lo_start[static_cast<std::size_t>(q)];
    row_start.resize(k.size());
    row_len.resize(k.size());
    for (int n = 0; n < nt; ++n) {
      const auto& N = k[static_cast<std::size_t>(n)];
      row_start[static_cast<std::size_t>(n)] = static_cast<int>(row_kn.size());
      int len = 0;
      for (int kk = 0; kk < nt; ++kk) {
        const auto& K = k[static_cast<std::size_t>(kk)];
        const int kn = at(K[0] + N[0], K[1] + N[1], K[2] + N[2]);
        if (kn < 0) break;  // graded order: every later k is of higher degree
        row_kn.push_back(kn);
        ++len;
      }
      row_len[static_cast<std::size_t>(n)] = len;
    }
    for (const auto& v : k) {
      if (v[0] + v[1] + v[2] <= p - 1) ++nd;
      if (v[0] + v[1] + v[2] <= p - 2) ++nh;
      double f = 1.0;
      for (int d = 0; d < 3; ++d)
        for (int i = 2; i <= v[static_cast<std::size_t>(d)]; ++i) f *= i;
      inv_fact.push_back(1.0 / f);
      d_scale.push_back(inv4pi * f);
    }
    deg_start.assign(static_cast<std::size_t>(p) + 2, 0);
    for (const auto& v : k) ++deg_start[static_cast<std::size_t>(v[0] + v[1] + v[2]) + 1];
    for (int d = 0; d <= p; ++d) deg_start[static_cast<std::size_t>(d) + 1] += deg_start[static_cast<std::size_t>(d)];
    for (int l = 0; l < 3; ++l) {
      up[static_cast<std::size_t>(l)].resize(static_cast<std::size_t>(nd));
      for (int q = 0; q < nd; ++q) {
        std::array<int, 3> a = k[static_cast<std::size_t>(q)];
        a[static_cast<std::size_t>(l)] += 1;
        up[static_cast<std::size_t>(l)][static_cast<std::size_t>(q)] = at(a[0], a[1], a[2]);
      }
    }
  }

  /// powers d^k for all k
  void powers(const double d[3], double* pw) const {
    pw[0] = 1.0;
    for (int q = 1; q < nt; ++q) {
      const int i = dir[static_cast<std::size_t>(q)];
      pw[q] = pw[m1[static_cast<std::size_t>(q)][static_cast<std::size_t>(i)]] * d[i];
    }
  }

  /// Derivatives D^k G(R) = k! T_k of the vector-potential kernel with core s = sigma^2 (T_k: the
  /// Taylor coefficients of the recurrence of the header), for kBatch separations at once,
  /// lane-minor: R[d * kBatch + lane], D[idx * kBatch + lane]; h, t: work arrays of (nt + 1) kBatch entries.
  void derivatives_batch(const double* R, double s, double* D, double* h, double* t) const {
    constexpr int B = kBatch;
    double iq[B];
#pragma omp simd
    for (int l = 0; l < B; ++l) {
      const double q = R[l] * R[l] + R[B + l] * R[B + l] + R[2 * B + l] * R[2 * B + l] + s;
      iq[l] = 1.0 / q;
      h[l] = 1.0 / std::sqrt(q);
      t[l] = h[l] * iq[l];
      h[nt * B + l] = t[nt * B + l] = 0.0;
    }
    for (int idx = 1; idx < nt; ++idx) {
      const std::size_t u = static_cast<std::size_t>(idx);
      const auto& r = rec[u];
      const double* Ri = R + r[0] * B;
      const double* Rj1 = R + r[1] * B;
      const double* Rj2 = R + r[2] * B;
      const double a1h = c1h[u], a2h = c2h[u], a1t = c1t[u], a2t = c2t[u];
      const double *h3 = h + r[3] * B, *h4 = h + r[4] * B, *h5 = h + r[5] * B, *h6 = h + r[6] * B,
                   *h7 = h + r[7] * B, *hb = h + rec_b2[u] * B;
      const double *t3 = t + r[3] * B, *t4 = t + r[4] * B, *t5 = t + r[5] * B, *t6 = t + r[6] * B,
                   *t7 = t + r[7] * B, *tb = t + rec_b2[u] * B;
      double* ho = h + idx * B;
      double* to = t + idx * B;
#pragma omp simd
      for (int l = 0; l < B; ++l) {
        const double R1 = 2.0 * Rj1[l], R2 = 2.0 * Rj2[l];
        const double sh = a1h * Ri[l] * h3[l] + a2h * h4[l] + R1 * h5[l] + h6[l] + R2 * h7[l] + hb[l];
        const double st = a1t * Ri[l] * t3[l] + a2t * t4[l] + R1 * t5[l] + t6[l] + R2 * t7[l] + tb[l];
        ho[l] = -sh * iq[l];
        to[l] = -st * iq[l];
      }
    }
    const double hs = 0.5 * s;
    for (int idx = 0; idx < nt; ++idx) {
      const double f = d_scale[static_cast<std::size_t>(idx)];
      const double* hi = h + idx * B;
      const double* ti = t + idx * B;
      double* o = D + idx * B;
#pragma omp simd
      for (int l = 0; l < B; ++l) o[l] = f * (hi[l] + hs * ti[l]);
    }
  }
};

}  // namespace swirl::aero::fmm_detail
