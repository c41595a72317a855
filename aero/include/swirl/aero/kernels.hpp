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

/// The surface panels' closed forms at kPanelLanes points at once, one a SIMD lane (px, py, pz:
/// kPanelLanes coordinates; padding lanes may repeat a point), in three passes for the vector
/// units: the arithmetic of triangle_influence (its twin) without smoothing, with the C library's
/// vector atan2 and log where it has them. Arrays per point are lane-minor: R[u kPanelLanes + lane].
/// distances_lanes: R = |X_u - P| for n nodes X.
inline constexpr int kPanelLanes = 8;
void distances_lanes(const double* x, const double* y, const double* z, std::size_t n, const double* px,
                     const double* py, const double* pz, double* R);
/// edge_logs_lanes: per edge e of n (nodes a_e, b_e, length l_e) with need[e] (else L is left),
///   L = ln((R_a + R_b + l_e) / max(R_a + R_b - l_e, 1e-14 l_e)).
void edge_logs_lanes(const int* a, const int* b, const double* l, const unsigned char* need, std::size_t n,
                     const double* R, double* L);
/// panel_far_lanes: the panels' point far field (a point source and a point doublet at the
/// centre, Katz & Plotkin 10.4): per slot s of n (centre c_s, unit normal n_s, area A_s, radius
/// far_s) and lane, with r = P - c_s and r_n = |r|, far = 1 where far_s > 0 and r_n > far_s (then
/// d = A_s (n_s . r) / (4 pi) / r_n^3, s = -A_s / (4 pi) / r_n; both 0 where far = 0).
void panel_far_lanes(const double* cx, const double* cy, const double* cz, const double* nx, const double* ny,
                     const double* nz, const double* area, const double* far, std::size_t n, const double* px,
                     const double* py, const double* pz, double* is_far, double* d, double* s);
/// atan2_each: out[i] = atan2(y[i], x[i]) for i < n, several at a time (the C library's vector
/// version where it has one).
void atan2_each(const double* y, const double* x, double* out, std::size_t n);
/// Flat triangles for triangles_lanes(): corners a, b, c (their node numbers node[0..2] in R),
/// unit normal n, and per edge e (from corner e to corner e + 1 mod 3) its number edge[e] in L,
/// its outward in-plane unit normal m_e and whether it counts (edge_ok, 1 or 0); valid (1 or 0)
/// says whether the triangle counts at all; need (1 or 0) whether any lane wants it. n entries each.
struct TriangleArrays {
  const double *ax, *ay, *az, *bx, *by, *bz, *cx, *cy, *cz;
  const double *nx, *ny, *nz;
  const double *mx[3], *my[3], *mz[3], *edge_ok[3];
  const int *node[3], *edge[3];
  const double* valid;
  const unsigned char* need;
};
/// triangles_lanes: the solid angle Omega and source potential integral S of each needed triangle
/// (unit strengths) from the node distances R and edge logarithms L: with r_e = corner_e - P,
///   Omega = -2 atan2(r_1 . (r_2 x r_3), R_1 R_2 R_3 + (r_1.r_2) R_3 + (r_1.r_3) R_2 + (r_2.r_3) R_1),
///   S = -1/(4 pi) (sum_e (m_e . r_e) L_e - h Omega),  h = (P - a) . n;
/// both 0 for an invalid triangle. Writes omega and spot (lane-minor) of the needed triangles only.
void triangles_lanes(const TriangleArrays& t, std::size_t n, const double* px, const double* py, const double* pz,
                     const double* R, const double* L, double* omega, double* spot);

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
