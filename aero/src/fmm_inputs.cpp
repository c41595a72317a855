// What enters the particles' FMM besides the particles (fmm_inputs.hpp).
#include "fmm_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace swirl::aero::fmm_detail {

SegmentZones::SegmentZones(const SegmentSpan& sg) {
  const std::size_t ns = sg.size();
  mx.resize(ns); my.resize(ns); mz.resize(ns); r2.resize(ns); perm.resize(ns);
  const double e2 = sg.eps * sg.eps;
  for (std::size_t k = 0; k < ns; ++k) {
    mx[k] = 0.5 * (sg.ax[k] + sg.bx[k]);
    my[k] = 0.5 * (sg.ay[k] + sg.by[k]);
    mz[k] = 0.5 * (sg.az[k] + sg.bz[k]);
    const double lx = sg.bx[k] - sg.ax[k], ly = sg.by[k] - sg.ay[k], lz = sg.bz[k] - sg.az[k];
    r2[k] = std::max(0.0, kNear * kNear * (lx * lx + ly * ly + lz * lz) - e2);
    perm[k] = static_cast<std::uint32_t>(k);
  }
  nodes.reserve(2 * ns / 4 + 2);
  build(0, static_cast<std::uint32_t>(ns));
}

std::int32_t SegmentZones::build(std::uint32_t b, std::uint32_t e) {
  const std::int32_t id = static_cast<std::int32_t>(nodes.size());
  nodes.push_back(Node{});
  Node nd;
  nd.begin = b;
  nd.end = e;
  double clo[3] = {1e300, 1e300, 1e300}, chi[3] = {-1e300, -1e300, -1e300};
  for (int d = 0; d < 3; ++d) { nd.lo[d] = 1e300; nd.hi[d] = -1e300; }
  for (std::uint32_t j = b; j < e; ++j) {
    const std::uint32_t k = perm[j];
    const double m[3] = {mx[k], my[k], mz[k]}, r = std::sqrt(r2[k]);
    for (int d = 0; d < 3; ++d) {
      nd.lo[d] = std::min(nd.lo[d], m[d] - r);
      nd.hi[d] = std::max(nd.hi[d], m[d] + r);
      clo[d] = std::min(clo[d], m[d]);
      chi[d] = std::max(chi[d], m[d]);
    }
  }
  if (e - b > 8) {
    int ax = 0;
    for (int d = 1; d < 3; ++d)
      if (chi[d] - clo[d] > chi[ax] - clo[ax]) ax = d;
    const std::vector<double>& key = ax == 0 ? mx : ax == 1 ? my : mz;
    const std::uint32_t mid = b + (e - b) / 2;
    std::nth_element(perm.begin() + b, perm.begin() + mid, perm.begin() + e,
                     [&](std::uint32_t i, std::uint32_t j) { return key[i] < key[j] || (key[i] == key[j] && i < j); });
    nd.left = build(b, mid);
    nd.right = build(mid, e);
  }
  nodes[static_cast<std::size_t>(id)] = nd;
  return id;
}

// the segments whose near zone holds q, in a fixed order
void SegmentZones::near(const double q[3], std::vector<std::uint32_t>& out) const {
  out.clear();
  if (nodes.empty()) return;
  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& nd = nodes[static_cast<std::size_t>(stack[--top])];
    if (q[0] < nd.lo[0] || q[0] > nd.hi[0] || q[1] < nd.lo[1] || q[1] > nd.hi[1] || q[2] < nd.lo[2] ||
        q[2] > nd.hi[2])
      continue;
    if (nd.left < 0) {
      for (std::uint32_t j = nd.begin; j < nd.end; ++j) {
        const std::uint32_t k = perm[j];
        const double dx = q[0] - mx[k], dy = q[1] - my[k], dz = q[2] - mz[k];
        if (dx * dx + dy * dy + dz * dz < r2[k]) out.push_back(k);
      }
    } else {
      stack[top++] = nd.right;
      stack[top++] = nd.left;
    }
  }
}

std::vector<CoreGroup> core_groups(const ParticleSpan& P) {
  const std::size_t n = P.size();
  std::vector<CoreGroup> groups;
  auto live = [&](std::size_t i) { return P.ax[i] != 0.0 || P.ay[i] != 0.0 || P.az[i] != 0.0; };
  // each group's smallest sigma^2: the smallest of all, then repeatedly the smallest beyond the
  // last group's reach (1 + kCoreGroupSpread times its smallest). This is the scan of the sorted
  // values without the sort: a wake whose every cohort has spread its core to its own value has
  // as many distinct cores as particles, and sorting them was a serial share of every evaluation.
  std::vector<double> first;
  // a non-finite core: one group of every particle, so that the evaluation passes it on to the
  // velocities (where the run's non-finite check stops it) instead of leaving the particle out
  bool finite = true;
  for (std::size_t i = 0; i < n && finite; ++i)
    if (live(i) && !std::isfinite(P.sigma[i] * P.sigma[i])) finite = false;
  double reach = -std::numeric_limits<double>::infinity();
  while (finite && first.size() <= kMaxCoreGroups) {
    double m = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      const double s2 = P.sigma[i] * P.sigma[i];
      if (s2 > reach && s2 < m && live(i)) m = s2;
    }
    if (!(m < std::numeric_limits<double>::infinity())) break;
    first.push_back(m);
    reach = (1.0 + kCoreGroupSpread) * m;
  }
  if (finite && first.empty()) return groups;
  const bool one = !finite || first.size() > kMaxCoreGroups;
  groups.resize(one ? 1 : first.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!live(i)) continue;  // zero strength
    const double s2 = P.sigma[i] * P.sigma[i];
    std::size_t g = 0;
    if (!one)
      while (g + 1 < first.size() && first[g + 1] <= s2) ++g;
    groups[g].index.push_back(static_cast<std::uint32_t>(i));
    groups[g].s2mean += s2;
  }
  for (CoreGroup& g : groups) g.s2mean /= static_cast<double>(g.index.size());
  return groups;
}

GroupParticles::GroupParticles(const ParticleSpan& P, const std::vector<std::uint32_t>& idx, std::size_t extra) {
  const std::size_t m = idx.size() + extra;
  for (auto* v : {&x, &y, &z, &ax, &ay, &az, &s}) v->resize(m);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const std::uint32_t i = idx[k];
    x[k] = P.x[i]; y[k] = P.y[i]; z[k] = P.z[i];
    ax[k] = P.ax[i]; ay[k] = P.ay[i]; az[k] = P.az[i];
    s[k] = P.sigma[i];
  }
}

}  // namespace swirl::aero::fmm_detail
