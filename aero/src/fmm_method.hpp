#pragma once
// Internal to swirl_aero: the multipole method on one set of particles at one set of targets
// (fmm.cpp: traversal, passes, translations, leaves; fmm_sources.cpp: the kept source trees), as
// FmmEvaluator::evaluate (fmm_evaluator.cpp) calls it once per tree. fmm.hpp states the method.
#include "fmm_expansions.hpp"
#include "fmm_tree.hpp"
#include "swirl/aero/fmm.hpp"

#include <chrono>
#include <cstddef>
#include <memory>
#include <mutex>
#include <span>
#include <vector>

namespace swirl::aero::fmm_detail {

// A source tree: the particles sorted into their tree, the far-field core and the clusters' core
// mismatch, and (once a plan needs them) the multipoles.
struct Sources {
  Clusters C;
  BigVector<double> x, y, z, ax, ay, az, s;    // particles in tree order
  BigVector<double> M;                         // 3 nt per cluster: multipoles (-1)^|k| sum alpha (x - c)^k / k! (upward)
  std::vector<double> d4;                      // per cluster: max |sigma_j^4 - sigma_f^4|
  double sf2 = 0.0;                            // far-field core squared
};

// a source tree kept between evaluations (source_tree(), fmm_sources.cpp)
struct SourceTree {
  Sources S;
  int order = 0, leaf_size = 0;
  std::size_t bytes = 0;    // what it holds once its multipoles are formed
  std::mutex m;             // guards the multipoles, formed on first use
  bool multipoles = false;
};

}  // namespace swirl::aero::fmm_detail

namespace swirl::aero {

// The last few source trees of an evaluator (fmm_detail::source_tree).
struct FmmSourceCache {
  // at most six trees and, beyond the newest, 512 MiB (six trees of a million particles would
  // hold about 1.6 GB)
  static constexpr std::size_t kEntries = 6;
  static constexpr std::size_t kBytes = std::size_t(512) << 20;
  std::mutex m;
  std::vector<std::shared_ptr<fmm_detail::SourceTree>> entries;  // most recently used last
  std::size_t bytes() const {
    std::size_t b = 0;
    for (const auto& e : entries) b += e->bytes;
    return b;
  }
};

}  // namespace swirl::aero

namespace swirl::aero::fmm_detail {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The velocities (and with want_grad their gradients, 9 a target) of particles P at the targets
/// (qx, qy, qz), added to (qu, qv, qw, qg) in the targets' order; the first n_direct particles
/// are the group's own (the rest: segments' Gauss points, whose near zones the caller corrects).
/// Direct summation when the cost model finds it cheaper. The source tree comes from the cache
/// (reused for the same particles) or is built and kept there; st receives this tree's figures.
void fmm(const Indices& I, const FmmOptions& o, const ParticleSpan& P, std::size_t n_direct,
         std::span<const double> qx, std::span<const double> qy, std::span<const double> qz, bool want_grad,
         BigVector<double>& qu, BigVector<double>& qv, BigVector<double>& qw, BigVector<double>& qg,
         FmmStats& st, FmmSourceCache* cache);

/// The source tree of particles P (leaves of leaf_size, multipoles of order I.p, not yet formed)
/// from the cache when the same particles were seen (reused = true), else built and kept.
std::shared_ptr<SourceTree> source_tree(FmmSourceCache* cache, const Indices& I, const ParticleSpan& P, int leaf_size,
                                        bool& reused);

/// What the kept source trees hold, bytes.
std::size_t kept_tree_bytes(FmmSourceCache& cache);

}  // namespace swirl::aero::fmm_detail
