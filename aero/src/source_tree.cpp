// The point sources' treecode (source_tree.hpp states the method). Built for the host's vector
// instructions with kernels.cpp and fmm.cpp (aero/CMakeLists.txt): no Eigen here.
#include "swirl/aero/source_tree.hpp"

#include "swirl/aero/kernels.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>

namespace swirl::aero {

namespace {

constexpr double kInv4pi = 0.25 / std::numbers::pi;
constexpr int kP = PointSourceTree::kOrder;
constexpr int kDeg = kP + 2;  // the derivatives' highest degree (the gradient's)
constexpr int kTerms = (kDeg + 1) * (kDeg + 2) * (kDeg + 3) / 6;

// All k with |k| <= kDeg in graded order, the recurrence of a_k and the contractions' indices.
struct Tables {
  int nt = 0;                      // terms of degree <= kDeg (a zero slot follows: index nt)
  int nt1 = 0;                     // terms of degree <= kP + 1 (enough without the gradient)
  int nm = 0;                      // multipoles: degree <= kP
  std::vector<std::array<int, 3>> k;
  std::vector<int> sign;           // (-1)^|k|
  // recurrence: i, j1, j2 and the indices of k - e_i, k - 2e_i, k - e_j1, k - 2e_j1, k - e_j2,
  // k - 2e_j2 (missing: nt), with (2 k_i - 1)/k_i and (k_i - 1)/k_i
  std::vector<std::array<int, 9>> rec;
  std::vector<std::array<double, 2>> rc;
  // per multipole k: the index of k + e_i and (k_i + 1); of k + e_i + e_j for the six pairs
  // (00, 01, 02, 11, 12, 22) and (k + e_i + e_j)! / k!
  std::vector<std::array<int, 3>> up1;
  std::vector<std::array<double, 3>> f1;
  std::vector<std::array<int, 6>> up2;
  std::vector<std::array<double, 6>> f2;

  int at(int a, int b, int c) const {
    if (a < 0 || b < 0 || c < 0 || a + b + c > kDeg) return nt;
    for (int q = 0; q < nt; ++q)
      if (k[static_cast<std::size_t>(q)] == std::array<int, 3>{a, b, c}) return q;
    return nt;
  }

  Tables() {
    for (int n = 0; n <= kDeg; ++n) {
      for (int a = n; a >= 0; --a)
        for (int b = n - a; b >= 0; --b) k.push_back({a, b, n - a - b});
      if (n == kP) nm = static_cast<int>(k.size());
      if (n == kP + 1) nt1 = static_cast<int>(k.size());
    }
    nt = static_cast<int>(k.size());
    sign.resize(k.size());
    rec.resize(k.size());
    rc.resize(k.size());
    for (std::size_t q = 0; q < k.size(); ++q) {
      const auto& v = k[q];
      sign[q] = ((v[0] + v[1] + v[2]) % 2) ? -1 : 1;
      if (q == 0) continue;
      int i = 0;
      while (v[static_cast<std::size_t>(i)] == 0) ++i;
      const int j1 = (i + 1) % 3, j2 = (i + 2) % 3;
      auto minus = [&](int d, int m) {
        std::array<int, 3> w = v;
        w[static_cast<std::size_t>(d)] -= m;
        return at(w[0], w[1], w[2]);
      };
      rec[q] = {i, j1, j2, minus(i, 1), minus(i, 2), minus(j1, 1), minus(j1, 2), minus(j2, 1), minus(j2, 2)};
      const double ki = v[static_cast<std::size_t>(i)];
      rc[q] = {(2.0 * ki - 1.0) / ki, (ki - 1.0) / ki};
    }
    up1.resize(static_cast<std::size_t>(nm));
    f1.resize(static_cast<std::size_t>(nm));
    up2.resize(static_cast<std::size_t>(nm));
    f2.resize(static_cast<std::size_t>(nm));
    constexpr int pi[6] = {0, 0, 0, 1, 1, 2}, pj[6] = {0, 1, 2, 1, 2, 2};
    for (std::size_t q = 0; q < static_cast<std::size_t>(nm); ++q) {
      const auto& v = k[q];
      for (int d = 0; d < 3; ++d) {
        std::array<int, 3> w = v;
        ++w[static_cast<std::size_t>(d)];
        up1[q][static_cast<std::size_t>(d)] = at(w[0], w[1], w[2]);
        f1[q][static_cast<std::size_t>(d)] = v[static_cast<std::size_t>(d)] + 1.0;
      }
      for (int e = 0; e < 6; ++e) {
        std::array<int, 3> w = v;
        ++w[static_cast<std::size_t>(pi[e])];
        ++w[static_cast<std::size_t>(pj[e])];
        up2[q][static_cast<std::size_t>(e)] = at(w[0], w[1], w[2]);
        double f = 1.0;
        for (int d = 0; d < 3; ++d)
          for (int m = v[static_cast<std::size_t>(d)] + 1; m <= w[static_cast<std::size_t>(d)]; ++m) f *= m;
        f2[q][static_cast<std::size_t>(e)] = f;
      }
    }
  }
};

const Tables& tables() {
  static const Tables t;
  return t;
}

}  // namespace

PointSourceTree::PointSourceTree(const double* x, const double* y, const double* z, const double* q, std::size_t n,
                                 const std::vector<double>& near, double theta, int min_expand)
    : theta_(theta), min_expand_(static_cast<std::uint32_t>(std::max(min_expand, kLeaf))) {
  if (!(theta >= 0.0 && theta < 1.0))  // the series diverges where a cluster's sphere holds P
    throw std::invalid_argument("point-source treecode: the opening ratio must lie in [0, 1)");
  if (n == 0) return;
  const Tables& T = tables();
  perm_.resize(n);
  std::iota(perm_.begin(), perm_.end(), 0u);
  // the tree: children of a cluster stored next to each other, built depth first
  struct Work {
    std::int32_t node;
    std::uint32_t begin, end;
    int depth;
  };
  nodes_.push_back(Node{});
  std::vector<Work> todo{{0, 0, static_cast<std::uint32_t>(n), 0}};
  while (!todo.empty()) {
    const Work w = todo.back();
    todo.pop_back();
    Node& nd = nodes_[static_cast<std::size_t>(w.node)];
    nd.begin = w.begin;
    nd.end = w.end;
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (std::uint32_t s = w.begin; s < w.end; ++s) {
      const std::uint32_t k = perm_[s];
      const double v[3] = {x[k], y[k], z[k]};
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], v[d]);
        hi[d] = std::max(hi[d], v[d]);
      }
    }
    for (int d = 0; d < 3; ++d) nd.c[d] = 0.5 * (lo[d] + hi[d]);
    if (w.end - w.begin <= static_cast<std::uint32_t>(kLeaf)) continue;
    int axis = 0;
    for (int d = 1; d < 3; ++d)
      if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
    const double* coord = axis == 0 ? x : axis == 1 ? y : z;
    const double cut = nd.c[axis];
    auto mid = std::partition(perm_.begin() + w.begin, perm_.begin() + w.end,
                              [&](std::uint32_t k) { return coord[k] < cut; });
    std::uint32_t m = static_cast<std::uint32_t>(mid - perm_.begin());
    // coincident coordinates, or a tree grown deep (graded spacing): halve by count, so that the
    // depth stays below kMaxDepth + log2(n / kLeaf), within the traversals' fixed stacks
    if (m == w.begin || m == w.end || w.depth >= kMaxDepth) {
      m = w.begin + (w.end - w.begin) / 2;
      std::nth_element(perm_.begin() + w.begin, perm_.begin() + m, perm_.begin() + w.end,
                       [&](std::uint32_t a, std::uint32_t b) { return coord[a] < coord[b]; });
    }
    const std::int32_t left = static_cast<std::int32_t>(nodes_.size());
    nodes_[static_cast<std::size_t>(w.node)].left = left;  // (nd may move with the push below)
    nodes_.push_back(Node{});
    nodes_.push_back(Node{});
    todo.push_back({left + 1, m, w.end, w.depth + 1});
    todo.push_back({left, w.begin, m, w.depth + 1});
  }
  // the sources in tree order, each cluster's radius, near reach and multipoles
  x_.resize(n);
  y_.resize(n);
  z_.resize(n);
  q_.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    const std::uint32_t k = perm_[s];
    x_[s] = x[k];
    y_[s] = y[k];
    z_[s] = z[k];
    q_[s] = q[k];
  }
  const std::size_t nm = static_cast<std::size_t>(T.nm);
  std::size_t expanded = 0;
  for (const Node& nd : nodes_)
    if (nd.end - nd.begin > min_expand_) ++expanded;
  moments_.assign(expanded * nm, 0.0);
  std::size_t next = 0;
  for (Node& nd : nodes_) {
    for (std::uint32_t s = nd.begin; s < nd.end; ++s) {
      const double dx = x_[s] - nd.c[0], dy = y_[s] - nd.c[1], dz = z_[s] - nd.c[2];
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      nd.rho = std::max(nd.rho, r);
      if (!near.empty()) nd.near = std::max(nd.near, r + near[perm_[s]]);
    }
    if (nd.end - nd.begin <= min_expand_) continue;
    nd.moments = static_cast<std::uint32_t>(next);
    double* M = &moments_[next];
    next += nm;
    for (std::uint32_t s = nd.begin; s < nd.end; ++s) {
      const double d[3] = {x_[s] - nd.c[0], y_[s] - nd.c[1], z_[s] - nd.c[2]};
      double pw[3][kP + 1];
      for (int a = 0; a < 3; ++a) {
        pw[a][0] = 1.0;
        for (int e = 1; e <= kP; ++e) pw[a][e] = pw[a][e - 1] * d[a];
      }
      for (std::size_t t = 0; t < nm; ++t) {
        const auto& v = T.k[t];
        M[t] += q_[s] * pw[0][v[0]] * pw[1][v[1]] * pw[2][v[2]];
      }
    }
    for (std::size_t t = 0; t < nm; ++t) M[t] *= T.sign[t];
  }
}

void PointSourceTree::add(const double P[3], bool mirror, double u[3], double* g) const {
  if (!mirror) {
    add_at(P, u, g);
    return;
  }
  const double MP[3] = {P[0], -P[1], P[2]};
  double v[3] = {0, 0, 0}, h[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  add_at(MP, v, g ? h : nullptr);
  const double s[3] = {1.0, -1.0, 1.0};
  for (int i = 0; i < 3; ++i) u[i] += s[i] * v[i];
  if (g)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) g[3 * i + j] += s[i] * s[j] * h[3 * i + j];
}

void PointSourceTree::add_at(const double P[3], double u[3], double* g) const {
  if (nodes_.empty()) return;
  const Tables& T = tables();
  const int nt = g ? T.nt : T.nt1;
  const double th2 = theta_ * theta_;
  double a[kTerms + 1];
  a[T.nt] = 0.0;  // the missing neighbours' slot
  a[nt] = 0.0;
  double eu[3] = {0, 0, 0}, eg[6] = {0, 0, 0, 0, 0, 0};  // the expansions' share
  // direct sums over runs of consecutive sources (tree order), flushed when a run breaks
  std::uint32_t run_lo = 0, run_hi = 0;
  auto flush = [&]() {
    if (run_hi > run_lo)
      kernels::point_sources(&x_[run_lo], &y_[run_lo], &z_[run_lo], &q_[run_lo], run_hi - run_lo, false, P, u, g);
    run_lo = run_hi = 0;
  };
  std::int32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& c = nodes_[static_cast<std::size_t>(stack[--top])];
    const std::uint32_t size = c.end - c.begin;
    const double R[3] = {P[0] - c.c[0], P[1] - c.c[1], P[2] - c.c[2]};
    const double r2 = R[0] * R[0] + R[1] * R[1] + R[2] * R[2];
    if (size <= min_expand_ || c.left < 0) {
      if (c.begin != run_hi) {
        flush();
        run_lo = c.begin;
      }
      run_hi = c.end;
      continue;
    }
    if (!(c.rho * c.rho < th2 * r2)) {  // not well separated (theta = 0: never)
      stack[top++] = c.left + 1;
      stack[top++] = c.left;
      continue;
    }
    // the derivatives of 1/|R| to the degree needed, then the contractions with the multipoles
    const double ir2 = 1.0 / r2;
    a[0] = std::sqrt(ir2);
    for (int t = 1; t < nt; ++t) {
      const auto& r = T.rec[static_cast<std::size_t>(t)];
      const auto& f = T.rc[static_cast<std::size_t>(t)];
      a[t] = -ir2 * (2.0 * R[r[1]] * a[r[5]] + a[r[6]] + 2.0 * R[r[2]] * a[r[7]] + a[r[8]] +
                     f[0] * R[r[0]] * a[r[3]] + f[1] * a[r[4]]);
    }
    const double* M = &moments_[c.moments];
    for (int t = 0; t < T.nm; ++t) {
      const std::size_t q = static_cast<std::size_t>(t);
      const double m = M[q];
      const auto& i1 = T.up1[q];
      const auto& f1 = T.f1[q];
      eu[0] += m * f1[0] * a[i1[0]];
      eu[1] += m * f1[1] * a[i1[1]];
      eu[2] += m * f1[2] * a[i1[2]];
      if (g) {
        const auto& i2 = T.up2[q];
        const auto& f2 = T.f2[q];
        for (int e = 0; e < 6; ++e) eg[e] += m * f2[static_cast<std::size_t>(e)] * a[i2[static_cast<std::size_t>(e)]];
      }
    }
  }
  flush();
  u[0] -= kInv4pi * eu[0];
  u[1] -= kInv4pi * eu[1];
  u[2] -= kInv4pi * eu[2];
  if (g) {
    constexpr int map[9] = {0, 1, 2, 1, 3, 4, 2, 4, 5};
    for (int e = 0; e < 9; ++e) g[e] -= kInv4pi * eg[map[e]];
  }
}

}  // namespace swirl::aero
