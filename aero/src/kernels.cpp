#include "swirl/aero/kernels.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

// glibc (2.35 on) ships SIMD versions of atan2 and log in libmvec under the x86-64 vector function
// ABI; its headers declare them only under -ffast-math, so they are declared here for the `omp
// simd` loops of edge_logs_lanes, triangles_lanes and atan2_each (libm.so links libmvec as
// needed). SWIRL_HAVE_LIBMVEC: aero/CMakeLists.txt found that such a loop links with these flags.
#if defined(SWIRL_HAVE_LIBMVEC) && defined(__x86_64__) && defined(__LP64__) && defined(__GLIBC__) && \
    (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 35))
#define SWIRL_LIBMVEC 1
extern "C" {
#pragma omp declare simd notinbranch
double atan2(double, double) noexcept;
#pragma omp declare simd notinbranch
double log(double) noexcept;
}
#endif

namespace swirl::aero::kernels {

namespace {
constexpr double inv4pi = 0.25 / std::numbers::pi;
constexpr double tiny = 1e-300;
constexpr double on_line2 = 1e-20;  // (1e-10)^2: |r1 x r2| below 1e-10 |r1||r2| is P on the line (induced.hpp)

// g_ij += S_ij + (v x e_j)_i: the gradient of both kernels is a sum of outer products S plus the
// cross-product matrix of a vector v (particles: sum F alpha; segments: sum K t)
inline void add_gradient(double* g, const double S[9], double v0, double v1, double v2) {
  g[0] += S[0];      g[1] += S[1] - v2; g[2] += S[2] + v1;
  g[3] += S[3] + v2; g[4] += S[4];      g[5] += S[5] - v0;
  g[6] += S[6] - v1; g[7] += S[7] + v0; g[8] += S[8];
}

// One target against n particles; SY = +1 for the particles, -1 for their images (y and the
// x, z strength components change sign). The sums are the 15 accumulators of
//   u_i = sum F c_i,   g_ij = sum G r_j c_i + eps_ikj sum F a_k,   c = a x r,
//   F = (r^2 + 5/2 s^2) D^(-5/2) / (4 pi),  G = dF/dx_j / r_j = -(3 r^2 + 21/2 s^2) D^(-7/2) / (4 pi).
template <bool Grad, bool OneCore>
inline void particle_sum(const double* x, const double* y, const double* z, const double* ax,
                         const double* ay, const double* az, const double* sigma, double sig1,
                         std::size_t n, double sy, const double P[3], double u[3], double* g) {
  const double px = P[0], py = P[1], pz = P[2];
  double u0 = 0, u1 = 0, u2 = 0;
  double g00 = 0, g01 = 0, g02 = 0, g10 = 0, g11 = 0, g12 = 0, g20 = 0, g21 = 0, g22 = 0;
  double fa0 = 0, fa1 = 0, fa2 = 0;
#pragma omp simd reduction(+ : u0, u1, u2, g00, g01, g02, g10, g11, g12, g20, g21, g22, fa0, fa1, fa2)
  for (std::size_t k = 0; k < n; ++k) {
    const double rx = px - x[k], ry = py - sy * y[k], rz = pz - z[k];
    const double a0 = sy * ax[k], a1 = ay[k], a2 = sy * az[k];
    const double s2 = OneCore ? sig1 * sig1 : sigma[k] * sigma[k];
    const double r2 = rx * rx + ry * ry + rz * rz;
    const double t = 1.0 / std::sqrt(r2 + s2);
    const double t2 = t * t;
    const double t5 = t2 * t2 * t;
    const double F = inv4pi * (r2 + 2.5 * s2) * t5;
    const double c0 = a1 * rz - a2 * ry;
    const double c1 = a2 * rx - a0 * rz;
    const double c2 = a0 * ry - a1 * rx;
    u0 += F * c0;
    u1 += F * c1;
    u2 += F * c2;
    if constexpr (Grad) {
      const double G = -inv4pi * (3.0 * r2 + 10.5 * s2) * t5 * t2;
      const double gx = G * rx, gy = G * ry, gz = G * rz;
      g00 += gx * c0; g01 += gy * c0; g02 += gz * c0;
      g10 += gx * c1; g11 += gy * c1; g12 += gz * c1;
      g20 += gx * c2; g21 += gy * c2; g22 += gz * c2;
      fa0 += F * a0; fa1 += F * a1; fa2 += F * a2;
    }
  }
  u[0] += u0;
  u[1] += u1;
  u[2] += u2;
  if constexpr (Grad) {
    const double S[9] = {g00, g01, g02, g10, g11, g12, g20, g21, g22};
    add_gradient(g, S, fa0, fa1, fa2);  // F eps_ikj alpha_k = F (alpha x e_j)_i
  }
}

// kTargetLanes targets against n particles: the lanes hold the targets, each source is broadcast.
typedef double TargetLanes __attribute__((vector_size(kTargetLanes * sizeof(double))));

template <bool Grad>
inline void particle_lanes_sum(const double* tx, const double* ty, const double* tz, const double* x,
                               const double* y, const double* z, const double* ax, const double* ay,
                               const double* az, const double* sigma, std::size_t n, double* u,
                               double* g) {
  constexpr int B = kTargetLanes;
  TargetLanes px, py, pz;
  for (int l = 0; l < B; ++l) {
    px[l] = tx[l];
    py[l] = ty[l];
    pz[l] = tz[l];
  }
  TargetLanes u0 = {}, u1 = {}, u2 = {};
  TargetLanes g00 = {}, g01 = {}, g02 = {}, g10 = {}, g11 = {}, g12 = {}, g20 = {}, g21 = {}, g22 = {};
  TargetLanes fa0 = {}, fa1 = {}, fa2 = {};
  for (std::size_t k = 0; k < n; ++k) {
    const TargetLanes rx = px - x[k], ry = py - y[k], rz = pz - z[k];
    const double a0 = ax[k], a1 = ay[k], a2 = az[k];
    const double s2 = sigma[k] * sigma[k];
    const TargetLanes r2 = rx * rx + ry * ry + rz * rz;
    const TargetLanes q = r2 + s2;
    TargetLanes t;
    for (int l = 0; l < B; ++l) t[l] = 1.0 / std::sqrt(q[l]);  // one vector square root and division
    const TargetLanes t2 = t * t;
    const TargetLanes t5 = t2 * t2 * t;
    const TargetLanes F = inv4pi * (r2 + 2.5 * s2) * t5;
    const TargetLanes c0 = a1 * rz - a2 * ry;
    const TargetLanes c1 = a2 * rx - a0 * rz;
    const TargetLanes c2 = a0 * ry - a1 * rx;
    u0 += F * c0;
    u1 += F * c1;
    u2 += F * c2;
    if constexpr (Grad) {
      const TargetLanes G = -inv4pi * (3.0 * r2 + 10.5 * s2) * t5 * t2;
      const TargetLanes gx = G * rx, gy = G * ry, gz = G * rz;
      g00 += gx * c0; g01 += gy * c0; g02 += gz * c0;
      g10 += gx * c1; g11 += gy * c1; g12 += gz * c1;
      g20 += gx * c2; g21 += gy * c2; g22 += gz * c2;
      fa0 += F * a0; fa1 += F * a1; fa2 += F * a2;
    }
  }
  for (int l = 0; l < B; ++l) {
    u[l] += u0[l];
    u[B + l] += u1[l];
    u[2 * B + l] += u2[l];
  }
  if constexpr (Grad) {
    // g_ij += S_ij + (F alpha x e_j)_i, as add_gradient()
    const TargetLanes G9[9] = {g00, g01 - fa2, g02 + fa1, g10 + fa2, g11, g12 - fa0, g20 - fa1, g21 + fa0, g22};
    for (int r = 0; r < 9; ++r)
      for (int l = 0; l < B; ++l) g[r * B + l] += G9[r][l];
  }
}

template <bool Grad>
inline void point_source_sum(const double* x, const double* y, const double* z, const double* q, std::size_t n,
                             double sy, const double P[3], double u[3], double* g) {
  const double px = P[0], py = P[1], pz = P[2];
  double u0 = 0, u1 = 0, u2 = 0, d = 0;
  double g00 = 0, g01 = 0, g02 = 0, g11 = 0, g12 = 0, g22 = 0;
#pragma omp simd reduction(+ : u0, u1, u2, d, g00, g01, g02, g11, g12, g22)
  for (std::size_t k = 0; k < n; ++k) {
    const double rx = px - x[k], ry = py - sy * y[k], rz = pz - z[k];
    const double r2 = rx * rx + ry * ry + rz * rz;
    const double t = r2 > 0.0 ? 1.0 / std::sqrt(r2) : 0.0;  // a point on the source: nothing
    const double F = inv4pi * q[k] * t * t * t;
    u0 += F * rx;
    u1 += F * ry;
    u2 += F * rz;
    if constexpr (Grad) {
      const double G = -3.0 * F * t * t;
      d += F;
      g00 += G * rx * rx; g01 += G * rx * ry; g02 += G * rx * rz;
      g11 += G * ry * ry; g12 += G * ry * rz; g22 += G * rz * rz;
    }
  }
  u[0] += u0;
  u[1] += u1;
  u[2] += u2;
  if constexpr (Grad) {
    g[0] += g00 + d; g[1] += g01; g[2] += g02;
    g[3] += g01; g[4] += g11 + d; g[5] += g12;
    g[6] += g02; g[7] += g12; g[8] += g22 + d;
  }
}

// The geometry of one segment A -> B seen from P (induced.hpp): c = r1 x r2, r0, the unit vectors
// h1, h2 along r1, r2, their inverse lengths, 1/den and r0 . (h1 - h2); everything 0 on the line.
struct SegGeom {
  double cx, cy, cz, r0x, r0y, r0z, h1x, h1y, h1z, h2x, h2y, h2z, i1, i2, iden, dot;
};
inline SegGeom seg_geom(double px, double py, double pz, double ax, double ay, double az,
                        double bx, double by, double bz, double e2) {
  SegGeom g;
  const double r1x = px - ax, r1y = py - ay, r1z = pz - az;
  const double r2x = px - bx, r2y = py - by, r2z = pz - bz;
  g.r0x = bx - ax; g.r0y = by - ay; g.r0z = bz - az;
  g.cx = r1y * r2z - r1z * r2y;
  g.cy = r1z * r2x - r1x * r2z;
  g.cz = r1x * r2y - r1y * r2x;
  const double l1 = std::sqrt(r1x * r1x + r1y * r1y + r1z * r1z);
  const double l2 = std::sqrt(r2x * r2x + r2y * r2y + r2z * r2z);
  const double cc = g.cx * g.cx + g.cy * g.cy + g.cz * g.cz;
  const double den = cc + e2 * (g.r0x * g.r0x + g.r0y * g.r0y + g.r0z * g.r0z);
  const double l12 = l1 * l2;
  const bool ok = l1 >= tiny && l2 >= tiny && den >= tiny && cc > on_line2 * l12 * l12;
  g.i1 = ok ? 1.0 / l1 : 0.0;
  g.i2 = ok ? 1.0 / l2 : 0.0;
  g.iden = ok ? 1.0 / den : 0.0;
  g.h1x = r1x * g.i1; g.h1y = r1y * g.i1; g.h1z = r1z * g.i1;
  g.h2x = r2x * g.i2; g.h2y = r2y * g.i2; g.h2z = r2z * g.i2;
  g.dot = g.r0x * (g.h1x - g.h2x) + g.r0y * (g.h1y - g.h2y) + g.r0z * (g.h1z - g.h2z);
  return g;
}

// One target against n segments; images: A' = (B_x, -B_y, B_z), B' = (A_x, -A_y, A_z).
// The particles' kernel integrated along the segment (induced.hpp): with t the unit tangent,
// xi_i = -r_i . t the source coordinates of A and B from the foot of P, C = h^2 + s^2,
// R_i = sqrt(xi_i^2 + C), u_i = xi_i / R_i:
//   u = Gamma/(4 pi) Phi (t x r1),  Phi = J3 + 3/2 s^2 J5,  J_m = int (xi^2 + C)^(-m/2) dxi,
//   J3 = [u]/C,  J5 = [u - u^3/3]/C^2,  J7 = [u - 2u^3/3 + u^5/5]/C^3  (brackets: B minus A).
// Where xi_1 and xi_2 have the same sign the brackets cancel; there they are written with
// e_i = (1 - |u_i|)  = (C/R_i^2)/(1 + |u_i|) as differences of
//   1 - u = e,  P5(1) - P5(u) = e^2 - e^3/3,  P7(1) - P7(u) = 4/3 e^3 - e^4 + e^5/5,
// exact and free of cancellation to the order of the difference itself.
// Gradient: dPhi/dP = -t (f(xi_2) - f(xi_1)) + 2 r_perp dPhi/dC, f = R^-3 + 3/2 s^2 R^-5 the
// integrand, dPhi/dC = -3/2 J5 - 15/4 s^2 J7, r_perp = r1 + xi_1 t;
// du_i/dP_j = Gamma/(4 pi) (c_i dPhi/dP_j + Phi (t x e_j)_i), c = t x r1.
template <bool Grad, bool mirror>
inline void segment_sum(const double* Ax, const double* Ay, const double* Az, const double* Bx,
                        const double* By, const double* Bz, const double* gam, std::size_t n,
                        double eps, const double P[3], double u[3], double* g) {
  const double px = P[0], py = P[1], pz = P[2];
  constexpr double sy = mirror ? -1.0 : 1.0;
  const double s2 = eps * eps;
  double u0 = 0, u1 = 0, u2 = 0;
  double g00 = 0, g01 = 0, g02 = 0, g10 = 0, g11 = 0, g12 = 0, g20 = 0, g21 = 0, g22 = 0;
  double k0 = 0, k1 = 0, k2 = 0;
#pragma omp simd reduction(+ : u0, u1, u2, g00, g01, g02, g10, g11, g12, g20, g21, g22, k0, k1, k2)
  for (std::size_t k = 0; k < n; ++k) {
    const double ax = mirror ? Bx[k] : Ax[k], ay = sy * (mirror ? By[k] : Ay[k]), az = mirror ? Bz[k] : Az[k];
    const double bx = mirror ? Ax[k] : Bx[k], by = sy * (mirror ? Ay[k] : By[k]), bz = mirror ? Az[k] : Bz[k];
    // written with r0 = B - A unnormalised and the divisions merged (3 square roots, 4 divisions):
    // s_i = 1/(L R_i), u_i = -(r_i . r0) s_i, 1/R_i^2 = L^2 s_i^2, c0 = r0 x r1 = L (t x r1)
    const double r0x = bx - ax, r0y = by - ay, r0z = bz - az;
    const double LL = r0x * r0x + r0y * r0y + r0z * r0z;
    const double r1x = px - ax, r1y = py - ay, r1z = pz - az;
    const double r2x = px - bx, r2y = py - by, r2z = pz - bz;
    const double q1 = r1x * r1x + r1y * r1y + r1z * r1z, q2 = r2x * r2x + r2y * r2y + r2z * r2z;
    const double p1 = r1x * r0x + r1y * r0y + r1z * r0z, p2 = r2x * r0x + r2y * r0y + r2z * r0z;  // -L xi_i
    const double cx = r0y * r1z - r0z * r1y, cy = r0z * r1x - r0x * r1z, cz = r0x * r1y - r0y * r1x;
    const double cc = cx * cx + cy * cy + cz * cz;  // L^2 h^2
    // P on the line (|r1 x r2|^2 = L^2 h^2 tiny against |r1|^2 |r2|^2), or a degenerate segment
    const bool ok = LL >= tiny && q1 >= tiny && q2 >= tiny && cc > on_line2 * q1 * q2 && cc + s2 * LL >= tiny * LL;
    const double LLs = ok ? LL : 1.0;
    const double iL = 1.0 / std::sqrt(LLs), iLL = iL * iL;
    const double C = ok ? cc * iLL + s2 : 1.0;
    const double a1 = q1 + s2 + (ok ? 0.0 : 1.0), a2 = q2 + s2 + (ok ? 0.0 : 1.0);  // R_i^2
    const double s1 = 1.0 / std::sqrt(LLs * a1), s2i = 1.0 / std::sqrt(LLs * a2);
    const double w1 = -p1 * s1, w2 = -p2 * s2i;  // u_1, u_2
    const double v1 = LLs * s1 * s1, v2 = LLs * s2i * s2i;  // 1/R_i^2
    const bool same = p1 * p2 > 0.0;
    const double sg = p2 < 0.0 ? 1.0 : -1.0;  // the sign of xi_2
    const double o1 = 1.0 + sg * w1 + (same ? 0.0 : 1.0), o2 = 1.0 + sg * w2 + (same ? 0.0 : 1.0);
    const double D = 1.0 / (C * o1 * o2);
    const double iC = o1 * o2 * D;
    const double e1 = C * v1 * o2 * C * D, e2 = C * v2 * o1 * C * D;  // (C / R_i^2) / (1 + |u_i|)
    const double d3 = same ? sg * (e1 - e2) : w2 - w1;
    const double d5 = same ? sg * (e1 * e1 * (1.0 - e1 / 3.0) - e2 * e2 * (1.0 - e2 / 3.0))
                           : (w2 - w2 * w2 * w2 / 3.0) - (w1 - w1 * w1 * w1 / 3.0);
    const double Phi = ok ? (d3 + 1.5 * s2 * d5 * iC) * iC : 0.0;
    const double K = gam[k] * inv4pi * Phi * iL;  // times c0 = L (t x r1)
    u0 += K * cx;
    u1 += K * cy;
    u2 += K * cz;
    if constexpr (Grad) {
      const double d7 = same ? sg * (e1 * e1 * e1 * (4.0 / 3.0 - e1 + 0.2 * e1 * e1) -
                                     e2 * e2 * e2 * (4.0 / 3.0 - e2 + 0.2 * e2 * e2))
                             : (w2 - w2 * w2 * w2 * (2.0 / 3.0 - 0.2 * w2 * w2)) -
                                   (w1 - w1 * w1 * w1 * (2.0 / 3.0 - 0.2 * w1 * w1));
      const double L = LLs * iL;
      const double iR1 = s1 * L, iR2 = s2i * L;
      const double iR13 = iR1 * v1, iR23 = iR2 * v2;
      const double df = (iR23 - iR13) + 1.5 * s2 * (iR23 * v2 - iR13 * v1);
      const double dC = -(1.5 * d5 + 3.75 * s2 * d7 * iC) * iC * iC;
      const double G = ok ? gam[k] * inv4pi * iL : 0.0;  // per unit of c0 and of r0
      // dPhi/dP = -t df + 2 r_perp dC,  t = r0 / L,  r_perp = r1 - (r1.r0) r0 / L^2
      const double a = -G * df * iL, b = 2.0 * G * dC, pp = p1 * iLL;
      const double dx = a * r0x + b * (r1x - pp * r0x), dy = a * r0y + b * (r1y - pp * r0y),
                   dz = a * r0z + b * (r1z - pp * r0z);
      g00 += cx * dx; g01 += cx * dy; g02 += cx * dz;
      g10 += cy * dx; g11 += cy * dy; g12 += cy * dz;
      g20 += cz * dx; g21 += cz * dy; g22 += cz * dz;
      // Phi (t x e_j) = (Phi / L) (r0 x e_j)
      const double Kt = gam[k] * inv4pi * Phi * iL;
      k0 += Kt * r0x; k1 += Kt * r0y; k2 += Kt * r0z;
    }
  }
  u[0] += u0;
  u[1] += u1;
  u[2] += u2;
  if constexpr (Grad) {
    const double S[9] = {g00, g01, g02, g10, g11, g12, g20, g21, g22};
    add_gradient(g, S, k0, k1, k2);  // K dc/dP_j = K (t x e_j)
  }
}

}  // namespace

void particles(const double* x, const double* y, const double* z, const double* ax,
               const double* ay, const double* az, const double* sigma, std::size_t n,
               bool mirror, const double P[3], double u[3], double* g) {
  const double sy = mirror ? -1.0 : 1.0;
  if (g)
    particle_sum<true, false>(x, y, z, ax, ay, az, sigma, 0.0, n, sy, P, u, g);
  else
    particle_sum<false, false>(x, y, z, ax, ay, az, sigma, 0.0, n, sy, P, u, g);
}

void particles_lanes(const double* tx, const double* ty, const double* tz, const double* x,
                     const double* y, const double* z, const double* ax, const double* ay,
                     const double* az, const double* sigma, std::size_t n, double* u, double* g) {
  if (g)
    particle_lanes_sum<true>(tx, ty, tz, x, y, z, ax, ay, az, sigma, n, u, g);
  else
    particle_lanes_sum<false>(tx, ty, tz, x, y, z, ax, ay, az, sigma, n, u, nullptr);
}

void point_sources(const double* x, const double* y, const double* z, const double* q, std::size_t n,
                   bool mirror, const double P[3], double u[3], double* g) {
  const double sy = mirror ? -1.0 : 1.0;
  if (g)
    point_source_sum<true>(x, y, z, q, n, sy, P, u, g);
  else
    point_source_sum<false>(x, y, z, q, n, sy, P, u, g);
}

void particles_one_core(const double* x, const double* y, const double* z, const double* ax,
                        const double* ay, const double* az, double sigma, std::size_t n,
                        const double P[3], double u[3], double* g) {
  if (g)
    particle_sum<true, true>(x, y, z, ax, ay, az, nullptr, sigma, n, 1.0, P, u, g);
  else
    particle_sum<false, true>(x, y, z, ax, ay, az, nullptr, sigma, n, 1.0, P, u, g);
}

void segments(const double* ax, const double* ay, const double* az, const double* bx,
              const double* by, const double* bz, const double* gamma, std::size_t n, double eps,
              bool mirror, const double P[3], double u[3], double* g) {
  if (g) {
    if (mirror) segment_sum<true, true>(ax, ay, az, bx, by, bz, gamma, n, eps, P, u, g);
    else segment_sum<true, false>(ax, ay, az, bx, by, bz, gamma, n, eps, P, u, g);
  } else {
    if (mirror) segment_sum<false, true>(ax, ay, az, bx, by, bz, gamma, n, eps, P, u, g);
    else segment_sum<false, false>(ax, ay, az, bx, by, bz, gamma, n, eps, P, u, g);
  }
}

void segments_each(const double* ax, const double* ay, const double* az, const double* bx,
                   const double* by, const double* bz, std::size_t n, double eps, bool mirror,
                   const double P[3], double* vx, double* vy, double* vz) {
  const double px = P[0], py = P[1], pz = P[2], e2 = eps * eps;
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const SegGeom a = seg_geom(px, py, pz, ax[k], ay[k], az[k], bx[k], by[k], bz[k], e2);
    double f = inv4pi * a.dot * a.iden;
    double ux = f * a.cx, uy = f * a.cy, uz = f * a.cz;
    if (mirror) {  // the image runs from B' to A'
      const SegGeom b = seg_geom(px, py, pz, bx[k], -by[k], bz[k], ax[k], -ay[k], az[k], e2);
      f = inv4pi * b.dot * b.iden;
      ux += f * b.cx;
      uy += f * b.cy;
      uz += f * b.cz;
    }
    vx[k] = ux;
    vy[k] = uy;
    vz[k] = uz;
  }
}

double fma_peak_loop(long iterations, double seed) {
  double acc[fma_peak_lanes];
  for (int l = 0; l < fma_peak_lanes; ++l) acc[l] = seed + 1e-3 * l;
  const double a = 0.999999, b = 1e-7;
  for (long it = 0; it < iterations; ++it) {
#pragma omp simd
    for (int l = 0; l < fma_peak_lanes; ++l) acc[l] = std::fma(acc[l], a, b);
  }
  double s = 0.0;
  for (int l = 0; l < fma_peak_lanes; ++l) s += acc[l];
  return s;
}

// The panels' closed forms without contracted multiply-adds: a point close to a triangle (a
// trailing edge's other side) makes its solid angle ill-conditioned, and the arithmetic of the
// twin (triangle_influence, built without them) keeps it to round-off there.
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
#endif
void distances_lanes(const double* x, const double* y, const double* z, std::size_t n, const double* px,
                     const double* py, const double* pz, double* R) {
  constexpr int W = kPanelLanes;
  for (std::size_t u = 0; u < n; ++u) {
    const double xu = x[u], yu = y[u], zu = z[u];
    double* Ru = R + W * u;
#pragma omp simd
    for (int j = 0; j < W; ++j) {
      const double dx = xu - px[j], dy = yu - py[j], dz = zu - pz[j];
      Ru[j] = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
  }
}

void edge_logs_lanes(const int* a, const int* b, const double* l, const unsigned char* need, std::size_t n,
                     const double* R, double* L) {
  constexpr int W = kPanelLanes;
  for (std::size_t e = 0; e < n; ++e) {
    if (!need[e]) continue;
    const double* Ra = R + W * static_cast<std::size_t>(a[e]);
    const double* Rb = R + W * static_cast<std::size_t>(b[e]);
    const double le = l[e];
    double* Le = L + W * e;
#pragma omp simd
    for (int j = 0; j < W; ++j) {
      const double S = Ra[j] + Rb[j];
      const double lo = std::max(S - le, 1e-14 * le);
#if SWIRL_LIBMVEC
      Le[j] = ::log((S + le) / lo);
#else
      Le[j] = std::log((S + le) / lo);
#endif
    }
  }
}

void panel_far_lanes(const double* cx, const double* cy, const double* cz, const double* nx, const double* ny,
                     const double* nz, const double* area, const double* far, std::size_t n, const double* px,
                     const double* py, const double* pz, double* is_far, double* d, double* s) {
  constexpr int W = kPanelLanes;
  constexpr double inv4pi = 0.25 / std::numbers::pi;
  for (std::size_t q = 0; q < n; ++q) {
    const double x = cx[q], y = cy[q], z = cz[q], a = area[q], f = far[q];
    const double ux = nx[q], uy = ny[q], uz = nz[q];
#pragma omp simd
    for (int j = 0; j < W; ++j) {
      const double rx = px[j] - x, ry = py[j] - y, rz = pz[j] - z;
      const double rn = std::sqrt(rx * rx + ry * ry + rz * rz);
      const bool out = f > 0.0 && rn > f;
      is_far[W * q + j] = out ? 1.0 : 0.0;
      d[W * q + j] = out ? a * (ux * rx + uy * ry + uz * rz) * inv4pi / (rn * rn * rn) : 0.0;
      s[W * q + j] = out ? -a * inv4pi / rn : 0.0;
    }
  }
}

void atan2_each(const double* y, const double* x, double* out, std::size_t n) {
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
#if SWIRL_LIBMVEC
    out[i] = ::atan2(y[i], x[i]);
#else
    out[i] = std::atan2(y[i], x[i]);
#endif
  }
}

void triangles_lanes(const TriangleArrays& t, std::size_t n, const double* px, const double* py, const double* pz,
                     const double* R, const double* L, double* omega, double* spot) {
  constexpr int W = kPanelLanes;
  constexpr double inv4pi = 0.25 / std::numbers::pi;
  for (std::size_t q = 0; q < n; ++q) {
    if (!t.need[q]) continue;
    const double ax = t.ax[q], ay = t.ay[q], az = t.az[q], bx = t.bx[q], by = t.by[q], bz = t.bz[q];
    const double cx = t.cx[q], cy = t.cy[q], cz = t.cz[q], nx = t.nx[q], ny = t.ny[q], nz = t.nz[q];
    double mx[3], my[3], mz[3];
    bool ok[3];
    const double* Le[3];
    for (int e = 0; e < 3; ++e) {
      mx[e] = t.mx[e][q];
      my[e] = t.my[e][q];
      mz[e] = t.mz[e][q];
      ok[e] = t.edge_ok[e][q] > 0.5;
      Le[e] = L + W * static_cast<std::size_t>(t.edge[e][q]);
    }
    const bool valid = t.valid[q] > 0.5;
    const double* R1 = R + W * static_cast<std::size_t>(t.node[0][q]);
    const double* R2 = R + W * static_cast<std::size_t>(t.node[1][q]);
    const double* R3 = R + W * static_cast<std::size_t>(t.node[2][q]);
    double* oq = omega + W * q;
    double* sq = spot + W * q;
#pragma omp simd
    for (int j = 0; j < W; ++j) {
      const double r1x = ax - px[j], r1y = ay - py[j], r1z = az - pz[j];
      const double r2x = bx - px[j], r2y = by - py[j], r2z = bz - pz[j];
      const double r3x = cx - px[j], r3y = cy - py[j], r3z = cz - pz[j];
      const double l1 = R1[j], l2 = R2[j], l3 = R3[j];
      const double num = r1x * (r2y * r3z - r2z * r3y) + r1y * (r2z * r3x - r2x * r3z) + r1z * (r2x * r3y - r2y * r3x);
      const double d12 = r1x * r2x + r1y * r2y + r1z * r2z, d13 = r1x * r3x + r1y * r3y + r1z * r3z,
                   d23 = r2x * r3x + r2y * r3y + r2z * r3z;
      const double den = l1 * l2 * l3 + d12 * l3 + d13 * l2 + d23 * l1;
#if SWIRL_LIBMVEC
      const double om = -2.0 * ::atan2(num, den);
#else
      const double om = -2.0 * std::atan2(num, den);
#endif
      const double h = -(r1x * nx + r1y * ny + r1z * nz);
      const double e0 = (mx[0] * r1x + my[0] * r1y + mz[0] * r1z) * Le[0][j];
      const double e1 = (mx[1] * r2x + my[1] * r2y + mz[1] * r2z) * Le[1][j];
      const double e2 = (mx[2] * r3x + my[2] * r3y + mz[2] * r3z) * Le[2][j];
      double edge_sum = ok[0] ? e0 : 0.0;
      edge_sum += ok[1] ? e1 : 0.0;
      edge_sum += ok[2] ? e2 : 0.0;
      oq[j] = valid ? om : 0.0;
      sq[j] = valid ? -inv4pi * (edge_sum - h * om) : 0.0;
    }
  }
}

#if defined(__clang__)
#pragma clang fp contract(on)
#elif defined(__GNUC__)
#pragma GCC pop_options
#endif

}  // namespace swirl::aero::kernels
