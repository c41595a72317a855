// The particles' source trees (fmm_method.hpp): built, and kept between evaluations.
#include "fmm_method.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <utility>

namespace swirl::aero::fmm_detail {

// The source side of an evaluation (tree, sorted particles, cores' mismatch, multipoles) depends
// on the particles alone, and one time step asks for the velocity of the same particles at
// several target sets (a surface's collocation points at every coupling iteration, a rotor's
// control points, the particles themselves): the last few source trees are kept and reused when
// the particles are the same, value for value (compared through the tree's permutation, so no
// copy is kept), with the same leaf size and order. Multipoles are formed for every cluster the
// first time a plan needs any (a later target set may need others). A tree that carries
// segments' Gauss points changes with their circulations, so in practice it is the particles'
// trees that are reused.
std::shared_ptr<SourceTree> source_tree(FmmSourceCache* cache, const Indices& I, const ParticleSpan& P, int leaf_size,
                                        bool& reused) {
  reused = false;
  const std::size_t n = P.size();
  auto same = [&](const SourceTree& e) {
    const Sources& S = e.S;
    if (e.order != I.p || e.leaf_size != leaf_size || S.x.size() != n) return false;
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t i = S.C.perm[k];
      if (S.x[k] != P.x[i] || S.y[k] != P.y[i] || S.z[k] != P.z[i] || S.ax[k] != P.ax[i] ||
          S.ay[k] != P.ay[i] || S.az[k] != P.az[i] || S.s[k] != P.sigma[i])
        return false;
    }
    return true;
  };
  if (cache) {
    std::lock_guard<std::mutex> lock(cache->m);
    for (std::size_t k = cache->entries.size(); k-- > 0;)
      if (same(*cache->entries[k])) {
        auto e = cache->entries[k];
        cache->entries.erase(cache->entries.begin() + static_cast<long>(k));
        cache->entries.push_back(e);  // most recent last
        reused = true;
        return e;
      }
  }
  auto e = std::make_shared<SourceTree>();
  e->order = I.p;
  e->leaf_size = leaf_size;
  Sources& S = e->S;
  S.C = build_clusters(Points{P.x, P.y, P.z}, leaf_size);
  S.x = std::move(S.C.x);
  S.y = std::move(S.C.y);
  S.z = std::move(S.C.z);
  S.ax.resize(n); S.ay.resize(n); S.az.resize(n); S.s.resize(n);
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (n >= 16384)
  for (long q = 0; q < nl; ++q) {
    const std::size_t k = static_cast<std::size_t>(q);
    const std::uint32_t i = S.C.perm[k];
    S.ax[k] = P.ax[i]; S.ay[k] = P.ay[i]; S.az[k] = P.az[i];
    S.s[k] = P.sigma[i];
  }
  double s2sum = 0.0;  // in tree order, by one thread: the same far-field core at any thread count
  for (std::size_t k = 0; k < n; ++k) s2sum += S.s[k] * S.s[k];
  S.sf2 = s2sum / static_cast<double>(n);
  const double sf4 = S.sf2 * S.sf2;
  S.d4.assign(S.C.cl.size(), 0.0);
  for (std::size_t k = S.C.cl.size(); k-- > 0;) {
    const Cluster& c = S.C.cl[k];
    double d4 = 0.0;
    if (c.leaf()) {
      for (std::uint32_t j = c.begin; j < c.end; ++j) {
        const double s4 = S.s[j] * S.s[j] * S.s[j] * S.s[j];
        d4 = std::max(d4, std::fabs(s4 - sf4));
      }
    } else {
      for (int q = 0; q < c.nchild; ++q) d4 = std::max(d4, S.d4[static_cast<std::size_t>(c.first_child + q)]);
    }
    // below round-off of the cores: uniform
    S.d4[k] = d4 > 1e-12 * sf4 ? d4 : 0.0;
  }
  e->bytes = 7 * n * 8 + S.C.perm.size() * 4 + S.C.cl.size() * (sizeof(Cluster) + 8 + 1 + sizeof(int)) +
             3 * static_cast<std::size_t>(I.nt) * S.C.cl.size() * 8;
  if (cache) {
    std::lock_guard<std::mutex> lock(cache->m);
    cache->entries.push_back(e);
    while (cache->entries.size() > FmmSourceCache::kEntries ||
           (cache->entries.size() > 1 && cache->bytes() > FmmSourceCache::kBytes))
      cache->entries.erase(cache->entries.begin());
  }
  return e;
}

std::size_t kept_tree_bytes(FmmSourceCache& cache) {
  std::lock_guard<std::mutex> lock(cache.m);
  return cache.bytes();
}

}  // namespace swirl::aero::fmm_detail
