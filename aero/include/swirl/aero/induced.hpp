#pragma once
// Induced velocity: the kernels (free functions over contiguous arrays) and the one interface
// through which the solver asks for velocities, with a direct OpenMP evaluator and its plain
// scalar reference twin. No hidden factors: every 1/(4 pi) is inside the kernels below.
//
// Sources (all in the global frame G, SI units):
//  * straight vortex segments A -> B of circulation Gamma (m^2/s), regularised with the particles'
//    own kernel (below) of core eps (m), integrated along the segment in closed form: with t the
//    unit tangent, r1 = P - A, r2 = P - B, xi_1 = -r1.t, xi_2 = -r2.t, h = |t x r1| (the distance
//    from the line), C = h^2 + eps^2, R_i = sqrt(xi_i^2 + C), u_i = xi_i / R_i,
//      u(P) = Gamma/(4 pi) Phi t x r1,   Phi = [u]/C + 3/2 eps^2 [u - u^3/3]/C^2,
//    brackets: the value at B minus the value at A (kernels.cpp writes them without cancellation
//    where both ends lie on one side of the foot of P). eps = 0 is the singular Biot-Savart law
//    (Katz & Plotkin eq. 10.115); a long segment at distance h gives
//    u = Gamma/(2 pi) h (h^2 + 2 eps^2)/(h^2 + eps^2)^2, within (eps/h)^4 of the singular law,
//    as a particle's velocity is. So the segments' far field is the particles' far field, and the
//    fast multipole method carries segments as particles placed at Gauss points (fmm.hpp).
//    u = 0 when |r1|^2, |r2|^2, |r0|^2 or C is below 1e-300, and u = 0 (and its gradient) when
//    |r1 x r2| <= 1e-10 |r1| |r2|: P on the segment's line, where the velocity is zero but the
//    computed cross product is roundoff, which a small eps would turn into roundoff / eps^2 (a
//    lifting line's own and collinear neighbouring segments at its control points; a straight
//    lattice row's midpoints). A point off the line by h has |r1 x r2| = h |r0|, so only h below
//    1e-10 |r1| |r2| / |r0| is affected. (With a core the true gradient on the line is not zero,
//    Gamma/(4 pi) Phi (t x e_j); the rule drops it for the rare target exactly on a segment's line.)
//    Gradient: Phi depends on P through xi_i (dxi_i/dP = -t) and C (dC/dP = 2 (r1 + xi_1 t)):
//      dPhi/dxi_i = +-(R_i^-3 + 3/2 eps^2 R_i^-5),  dPhi/dC = -3/2 J5 - 15/4 eps^2 J7,
//      J5 = [u - u^3/3]/C^2,  J7 = [u - 2u^3/3 + u^5/5]/C^3,
//      du_i/dP_j = Gamma/(4 pi) ((t x r1)_i dPhi/dP_j + Phi (t x e_j)_i).
//    The lattice's influence coefficients (kernels::segments_each, with a guard core of 1e-6 of
//    the chord) keep Rosenhead's smoothing, u = Gamma/(4 pi) (r1 x r2) r0.(r1/|r1| - r2/|r2|) /
//    (|r1 x r2|^2 + eps^2 |r0|^2): at the guard's size both are the singular law.
//  * vortex particles (particles.hpp) with the high-order algebraic kernel of Winckelmans &
//    Leonard (1993):
//      zeta(rho) = 15/(8 pi) (rho^2 + 1)^(-7/2),   rho = |r| / sigma,
//      u(P)  = 1/(4 pi) (rho^2 + 5/2) / (sigma^3 (rho^2 + 1)^(5/2)) alpha x r,   r = P - x_p,
//    which tends to the singular Biot-Savart law alpha x r / (4 pi |r|^3) for |r| >> sigma.
//    Gradient: with F(s) = (s + 5/2)(s + 1)^(-5/2) / (4 pi sigma^3), s = rho^2,
//      du_i/dx_j = F'(s) (2 r_j / sigma^2) (alpha x r)_i + F(s) eps_ikj alpha_k,
//      F'(s) = -(3/2 s + 21/4)(s + 1)^(-7/2) / (4 pi sigma^3).
//  * mirror_y: every source also has its image in the plane y = 0 (root: symmetry). The image of
//    a vortex element is the reflection with the sense reversed: points (x, -y, z), vorticity
//    (-w_x, w_y, -w_z); for a segment the image runs from B' to A'.
#include <cstddef>
#include <span>

namespace swirl::aero {

/// Straight segments as a structure of arrays (n entries each) with one core radius.
struct SegmentSpan {
  std::span<const double> ax, ay, az, bx, by, bz, gamma;
  double eps = 0.0;  ///< core radius, m
  std::size_t size() const { return gamma.size(); }
};

/// Particles as a structure of arrays (n entries each).
struct ParticleSpan {
  std::span<const double> x, y, z, ax, ay, az, sigma;
  std::size_t size() const { return x.size(); }
};

/// Everything that induces velocity, seen by one set of targets.
struct SourceSpan {
  SegmentSpan segments;
  ParticleSpan particles;
  bool mirror_y = false;
  /// More segments, each span with its own core radius (another component's lines summed in the
  /// same evaluation); every evaluator treats each as it treats `segments`.
  std::span<const SegmentSpan> more_segments;
};

/// Target points and where to write. gradient: 9 per target, row-major du_i/dx_j (or empty).
/// Velocities are written (not accumulated); the free stream is not included.
struct TargetSpan {
  std::span<const double> x, y, z;
  std::span<double> u, v, w;
  std::span<double> gradient;  ///< empty: no gradient
  std::size_t size() const { return x.size(); }
};

/// The one induced-velocity interface. The gradient covers every source (particles and the
/// segments, whose analytic gradient is in kernels.cpp and in the scalar twin).
class InducedVelocity {
public:
  virtual ~InducedVelocity() = default;
  virtual void evaluate(const SourceSpan& sources, const TargetSpan& targets) const = 0;
};

/// Direct summation, OpenMP-parallel over targets. Each target sums its sources in a fixed
/// order, so the result is bit-identical for any thread count.
class DirectEvaluator final : public InducedVelocity {
public:
  void evaluate(const SourceSpan& sources, const TargetSpan& targets) const override;
};

/// The plain scalar reference twin (Eigen vectors, one thread), for tests.
class ScalarReferenceEvaluator final : public InducedVelocity {
public:
  void evaluate(const SourceSpan& sources, const TargetSpan& targets) const override;
};

/// Every segment of s and, with mirror_y, their images at P: adds into u[3] and (g not null) g[9].
void add_segments(const SegmentSpan& s, bool mirror_y, const double P[3], double u[3], double* g);

// ---- single-interaction kernels (exposed for tests) -------------------------------------------

/// Velocity at P of the segment A -> B (equation above). Adds into u[3].
void segment_velocity(const double P[3], const double A[3], const double B[3], double gamma,
                      double eps, double u[3]);

/// Velocity at P of one particle at X with strength alpha and core sigma. Adds into u[3]; when
/// grad is not null adds du_i/dx_j into grad[3 i + j].
void particle_velocity(const double P[3], const double X[3], const double alpha[3], double sigma,
                       double u[3], double* grad);

/// The smoothed 2D core that a straight line of these particles forms, and the equivalent
/// uniform (Rankine) core: a line of particles with core sigma has the self-induced ring speed
/// of Kelvin's uniform core of radius a = sigma exp(1/6) (see test A6 for the derivation).
inline constexpr double kelvin_core_factor = 1.1813604128656459;  // exp(1/6)

}  // namespace swirl::aero
