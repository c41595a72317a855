#pragma once
// Internal to swirl_aero: the adaptive trees of the particles' FMM (fmm.hpp states the
// method) and the allocator of its large arrays. Built with fmm.cpp for the host's vector
// instructions (aero/CMakeLists.txt).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <span>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace swirl::aero::fmm_detail {

// Large work arrays (the expansions: tens to hundreds of MB at 1e6 particles) in 2 MiB pages
// where the kernel allows it (transparent huge pages on request): the M2L reads multipoles from
// all over them, and each 4 KiB page is a first-touch fault. Measured at 1e6 particles in a
// cube: the upward and downward passes 5 % (leaves of 128) to 20 % (leaves of 64) faster.
template <class T>
struct BigAlloc {
  using value_type = T;
  static constexpr std::size_t kPage = std::size_t(2) << 20;
  BigAlloc() = default;
  template <class U>
  BigAlloc(const BigAlloc<U>&) {}
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    void* p = nullptr;
    if (bytes >= 2 * kPage) {
      const std::size_t size = (bytes + kPage - 1) / kPage * kPage;
      p = std::aligned_alloc(kPage, size);
#ifdef MADV_HUGEPAGE
      if (p) madvise(p, size, MADV_HUGEPAGE);  // advice only: without it, ordinary pages
#endif
    } else {
      p = std::malloc(bytes > 0 ? bytes : 1);
    }
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) { std::free(p); }
  // Elements are default-initialised: resize(n) leaves doubles and indices unset, so a large array
  // is not zeroed by one thread before the threads write it (every array that needs zeros gets
  // them from assign or assign_parallel, or has them written explicitly); the pages are then first
  // touched by the threads that fill them.
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
  template <class U>
  bool operator==(const BigAlloc<U>&) const { return true; }
};
template <class T>
using BigVector = std::vector<T, BigAlloc<T>>;

// v = n copies of value, written in static blocks by the threads when the array is large
void assign_parallel(BigVector<double>& v, std::size_t n, double value);

// ---- adaptive trees ------------------------------------------------------------------------------

struct Cluster {
  double lo[3], hi[3];  // tight bounding box, m
  double c[3];          // centre of the box: the expansion centre
  double R2;            // squared half diagonal
  std::uint32_t begin, end;
  std::int32_t first_child = -1, nchild = 0, parent = -1;
  std::uint32_t size() const { return end - begin; }
  bool leaf() const { return nchild == 0; }
};

struct Points {
  std::span<const double> x, y, z;
  std::size_t size() const { return x.size(); }
};

// The adaptive tree over points: clusters in breadth-first order (root first), the permutation
// that sorts the points into tree order, and the points' coordinates in that order.
struct Clusters {
  std::vector<Cluster> cl;
  BigVector<std::uint32_t> perm;
  std::vector<int> level;
  std::vector<std::size_t> level_begin;  // the first cluster of each level, then cl.size()
  BigVector<double> x, y, z;  // the points in tree order (callers may move them out)
  int depth = 0;
  std::size_t leaves = 0;
};

// Level by level: the clusters of one level are split in parallel (each sorts its own range of the
// permutation and of the coordinates, which travel with it so that every pass reads memory in
// order), then their children are appended in the clusters' order, so the tree is the one a
// serial breadth-first build gives, whatever the thread count.
Clusters build_clusters(const Points& P, int leaf_size);

// Trees split their work into tasks below their first level of kTaskClusters clusters or more
// (the traversal's subtrees, the downward pass's depth-first walks).
inline constexpr std::size_t kTaskClusters = 256;

// The first level of a tree with kTaskClusters clusters or more, as the range [begin, end) of its
// clusters (BFS order: each level is contiguous); {size, size} when no level is that wide.
std::pair<std::size_t, std::size_t> first_wide_level(const Clusters& C);

}  // namespace swirl::aero::fmm_detail
