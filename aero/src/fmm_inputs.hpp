#pragma once
// Internal to swirl_aero: what enters the particles' FMM besides the particles themselves
// (fmm.hpp states the method). The segments' Gauss points and the tree of their near zones,
// where the closed form replaces the points; and the particles' core groups, one tree each.
// Built with fmm.cpp for the host's vector instructions (aero/CMakeLists.txt): no Eigen here.
#include "swirl/aero/induced.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace swirl::aero::fmm_detail {

// The segments' Gauss points (three per segment, Gauss-Legendre: the particles' kernel along the
// segment to (L/2d)^6 at distance d) and a bounding-volume tree over the segments' near zones: a
// target within kNear lengths of a segment's midpoint (counting the core, sqrt(d^2 + eps^2) below
// kNear L) gets the closed form instead of the Gauss points.
inline constexpr int kGauss = 3;
inline constexpr double kNear = 2.0;
// Per segment span, its segments x the targets (their mirror images counted) below which the
// span's closed form is summed directly: 1e6 since 2026-12-16 (4e6 before). Wall time of short
// runs on that day's machine (an Intel Xeon at 2.0 GHz; direct kernel 4.1e8 interactions/s
// against 3.3e9-3.9e9 in earlier sessions, the FMM a third as fast as then) at 4e6 / 1e6 / 3e5 /
// 1e5: the seed example's lattice, hybrid, 0.2 s: 27.7 / 15.5 / 16.2 / 14.6 s;
// examples/wing_ar8.yaml, 150 steps: 6.8 / 4.3 / 4.4 / 4.5 s; the A8 hover rotor, 288 steps:
// 16.2 / 13.8 / 13.4 / 12.7 s; the seed example fully coupled on panels, 0.1 s: 26.2 / 26.2 /
// 28.4 / 25.1 s; the Goland wing, 0.2 s: within the runs' noise (12-14.5 s). At 1e6 the loads
// agree with 4e6's to 1.3e-6 relative or closer (the hover rotor's thrust after 8 revolutions of
// a free wake; 2e-5 at 1e5).
// 1e6 rather than 1e5 (faster in three of the four runs): where the direct kernels are relatively
// faster (the earlier sessions' machine) the break-even lies higher.
inline constexpr double kSegmentPairs = 1e6;
inline constexpr double kGaussX[kGauss] = {0.5 - 0.3872983346207417, 0.5, 0.5 + 0.3872983346207417};  // sqrt(3/5)/2
inline constexpr double kGaussW[kGauss] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};

struct SegmentZones {
  struct Node {
    double lo[3], hi[3];
    std::uint32_t begin, end;
    std::int32_t left = -1, right = -1;
  };
  std::vector<double> mx, my, mz, r2;  // midpoints and squared near radii, per segment
  std::vector<std::uint32_t> perm;
  std::vector<Node> nodes;

  explicit SegmentZones(const SegmentSpan& sg);
  std::int32_t build(std::uint32_t b, std::uint32_t e);
  // the segments whose near zone holds q, in a fixed order
  void near(const double q[3], std::vector<std::uint32_t>& out) const;
  std::size_t bytes() const {
    return 4 * mx.capacity() * 8 + perm.capacity() * 4 + nodes.capacity() * sizeof(Node);
  }
};

// Particles of a few distinct cores (a wing's wake and a rotor's, each shed with its own core)
// go into one tree per core: a shared tree's far field has one core, and clusters whose cores
// differ from it pass the acceptance test only far away (fmm.hpp), so two cores 0.12 and 0.19 m
// apart would leave nearly every pair of a 10 m system in the near field. A group holds cores
// within 1 % of its smallest in sigma^2 (its remaining spread is held to the mismatch test, as in
// one tree); with more than kMaxCoreGroups groups (cores spread continuously) all particles stay
// in one tree. Each group lists its particles in input order. Particles of zero strength (targets
// carried as particles) add nothing and are left out.
inline constexpr std::size_t kMaxCoreGroups = 4;
inline constexpr double kCoreGroupSpread = 0.01;

struct CoreGroup {
  std::vector<std::uint32_t> index;
  double s2mean = 0.0;  // mean sigma^2, m^2
};

std::vector<CoreGroup> core_groups(const ParticleSpan& P);

// the particles of one group, copied in input order
struct GroupParticles {
  std::vector<double> x, y, z, ax, ay, az, s;
  GroupParticles(const ParticleSpan& P, const std::vector<std::uint32_t>& idx, std::size_t extra = 0);
  ParticleSpan span() const { return ParticleSpan{x, y, z, ax, ay, az, s}; }
};

}  // namespace swirl::aero::fmm_detail
