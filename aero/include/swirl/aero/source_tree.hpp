#pragma once
// A treecode for the velocity of point sources (the surface panels' sources seen from wake
// points, panel_detail::SourcePanels), with the near-zone search that finds the panels whose
// closer forms replace their point.
//
// Kernel: a source of strength q (m^3/s) at x induces u(P) = q/(4 pi) r/|r|^3, r = P - x, the
// gradient of phi = -q/(4 pi |r|) (kernels::point_sources, which the leaves use).
//
// Tree: binary, each cluster split at the middle of the longest side of its sources' tight box
// (as the particles' FMM, fmm.hpp; by count deeper than kMaxDepth or where all sources share
// the coordinate), leaves of at most kLeaf sources; the sources are stored in
// tree order, so a leaf, and a run of leaves, is one contiguous range.
//
// Far field: a cluster with centre c (its box centre), radius rho (its farthest source from c)
// and multipoles m_k = sum_j q_j (x_j - c)^k (all k = (k1, k2, k3), |k| <= order) is accepted at
// P when rho < theta |R|, R = P - c, and it holds more than kMinExpand sources (a smaller one is
// cheaper summed directly). Taylor expansion of 1/|R - d| about R:
//   sum_j q_j / |P - x_j| = sum_k (-1)^|k| m_k a_k(R),   a_k = D^k (1/|R|) / k!,
//   u_i  = -1/(4 pi) sum_k (-1)^|k| m_k (k_i + 1) a_{k + e_i},
//   du_i/dP_j = -1/(4 pi) sum_k (-1)^|k| m_k [(k + e_i + e_j)! / k!] a_{k + e_i + e_j},
// the a_k to degree order + 2 from the recurrence (derived from |R|^2 grad f = -R f, f = 1/|R|;
// i: the first direction with k_i >= 1)
//   |R|^2 a_k = -[ sum_{j != i} (2 R_j a_{k - e_j} + a_{k - 2 e_j})
//                  + (2 k_i - 1)/k_i R_i a_{k - e_i} + (k_i - 1)/k_i a_{k - 2 e_i} ].
// A cluster's truncation error falls as (rho/|R|)^(order + 1); theta = 0 accepts no cluster,
// which makes the sum the direct one over the same sources (in tree order).
//
// Settings, by measurement (swirl bench, "body point sources"): one expansion costs about as
// much as a few hundred direct interactions (the direct kernel is vectorised, the expansion is
// not), hence order 4 and no cluster of kMinExpand sources or fewer expanded; theta 0.2 keeps
// the rms error below the fast summation's 1e-4 for velocity and gradient even where sources of
// random sign cancel far away (test_panels: 2.8e-5 / 6.1e-5 at points 1 m or more from the sheet;
// theta 0.25 gave 1.2e-4 / 3.1e-4). Against direct summation, with the images, at 16384 wake
// points: 576 sources 0.96 times as fast, 3072 sources 1.8 to 1.9 times, 12288 sources 4.1 times
// (rms velocity error 1.5e-8, 1.4e-6, 5.8e-6).
//
// Images (y = 0): the images of the sources induce M u(M P) and M grad(M P) M at P,
// M = diag(1, -1, 1), so they are evaluated at the reflected target against the same tree.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace swirl::aero {

class PointSourceTree {
public:
  static constexpr int kLeaf = 16;        ///< most sources in a leaf
  static constexpr int kMinExpand = 300;  ///< this many sources or fewer: summed directly
  static constexpr int kOrder = 4;        ///< multipole order (total degree)
  static constexpr double kTheta = 0.2;   ///< default opening ratio
  static constexpr int kMaxDepth = 32;    ///< to this depth clusters split at the middle, deeper by count

  PointSourceTree() = default;
  /// n sources at (x, y, z) with strengths q; near[k] >= 0: source k's near radius (the distance
  /// within which for_each_near reports it; empty: no near zones); theta: the opening ratio, in
  /// [0, 1) (std::invalid_argument otherwise); min_expand: at least kLeaf.
  PointSourceTree(const double* x, const double* y, const double* z, const double* q, std::size_t n,
                  const std::vector<double>& near, double theta, int min_expand = kMinExpand);

  /// Adds the velocity at P of every source (mirror: of their images in y = 0) into u[3] and,
  /// when g is not null, its gradient du_i/dP_j into g[3 i + j].
  void add(const double P[3], bool mirror, double u[3], double* g) const;

  /// Calls f(k) for every source k (index as given) whose distance from P may be within its near
  /// radius (a superset: clusters are culled by their bounding spheres, the caller tests each k),
  /// in tree order.
  template <class F>
  void for_each_near(const double P[3], F&& f) const {
    if (nodes_.empty()) return;
    std::int32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& c = nodes_[static_cast<std::size_t>(stack[--top])];
      const double dx = P[0] - c.c[0], dy = P[1] - c.c[1], dz = P[2] - c.c[2];
      if (c.near < 0.0 || dx * dx + dy * dy + dz * dz > c.near * c.near) continue;
      if (c.left < 0) {
        for (std::uint32_t s = c.begin; s < c.end; ++s) f(perm_[s]);
      } else {
        stack[top++] = c.left + 1;
        stack[top++] = c.left;
      }
    }
  }

  std::size_t node_count() const { return nodes_.size(); }

private:
  struct Node {
    double c[3] = {0, 0, 0};
    double rho = 0.0, near = -1.0;  // farthest source from c; farthest near zone's reach (-1: none)
    std::uint32_t begin = 0, end = 0;
    std::int32_t left = -1;         // children left, left + 1; -1: a leaf
    std::uint32_t moments = 0;      // offset of (-1)^|k| m_k in moments_
  };
  void add_at(const double P[3], double u[3], double* g) const;

  double theta_ = kTheta;
  std::uint32_t min_expand_ = kMinExpand;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> perm_;     // tree position -> source index
  std::vector<double> x_, y_, z_, q_;   // in tree order
  std::vector<double> moments_;
};

}  // namespace swirl::aero
