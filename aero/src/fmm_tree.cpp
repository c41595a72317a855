#include "fmm_tree.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace swirl::aero::fmm_detail {

namespace {

// the tight box of points [c.begin, c.end) of coordinates already in tree order
void tight_box(const double* x, const double* y, const double* z, Cluster& c) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::uint32_t k = c.begin; k < c.end; ++k) {
    lo[0] = std::min(lo[0], x[k]);
    hi[0] = std::max(hi[0], x[k]);
    lo[1] = std::min(lo[1], y[k]);
    hi[1] = std::max(hi[1], y[k]);
    lo[2] = std::min(lo[2], z[k]);
    hi[2] = std::max(hi[2], z[k]);
  }
  c.R2 = 0.0;
  for (int d = 0; d < 3; ++d) {
    c.lo[d] = lo[d];
    c.hi[d] = hi[d];
    c.c[d] = 0.5 * (c.lo[d] + c.hi[d]);
    const double h = 0.5 * (c.hi[d] - c.lo[d]);
    c.R2 += h * h;
  }
}

// How many parts a cluster of m points with box sides `side` splits into along its longest side:
// 3 or 2, so that its leaves come out near cubes (squares on a sheet). Halving alone turns a cube
// into leaves that cycle with the depth through cubes, 2:1:1 rods and 2:2:1 slabs; a rod's half
// diagonal is 12 % longer than a cube's of the same volume, so the acceptance test keeps about
// 1.5 times as many leaves in its near field (at 1e6 particles in a cube: 6655 direct interactions
// a target against 5343, see swirl bench). The rule: the side h of a leaf of leaf_size points at
// the cluster's density (in the dimension its points fill: a side shorter than half of h is
// dropped, so a sheet's leaves are squares), the count n = longest / h of leaves along the longest
// side, rounded up to the next number of the form 2^a 3^b, and three parts when it has a factor 3.
int split_parts(const double side[3], std::uint32_t m, int leaf_size) {
  double s[3] = {side[0], side[1], side[2]};
  std::sort(s, s + 3, [](double a, double b) { return a > b; });
  if (!(s[0] > 0.0)) return 2;
  // in units of the longest side, so that no product over- or underflows
  const double a = s[1] / s[0], b = s[2] / s[0];
  const double f = static_cast<double>(leaf_size) / static_cast<double>(m);
  double h = std::cbrt(a * b * f);
  if (b <= 0.5 * h) {  // <=: a plane (b = 0, h = 0) is a sheet
    h = std::sqrt(a * f);
    if (a <= 0.5 * h) h = f;
  }
  if (!(h > 0.0)) return 2;
  const double n = 1.0 / h;
  // the smallest 2^a 3^b at least n
  double best = INFINITY;
  bool three = false;
  for (double p3 = 1.0; p3 < 2.0 * n + 3.0; p3 *= 3.0)
    for (double p = p3; p < 2.0 * n + 3.0; p *= 2.0)
      if (p >= n && p < best) {
        best = p;
        three = p3 > 1.0;
      }
  return three ? 3 : 2;
}

}  // namespace

Clusters build_clusters(const Points& P, int leaf_size) {
  const std::size_t n = P.size();
  if (n >= std::numeric_limits<std::uint32_t>::max())
    throw std::length_error("treecode: too many particles (" + std::to_string(n) + ")");
  Clusters T;
  const bool team = n >= 16384;
  T.perm.resize(n);
  T.x.resize(n);
  T.y.resize(n);
  T.z.resize(n);
  BigVector<std::uint32_t>& perm = T.perm;
  double* const X[3] = {T.x.data(), T.y.data(), T.z.data()};
  // the partitions' scratch (each range is written before it is copied back; filled here only so
  // that its pages are first touched by the threads, like the rest)
  BigVector<std::uint32_t> tmp(n);
  BigVector<double> tx(n), ty(n), tz(n);
  const long nl0 = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (team)
  for (long q = 0; q < nl0; ++q) {
    const std::size_t i = static_cast<std::size_t>(q);
    perm[i] = tmp[i] = static_cast<std::uint32_t>(i);
    X[0][i] = tx[i] = P.x[i];
    X[1][i] = ty[i] = P.y[i];
    X[2][i] = tz[i] = P.z[i];
  }
  T.cl.reserve(6 * (n / std::max(leaf_size, 1)) + 16);  // leaves down to a third of leaf_size
  Cluster root;
  root.begin = 0;
  root.end = static_cast<std::uint32_t>(n);
  tight_box(X[0], X[1], X[2], root);
  T.cl.push_back(root);
  T.level.assign(1, 0);
  // per cluster of the level: the children's ranges (two or three, along the longest side of the
  // box, split_parts(); the code allows up to 8 children; empty parts are dropped)
  struct Split {
    std::array<std::uint32_t, 8> start{}, count{};
    int nchild = 0;
  };
  std::vector<Split> sp;
  for (std::size_t a = 0; a < T.cl.size();) {
    const std::size_t b = T.cl.size();
    T.level_begin.push_back(a);
    T.depth = T.level[a];
    sp.assign(b - a, Split{});
    const long nl = static_cast<long>(b - a);
#pragma omp parallel for schedule(dynamic, 8) if (team)
    for (long q = 0; q < nl; ++q) {
      const Cluster& c = T.cl[a + static_cast<std::size_t>(q)];
      Split& out = sp[static_cast<std::size_t>(q)];
      const std::uint32_t m = c.end - c.begin;
      double side[3], longest = 0.0;
      for (int d = 0; d < 3; ++d) {
        side[d] = c.hi[d] - c.lo[d];
        longest = std::max(longest, side[d]);
      }
      if (m <= static_cast<std::uint32_t>(leaf_size) || !(longest > 0.0)) continue;
      int dmax = 0;
      for (int d = 1; d < 3; ++d)
        if (side[d] > side[dmax]) dmax = d;
      const double* v = X[dmax];
      // halves at the middle, thirds at the third points of the tight box (cuts computed once, so
      // both passes below put every point in the same part)
      const int parts = split_parts(side, m, leaf_size);
      const double mid = c.c[dmax], t1 = c.lo[dmax] + side[dmax] / 3.0, t2 = c.lo[dmax] + 2.0 * side[dmax] / 3.0;
      auto part = [&](double val) -> int {
        if (parts == 2) return val > mid ? 1 : 0;
        return val < t1 ? 0 : (val < t2 ? 1 : 2);
      };
      std::uint32_t cnt[3] = {0, 0, 0};
      for (std::uint32_t k = c.begin; k < c.end; ++k) ++cnt[part(v[k])];
      // points a few ulps apart: the middle rounds onto an end and one half would take them all,
      // the same range again (for ever); such a cluster stays a leaf (thirds put the two ends
      // apart whenever a third of the side is representable beside lo)
      int nonempty = 0;
      for (int r = 0; r < parts; ++r) nonempty += cnt[r] > 0 ? 1 : 0;
      if (nonempty < 2) continue;
      std::uint32_t pos[3];
      std::uint32_t acc = c.begin;
      for (int r = 0; r < parts; ++r) {
        out.count[r] = cnt[r];
        out.start[r] = acc;
        pos[r] = acc;
        acc += cnt[r];
      }
      out.nchild = nonempty;
      // stable partition of the range: the parts in order
      for (std::uint32_t k = c.begin; k < c.end; ++k) {
        const std::uint32_t j = pos[part(v[k])]++;
        tmp[j] = perm[k];
        tx[j] = X[0][k];
        ty[j] = X[1][k];
        tz[j] = X[2][k];
      }
      std::copy(tmp.begin() + c.begin, tmp.begin() + c.end, perm.begin() + c.begin);
      std::copy(tx.begin() + c.begin, tx.begin() + c.end, X[0] + c.begin);
      std::copy(ty.begin() + c.begin, ty.begin() + c.end, X[1] + c.begin);
      std::copy(tz.begin() + c.begin, tz.begin() + c.end, X[2] + c.begin);
    }
    // the children's places, in the clusters' order
    std::size_t next = b;
    for (std::size_t q = 0; q < sp.size(); ++q) {
      Cluster& c = T.cl[a + q];
      if (sp[q].nchild == 0) {
        ++T.leaves;
        continue;
      }
      c.first_child = static_cast<std::int32_t>(next);
      c.nchild = sp[q].nchild;
      next += static_cast<std::size_t>(sp[q].nchild);
    }
    T.cl.resize(next);
    const int child_level = T.level[a] + 1;
    T.level.resize(next, child_level);
#pragma omp parallel for schedule(dynamic, 8) if (team)
    for (long q = 0; q < nl; ++q) {
      const std::size_t k = a + static_cast<std::size_t>(q);
      const Split& s2 = sp[static_cast<std::size_t>(q)];
      if (s2.nchild == 0) continue;
      std::size_t j = static_cast<std::size_t>(T.cl[k].first_child);
      for (int r = 0; r < 8; ++r) {
        if (s2.count[r] == 0) continue;
        Cluster& ch = T.cl[j++];
        ch.begin = s2.start[r];
        ch.end = s2.start[r] + s2.count[r];
        ch.parent = static_cast<std::int32_t>(k);
        tight_box(X[0], X[1], X[2], ch);
      }
    }
    a = b;
  }
  T.level_begin.push_back(T.cl.size());
  return T;
}

void assign_parallel(BigVector<double>& v, std::size_t n, double value) {
  v.resize(n);
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (n >= 65536)
  for (long i = 0; i < nl; ++i) v[static_cast<std::size_t>(i)] = value;
}

std::pair<std::size_t, std::size_t> first_wide_level(const Clusters& C) {
  for (std::size_t l = 0; l + 1 < C.level_begin.size(); ++l)
    if (C.level_begin[l + 1] - C.level_begin[l] >= kTaskClusters) return {C.level_begin[l], C.level_begin[l + 1]};
  return {C.cl.size(), C.cl.size()};
}


}  // namespace swirl::aero::fmm_detail
