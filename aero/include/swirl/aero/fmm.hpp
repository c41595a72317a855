#pragma once
// Fast induced velocity of vortex particles: a Cartesian fast multipole method with dual tree
// traversal, behind the InducedVelocity interface.
//
// Why an FMM, and why Cartesian: an FMM costs O(N) (a treecode O(N log N)), and in Cartesian
// Taylor form the expansions are those of any smooth radial kernel, so the far field is the
// regularised kernel of the particles (not the singular Biot-Savart law): the velocity of the
// high-order algebraic kernel is the curl of the vector potential
//   psi(x) = sum_j alpha_j G(x - x_j),  G(r) = [(r^2 + s)^(-1/2) + s/2 (r^2 + s)^(-3/2)] / (4 pi),
// s = sigma^2 (check: -G'(r)/r is the F(r) of induced.hpp), and the Taylor coefficients of each
// power (r^2 + s)^(-nu) follow from one recurrence, derived from (r^2 + s) grad phi = -2 nu r phi:
//   (|R|^2 + s) a_k = -[ sum_{j != i} (2 R_j a_{k-e_j} + a_{k-2e_j})
//                        + (2 k_i - 2 + 2 nu)/k_i R_i a_{k-e_i} + (k_i - 2 + 2 nu)/k_i a_{k-2e_i} ],
// a_k = D^k phi(R) / k!, i any direction with k_i >= 1. The far field uses one core s = sigma_f^2,
// the rms core of all particles; a cluster whose cores differ from sigma_f (by at most
// d4 = max |sigma_j^4 - sigma_f^4|) is accepted only where the kernel mismatch,
// 15/8 d4 / r_min^4 relative, is below 1e-5 (r_min: the gap between the two boxes). Uniform cores
// (a wake: core spreading adds the same 2 nu dt to every sigma^2) put no condition; cores that
// differ by tens of per cent keep dense clouds in the near field, where the cost model then
// chooses direct summation (a first-order expansion in sigma^2 would lift this; not done). So
// particles of a few distinct cores (up to four groups, each within 1 % in sigma^2: a wing's wake
// and a rotor's, shed with their own cores) get one tree per group, each with its own far-field
// core, and the groups' sums add; particles of zero strength are left out of the trees.
//
// The method: particles and targets are sorted into adaptive trees (a cluster splits along the
// longest side of its tight box, so sheets and lines stay well shaped, in halves, or in thirds
// where that makes the leaves come out near cubes at the cluster's density: fmm_tree.cpp;
// leaves hold at most `leaf_size`). Multipoles (order p, total degree) come from the
// particles of the leaves (P2M) and the children (M2M); a dual traversal pairs target and source
// clusters: a pair is well separated when (r_t + r_s) < theta d (r: half diagonal, d: distance
// of the centres) and then becomes a multipole-to-local translation (M2L); two leaves that are not
// become a direct sum (P2P: kernels::particles_lanes, a leaf's targets eight at a time, one per
// SIMD lane, against each merged range of source particles); otherwise the larger cluster is
// split. Locals pass down (L2L) and are evaluated with their first and second derivatives at the
// targets (L2P): u = curl psi, grad u from the Hessian of psi (each leaf's local expansion becomes
// the polynomials of its 9 first and 18 second derivatives once, evaluated eight targets at a time). Images in y = 0 (mirror_y): the
// images' velocity at P is M u(M P) and their gradient M grad(M P) M, M = diag(1, -1, 1), so the
// reflected targets are evaluated against the one tree.
//
// Segments (lattice, wake panels' edges, lifting lines: a few thousand) are regularised with the
// particles' kernel integrated along them (induced.hpp), so their far field is that of particles:
// each enters the trees as three particles at its Gauss-Legendre points (strength Gamma w_g (B - A),
// core eps), whose sum is the segment's closed form to about (L/2d)^6 at a distance d. A target
// whose distance from a segment's midpoint, counting the core, sqrt(d^2 + eps^2), is below 2 L gets
// the closed form instead (the Gauss points' share, summed by the FMM, is subtracted exactly): the
// near zones are found through a bounding-volume tree over the segments. The Gauss points share
// the particles' tree when their core is the particles' (within 1 % in sigma^2: the wake lines of
// panels and rotors), and have a tree of their own otherwise (a lattice's guard core). Segments
// without a core (eps = 0), spans with fewer than 1e6 segment-target pairs in an evaluation
// (targets counted with their mirror images; a lifting line's own control points, one ring's
// influence column; 4e6 until 2026-12-16, when short runs were up to 1.8 times faster at 1e6,
// fmm_inputs.hpp), and evaluations the cost model sums directly take the closed form at every
// target. The statistics (sources, M2L, P2P) are those of the particles' tree.
//
// Source trees kept: one time step asks for the velocity of the same particles at several target
// sets (collocation points at every coupling iteration, control points, the particles themselves),
// so the evaluator keeps its last six source trees (tree, sorted particles, multipoles; at most
// 512 MiB beyond the newest, FmmStats::kept_tree_bytes) and reuses one when the particles are the
// same value for value (FmmStats::source_trees_reused).
//
// Cost: before any expansion is formed, the plan (P2P interactions, M2L count, L2P and P2M terms)
// is costed in units of one direct interaction (weights calibrated by profiling, in fmm.cpp)
// against direct summation; when direct is cheaper (a few thousand particles) the particles are
// summed directly. Splits in two or three measured 1.5 to 2 times faster than octrees here
// (their leaves stay near leaf_size; an octree's fall to an eighth), and halves alone 1.2 to 1.3
// times slower at 1e5 and 1e6 particles in a cube, whose leaves then are 2:1:1 rods.
//
// Accuracy: one parameter, the expansion order p (default 9; theta = 0.6 and leaf size 96 were
// chosen by measurement, see swirl bench and docs/history.md: against order 8 at theta 0.55, about the
// same error with a quarter fewer direct interactions): rms relative velocity error 7e-5 to 8e-5 on
// random particles in a cube from 3e4 to 1e6 (the hardest case), 4e-5 to 6e-5 on sheets. Results do not
// depend on the thread count: every sum has a fixed order.
//
// Memory: the multipoles of every source cluster are kept; locals only at the top of the target
// tree (above its first level of 256 clusters), below which each subtree is walked depth first
// with one local per level (fmm.cpp).
#include "swirl/aero/induced.hpp"

#include <cmath>
#include <cstddef>
#include <memory>
#include <mutex>

namespace swirl::aero {

struct FmmOptions {
  int order = 9;              ///< expansion order p (total degree of multipoles and locals)
  double theta = 0.6;         ///< opening ratio of the multipole acceptance criterion
  int leaf_size = 96;         ///< most particles in a leaf
  std::size_t check_samples = 0;  ///< > 0: every evaluation also sums this many targets directly
};

/// Figures of the last evaluation and, with check_samples, the running error against direct.
struct FmmStats {
  std::size_t sources = 0, targets = 0, source_clusters = 0, target_clusters = 0;
  std::size_t m2l = 0, p2p_pairs = 0;
  double p2p_interactions = 0.0;
  int source_depth = 0, leaf_size = 0, order = 0;
  bool direct = false;         ///< the cost model chose direct summation (few particles)
  std::size_t bytes = 0;       ///< trees, sorted particles, expansions, lists of the last call
  double build_s = 0.0, evaluate_s = 0.0;
  /// where the time of the last evaluation went: expansions up the source tree (P2M, M2M),
  /// translations and down the target tree (M2L, L2L), the target leaves (L2P and P2P); the last
  /// two run interleaved, and their pass's wall time is split between them in the ratio of the
  /// threads' own time in each
  double upward_s = 0.0, downward_s = 0.0, leaves_s = 0.0;
  /// segments: Gauss points carried with the particles, target-segment pairs in each other's near
  /// zone (closed form instead), and the time of that correction, s
  std::size_t segment_points = 0, near_pairs = 0;
  double near_s = 0.0;
  bool segment_tree = false;   ///< the segments had a tree of their own (their core differs from the particles')
  std::size_t core_groups = 0; ///< particle trees: one per group of equal cores (fmm_inputs.cpp), 1 when they spread
  std::size_t source_trees_reused = 0;  ///< source trees of an earlier evaluation with the same particles, reused
  std::size_t kept_tree_bytes = 0;  ///< what the kept source trees hold after the evaluation (at most 6, 512 MiB beyond the newest)
  // check (accumulated over all evaluations since construction)
  std::size_t checked = 0;     ///< sampled targets compared with direct summation
  double sum_err2 = 0.0, sum_ref2 = 0.0;  ///< sum |u_fast - u_direct|^2, sum |u_direct|^2
  double max_err = 0.0;        ///< largest |u_fast - u_direct| of one target, m/s
  double rms_relative() const { return sum_ref2 > 0 ? std::sqrt(sum_err2 / sum_ref2) : 0.0; }
  /// the largest error of one target relative to the rms sampled velocity
  double max_relative() const {
    return sum_ref2 > 0 ? max_err / std::sqrt(sum_ref2 / static_cast<double>(checked)) : 0.0;
  }
};

struct FmmSourceCache;  // the last few source trees, reused for the same particles (fmm_method.hpp)

class FmmEvaluator final : public InducedVelocity {
public:
  explicit FmmEvaluator(FmmOptions o = {});
  void evaluate(const SourceSpan& sources, const TargetSpan& targets) const override;
  const FmmOptions& options() const { return opt_; }
  FmmStats stats() const;

private:
  FmmOptions opt_;
  mutable std::mutex mu_;
  mutable FmmStats stats_;
  std::shared_ptr<FmmSourceCache> cache_;
};

}  // namespace swirl::aero
