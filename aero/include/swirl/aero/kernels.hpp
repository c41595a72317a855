#pragma once
// The near-field (P2P) kernels of the induced velocity: free functions over contiguous source
// arrays (structure of arrays) and one target, written so that the compiler vectorises the loop
// over sources (`omp simd` reductions; the translation unit is built for the host's vector
// instructions, see aero/CMakeLists.txt and scripts/vectorisation_report.sh). The equations are
// those of induced.hpp; ScalarReferenceEvaluator is their plain scalar twin.
//
// Every function ADDS into u[3] and, when g is not null, into g[9] (row-major du_i/dx_j).
// Each target sums its sources in a fixed order, so results do not depend on the thread count.
#include <cstddef>

namespace swirl::aero::kernels {

/// Vortex particles (high-order algebraic kernel), n sources. mirror: the images in y = 0
/// (points (x, -y, z), strengths (-a_x, a_y, -a_z)) instead of the particles themselves.
/// Written with D = r^2 + sigma^2:  u = (r^2 + 5/2 sigma^2) D^(-5/2) / (4 pi) alpha x r.
void particles(const double* x, const double* y, const double* z, const double* ax,
               const double* ay, const double* az, const double* sigma, std::size_t n,
               bool mirror, const double P[3], double u[3], double* g);

/// Vortex particles at kTargetLanes targets at once, one per SIMD lane (the FMM's near field: a
/// leaf's targets eight at a time against each source range, so every source is loaded once for
/// eight interactions and no lane sums are reduced inside the loop). tx, ty, tz: kTargetLanes
/// target coordinates (padding lanes may repeat a target); u[3 kTargetLanes] and, when g is not
/// null, g[9 kTargetLanes] accumulate lane-minor (u[r kTargetLanes + lane]). No images. The same
/// equations as particles(), which is its twin.
inline constexpr int kTargetLanes = 8;
void particles_lanes(const double* tx, const double* ty, const double* tz, const double* x,
                     const double* y, const double* z, const double* ax, const double* ay,
                     const double* az, const double* sigma, std::size_t n, double* u, double* g);

/// The same with one core radius for all n sources (the treecode's proxy particles).
void particles_one_core(const double* x, const double* y, const double* z, const double* ax,
                        const double* ay, const double* az, double sigma, std::size_t n,
                        const double P[3], double u[3], double* g);

/// Straight vortex segments A -> B regularised with the particles' kernel (induced.hpp), n
/// sources, core eps, with the analytic gradient when g is not null. mirror: the images (B', A')
/// instead.
void segments(const double* ax, const double* ay, const double* az, const double* bx,
              const double* by, const double* bz, const double* gamma, std::size_t n, double eps,
              bool mirror, const double P[3], double u[3], double* g);

/// The velocity at P of each of n segments with unit circulation (plus its image when mirror),
/// written (not added) into vx, vy, vz: the influence coefficients of a lattice, with Rosenhead's
/// smoothing eps^2 |r0|^2 (induced.hpp; used with a guard core only).
void segments_each(const double* ax, const double* ay, const double* az, const double* bx,
                   const double* by, const double* bz, std::size_t n, double eps, bool mirror,
                   const double P[3], double* vx, double* vy, double* vz);

/// Point sources of strength q (m^3/s: a panel's source strength times its area) at (x, y, z), n
/// sources: u = q/(4 pi) r/|r|^3, du_i/dx_j = q/(4 pi) (delta_ij/|r|^3 - 3 r_i r_j/|r|^5),
/// r = P - x (the far field of surface panels; no core: a P on a source gets nothing from it).
/// mirror: the images at (x, -y, z) with the same strength instead.
void point_sources(const double* x, const double* y, const double* z, const double* q, std::size_t n,
                   bool mirror, const double P[3], double u[3], double* g);

/// out[i] = atan2(y[i], x[i]) and out[i] = log(x[i]) for i < n, several at a time where the C
/// library has vector versions (glibc's libmvec on x86-64, accurate to a few ulp; elsewhere the
/// scalar functions). The surface panels' solid angles and edge logarithms go through these; their
/// twins are the scalar std::atan2 and std::log.
void atan2_each(const double* y, const double* x, double* out, std::size_t n);
void log_each(const double* x, double* out, std::size_t n);

/// Floating-point operations per interaction as counted for the benchmark, from the source of
/// particle_sum in kernels.cpp: every add, subtract and multiply counts 1 (so a fused multiply-add
/// counts 2), a division or a square root counts 1 (the conservative convention; many N-body
/// figures count them as 4 to 10). Velocity: r (4, with the image sign), image strengths (2),
/// sigma^2 (1), r^2 (5), 1/sqrt(r^2 + s^2) (3), t^2, t^5 (3), F (4), alpha x r (9), sums (6) = 37.
/// The gradient adds G (6), G r (3), the nine G r_j c_i sums (18), the three F alpha sums (6) = 33.
inline constexpr int particle_flops_velocity = 37;
inline constexpr int particle_flops_gradient = 70;

/// A multiply-add loop that keeps the vector units busy (the benchmark's measured peak):
/// `lanes` independent accumulators updated `iterations` times. Returns a value that depends on
/// every update so nothing is optimised away; performs 2 * lanes * iterations flops.
double fma_peak_loop(long iterations, double seed);
inline constexpr int fma_peak_lanes = 64;

}  // namespace swirl::aero::kernels
