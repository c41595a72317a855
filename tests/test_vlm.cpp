// Vortex lattice, particle wake and induced-velocity kernels: closed forms, the scalar twin,
// equivalent paths and the validation cases A2, A4, A5, A6 of VALIDATION.md. (A1 is a lifting-line
// case, in test_lifting_line.cpp: the converged lattice gives the lifting-surface value
// 4.807 /rad on the elliptic AR 8 wing, 4.4 % below lifting-line theory's 5.027.)
#include "swirl/aero/fmm.hpp"
#include "swirl/aero/induced.hpp"
#include "swirl/aero/particles.hpp"
#include "swirl/aero/uvlm.hpp"
#include "swirl/aero/wing.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <omp.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <random>

using namespace swirl::aero;
constexpr double pi = std::numbers::pi;

namespace {

WingSpec flat_wing(double semi_span, double chord, int ns, int nc, Spacing span = Spacing::cosine) {
  WingSpec w;
  w.semi_span = semi_span;
  w.chord = chord;
  w.spanwise = ns;
  w.chordwise = nc;
  w.span_spacing = span;
  w.chord_spacing = Spacing::uniform;
  return w;
}

// Steady lift slope dC_L/d alpha (per rad) from the frozen-wake solution at a small alpha.
double lift_slope(const WingSpec& w) {
  const double a = 0.01;
  UvlmOptions o;
  o.freestream_G = Vec3(std::cos(a), 0.0, std::sin(a));
  const UvlmModel m(build_surface(w), o);
  const SteadySolution s = m.solve_steady();
  const double L = s.loads.force.dot(Vec3(-std::sin(a), 0.0, std::cos(a)));
  return L / (0.5 * o.density * m.reference_area()) / a;
}

double rel(const Vec3& a, const Vec3& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

// Random particles and segments with a fixed seed.
struct RandomSources {
  std::vector<double> sx, sy, sz, ex, ey, ez, g;        // segments
  std::vector<double> px, py, pz, ax, ay, az, sig;     // particles
  explicit RandomSources(std::size_t nseg, std::size_t npart, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1.0, 1.0), S(0.05, 0.2);
    for (std::size_t i = 0; i < nseg; ++i) {
      sx.push_back(U(rng)); sy.push_back(U(rng)); sz.push_back(U(rng));
      ex.push_back(U(rng)); ey.push_back(U(rng)); ez.push_back(U(rng));
      g.push_back(U(rng));
    }
    for (std::size_t i = 0; i < npart; ++i) {
      px.push_back(U(rng)); py.push_back(U(rng)); pz.push_back(U(rng));
      ax.push_back(0.01 * U(rng)); ay.push_back(0.01 * U(rng)); az.push_back(0.01 * U(rng));
      sig.push_back(S(rng));
    }
  }
  SourceSpan span(double eps, bool mirror) const {
    SourceSpan s;
    s.segments = SegmentSpan{sx, sy, sz, ex, ey, ez, g, eps};
    s.particles = ParticleSpan{px, py, pz, ax, ay, az, sig};
    s.mirror_y = mirror;
    return s;
  }
};

}  // namespace

// ---- kernels -------------------------------------------------------------------------------------

TEST_CASE("segment kernel: finite straight vortex against Biot-Savart's closed form", "[unit]") {
  // segment from (0,-L,0) to (0,L,0), point at distance h on the x axis:
  //   u = Gamma/(4 pi h) * 2 L / sqrt(L^2 + h^2), along -z for Gamma > 0 (dl = +y, r = +x)
  const double G = 2.5, L = 3.0, h = 0.7;
  const double P[3] = {h, 0, 0}, A[3] = {0, -L, 0}, B[3] = {0, L, 0};
  double u[3] = {0, 0, 0};
  segment_velocity(P, A, B, G, 0.0, u);
  const double ref = G / (4 * pi * h) * 2 * L / std::sqrt(L * L + h * h);
  std::printf("segment: u_z = %.15f, closed form %.15f\n", u[2], -ref);
  CHECK(u[2] == Approx(-ref).epsilon(1e-13));
  CHECK(std::fabs(u[0]) + std::fabs(u[1]) < 1e-15);
  // smoothing: a long segment is a line of particles, u = Gamma/(2 pi) h (h^2 + 2 eps^2)/(h^2 + eps^2)^2
  // (the high-order algebraic kernel integrated over the whole line)
  const double A2[3] = {0, -1e5, 0}, B2[3] = {0, 1e5, 0}, eps = 0.3;
  auto line = [](double g, double d, double e) {
    return g / (2 * pi) * d * (d * d + 2 * e * e) / ((d * d + e * e) * (d * d + e * e));
  };
  double v[3] = {0, 0, 0};
  segment_velocity(P, A2, B2, G, eps, v);
  std::printf("smoothed long segment: %.12f, closed form %.12f\n", -v[2], line(G, h, eps));
  CHECK(-v[2] == Approx(line(G, h, eps)).epsilon(1e-9));
  // a point on the segment's line gets nothing, not NaN
  const double Q[3] = {0, 0.5, 0};
  double w[3] = {0, 0, 0};
  segment_velocity(Q, A, B, G, 0.0, w);
  CHECK((w[0] == 0.0 && w[1] == 0.0 && w[2] == 0.0));
  // ... also where the coordinates are rounded (a tilted segment, its midpoint and a point on its
  // extension) and the guard is tiny: without the on-the-line rule the roundoff cross product over
  // eps^2 gave O(1e-3) m/s here. All three twins give exactly zero.
  const double C[3] = {0.31, 0.17, 0.73}, D[3] = {1.13, 0.91, -0.29}, guard = 1e-7;
  const double M[3] = {0.5 * (C[0] + D[0]), 0.5 * (C[1] + D[1]), 0.5 * (C[2] + D[2])};
  const double X[3] = {D[0] + 0.37 * (D[0] - C[0]), D[1] + 0.37 * (D[1] - C[1]), D[2] + 0.37 * (D[2] - C[2])};
  const double ax[1] = {C[0]}, ay[1] = {C[1]}, az[1] = {C[2]}, bx[1] = {D[0]}, by[1] = {D[1]}, bz[1] = {D[2]};
  const double gam[1] = {G};
  for (const double* T : {M, X}) {
    double s1[3] = {0, 0, 0};
    segment_velocity(T, C, D, G, guard, s1);
    double tx[1] = {T[0]}, ty[1] = {T[1]}, tz[1] = {T[2]}, uu[1][3], uv[1][3];
    SourceSpan S;
    S.segments = SegmentSpan{ax, ay, az, bx, by, bz, gam, guard};
    DirectEvaluator().evaluate(S, TargetSpan{tx, ty, tz, {uu[0], 1}, {uu[0] + 1, 1}, {uu[0] + 2, 1}, {}});
    ScalarReferenceEvaluator().evaluate(S, TargetSpan{tx, ty, tz, {uv[0], 1}, {uv[0] + 1, 1}, {uv[0] + 2, 1}, {}});
    std::printf("on the line: |u| = %g (kernel), %g (direct), %g (scalar twin)\n",
                std::fabs(s1[0]) + std::fabs(s1[1]) + std::fabs(s1[2]),
                std::fabs(uu[0][0]) + std::fabs(uu[0][1]) + std::fabs(uu[0][2]),
                std::fabs(uv[0][0]) + std::fabs(uv[0][1]) + std::fabs(uv[0][2]));
    CHECK((s1[0] == 0.0 && s1[1] == 0.0 && s1[2] == 0.0));
    CHECK((uu[0][0] == 0.0 && uu[0][1] == 0.0 && uu[0][2] == 0.0));
    CHECK((uv[0][0] == 0.0 && uv[0][1] == 0.0 && uv[0][2] == 0.0));
  }
  // a point 1e-6 m off the line (10 guards) still sees the smoothed vortex, the long line's closed
  // form for a segment long against h (here 1e6 h), within 1e-4
  const double hh = 1e-6, far = 1.0;
  const double E[3] = {0, -far, 0}, F[3] = {0, far, 0}, Pn[3] = {hh, 0, 0};
  double un[3] = {0, 0, 0};
  segment_velocity(Pn, E, F, G, guard, un);
  const double refn = line(G, hh, guard);
  std::printf("1e-6 m off the line: %.9g, closed form %.9g\n", -un[2], refn);
  CHECK(-un[2] == Approx(refn).epsilon(1e-4));
}

TEST_CASE("particle kernel: singular far field and analytic gradient", "[unit]") {
  const double X[3] = {0.1, -0.2, 0.3}, al[3] = {0.3, -0.5, 0.7}, sigma = 0.05;
  // far field: u -> alpha x r / (4 pi |r|^3)
  const double P[3] = {3.1, 1.8, -2.7};
  double u[3] = {0, 0, 0};
  particle_velocity(P, X, al, sigma, u, nullptr);
  const Vec3 r = Vec3(P[0], P[1], P[2]) - Vec3(X[0], X[1], X[2]);
  const Vec3 ref = Vec3(al[0], al[1], al[2]).cross(r) / (4 * pi * std::pow(r.norm(), 3));
  const double e_far = rel(Vec3(u[0], u[1], u[2]), ref);
  std::printf("particle far field (|r| = %.0f sigma): relative error %.2e against singular Biot-Savart\n",
              r.norm() / sigma, e_far);
  CHECK(e_far < 1e-5);
  // gradient against central differences of the velocity, near the core
  const double Q[3] = {0.13, -0.17, 0.33};
  double g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, dummy[3] = {0, 0, 0};
  particle_velocity(Q, X, al, sigma, dummy, g);
  double worst = 0.0, scale = 0.0;
  for (int j = 0; j < 3; ++j) {
    const double h = 1e-6;
    double qp[3] = {Q[0], Q[1], Q[2]}, qm[3] = {Q[0], Q[1], Q[2]};
    qp[j] += h;
    qm[j] -= h;
    double up[3] = {0, 0, 0}, um[3] = {0, 0, 0};
    particle_velocity(qp, X, al, sigma, up, nullptr);
    particle_velocity(qm, X, al, sigma, um, nullptr);
    for (int i = 0; i < 3; ++i) {
      const double fd = (up[i] - um[i]) / (2 * h);
      worst = std::max(worst, std::fabs(fd - g[3 * i + j]));
      scale = std::max(scale, std::fabs(fd));
    }
  }
  std::printf("particle gradient: max |analytic - central difference| = %.2e (scale %.2e)\n", worst, scale);
  CHECK(worst < 1e-6 * scale);
}

TEST_CASE("direct OpenMP evaluator equals its scalar twin to 1e-12 and is bit-identical per thread count",
          "[unit]") {
  const RandomSources src(300, 500, 12345u);
  const std::size_t n = 400;
  std::mt19937 rng(777u);
  std::uniform_real_distribution<double> U(-1.2, 1.2);
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) { x[i] = U(rng); y[i] = U(rng); z[i] = U(rng); }
  for (bool mirror : {false, true}) {
    const SourceSpan S = src.span(0.02, mirror);
    std::vector<double> u1(n), v1(n), w1(n), g1(9 * n), u2(n), v2(n), w2(n), g2(9 * n);
    ScalarReferenceEvaluator().evaluate(S, TargetSpan{x, y, z, u1, v1, w1, g1});
    const int saved = omp_get_max_threads();
    omp_set_num_threads(2);
    DirectEvaluator().evaluate(S, TargetSpan{x, y, z, u2, v2, w2, g2});
    double worst = 0.0, scale = 0.0, gworst = 0.0, gscale = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      worst = std::max({worst, std::fabs(u1[i] - u2[i]), std::fabs(v1[i] - v2[i]), std::fabs(w1[i] - w2[i])});
      scale = std::max({scale, std::fabs(u1[i]), std::fabs(v1[i]), std::fabs(w1[i])});
      for (int k = 0; k < 9; ++k) {
        gworst = std::max(gworst, std::fabs(g1[9 * i + k] - g2[9 * i + k]));
        gscale = std::max(gscale, std::fabs(g1[9 * i + k]));
      }
    }
    std::printf("mirror %d: direct vs scalar twin: velocity %.2e relative, gradient %.2e relative\n",
                mirror, worst / scale, gworst / gscale);
    CHECK(worst <= 1e-12 * scale);
    CHECK(gworst <= 1e-12 * gscale);
    // the same thread count twice, and one thread: bit-identical
    for (int threads : {2, 1}) {
      omp_set_num_threads(threads);
      std::vector<double> u3(n), v3(n), w3(n), g3(9 * n);
      DirectEvaluator().evaluate(S, TargetSpan{x, y, z, u3, v3, w3, g3});
      CHECK(u3 == u2);
      CHECK(v3 == v2);
      CHECK(w3 == w2);
      CHECK(g3 == g2);
    }
    omp_set_num_threads(saved);
  }
}

TEST_CASE("particle container: explicit capacity, overflow is an error, compaction keeps order", "[unit]") {
  ParticleSet p(3);
  p.add(0, 0, 0, 1, 0, 0, 0.1);
  p.add(1, 0, 0, 2, 0, 0, 0.1);
  p.add(2, 0, 0, 3, 0, 0, 0.1);
  CHECK_THROWS_AS(p.add(3, 0, 0, 4, 0, 0, 0.1), CapacityError);
  p.compact({0, 1, 0});
  REQUIRE(p.size() == 2);
  CHECK(p.ax[0] == 1.0);
  CHECK(p.ax[1] == 3.0);
  CHECK(p.capacity() == 3);
}

TEST_CASE("particle container: each particle keeps the strength it was shed with and its stretch is the growth since",
          "[unit]") {
  ParticleSet p(4);
  p.add(0, 0, 0, 3, 4, 0, 0.1);  // |alpha| 5
  p.add(1, 0, 0, 0, 0, 2, 0.1);  // 2
  p.add(2, 0, 0, 0, 0, 0, 0.1);  // created with none
  p.ax[0] = 30.0;                // as vortex stretching would: |alpha| = sqrt(30^2 + 4^2)
  p.az[1] = -0.5;
  const double s0 = std::sqrt(30.0 * 30.0 + 16.0) / 5.0;
  std::printf("stretches %.12g %.12g %.12g (expected %.12g 0.25 1)\n", p.stretch(0), p.stretch(1), p.stretch(2), s0);
  CHECK(p.stretch(0) == Approx(s0).epsilon(1e-15));
  CHECK(p.stretch(1) == 0.25);
  CHECK(p.stretch(2) == 1.0);
  CHECK(max_stretch(p) == Approx(s0).epsilon(1e-15));
  p.compact({0, 1, 0});  // the strengths at creation follow their particles
  REQUIRE(p.size() == 2);
  CHECK(p.alpha0[0] == 5.0);
  CHECK(p.alpha0[1] == 0.0);
  ParticleSet q(3);
  q.add(5, 0, 0, 1, 0, 0, 0.1);
  q.append(p);  // as the propellers' particles join the wing's wake
  REQUIRE(q.size() == 3);
  CHECK(q.alpha0[1] == 5.0);
  CHECK(q.stretch(1) == Approx(s0).epsilon(1e-15));
  CHECK(max_stretch(ParticleSet(1)) == 1.0);
}

TEST_CASE("bad geometry throws a GeometryError naming the key", "[unit]") {
  WingSpec w = flat_wing(4.0, 1.0, 4, 2);
  w.chord = -1.0;
  try {
    build_surface(w);
    FAIL("negative chord accepted");
  } catch (const GeometryError& e) {
    std::printf("negative chord: %s: %s\n", e.key().c_str(), e.what());
    CHECK(e.key() == "wing.chord");
  }
  w.chord = 1.0;
  w.sections = {{0.0, 1.0, 0.0, 0.0, 0.0}, {2.0, 1.0, 0.0, 0.0, 0.0}, {1.5, 1.0, 0.0, 0.0, 0.0}};
  try {
    build_surface(w);
    FAIL("crossing sections accepted");
  } catch (const GeometryError& e) {
    std::printf("crossing sections: %s: %s\n", e.key().c_str(), e.what());
    CHECK(e.key() == "wing.sections.2.y");
  }
  w.sections.clear();
  w.sweep_rad = std::nan("");
  CHECK_THROWS_AS(build_surface(w), GeometryError);
  SurfaceGrid g = build_surface(flat_wing(4.0, 1.0, 4, 2));
  g.node(1, 1) = g.node(1, 2);  // collapse a panel edge
  g.node(0, 1) = g.node(0, 2);
  g.node(2, 1) = g.node(2, 2);
  CHECK_THROWS_AS(check_grid(g), GeometryError);
}

// ---- steady validation ----------------------------------------------------------------------------

TEST_CASE("A2: rectangular flat plates AR 4 and AR 8, converged vortex lattice", "[validation]") {
  for (auto [AR, ref] : {std::pair{4.0, 3.64}, std::pair{8.0, 4.61}}) {
    std::printf("A2 AR %.0f: mesh convergence (spanwise on the half span x chordwise, cosine span)\n", AR);
    double last = 0.0;
    for (int f : {1, 2, 4, 8}) {
      last = lift_slope(flat_wing(AR / 2.0, 1.0, 8 * f, 4 * f));
      std::printf("  %3d x %3d   C_L_alpha = %.4f /rad   (reference %.2f, %+.2f %%)\n", 8 * f, 4 * f,
                  last, ref, 100.0 * (last / ref - 1.0));
    }
    CHECK(std::fabs(last / ref - 1.0) <= 0.015);
  }
}

// ---- unsteady validation --------------------------------------------------------------------------

TEST_CASE("A4: impulsive start of an AR 80 flat wing against Wagner's function", "[validation][slow]") {
  // chord 1, U = 1, b = 0.5, s = U t / b; dt = c / (nc U); panel wake (no particles: the midspan
  // starting vortex needs a core much smaller than the root strips are wide), summed by the fast
  // multipole method as a case's default wake.summation is (direct summation gave the same
  // printed figures)
  const int nc = 16;
  WingSpec w = flat_wing(40.0, 1.0, 30, nc, Spacing::half_cosine);
  UvlmOptions o;
  const double a = 0.05;
  o.freestream_G = Vec3(std::cos(a), 0.0, std::sin(a));
  o.dt = 1.0 / nc;
  o.particles = false;
  o.core_radius = 0.5 / nc;
  const UvlmModel m(build_surface(w), o, std::make_shared<FmmEvaluator>());
  const Vec3 eL(-std::sin(a), 0.0, std::cos(a));
  const double l_inf = m.strip_loads(m.solve_steady().loads)[0].force_per_span.dot(eL);
  UvlmState s = m.start(FrameMotion{});
  double worst = 0.0, s_worst = 0.0;
  for (int k = 1; k <= 6 * nc; ++k) {
    m.advance(s, FrameMotion{});
    const double sv = 2.0 * s.t;
    const double ratio = m.strip_loads(s.loads)[0].force_per_span.dot(eL) / l_inf;
    const double phi = 1 - 0.165 * std::exp(-0.0455 * sv) - 0.335 * std::exp(-0.3 * sv);
    if (sv >= 1.0 - 1e-12 && std::fabs(ratio - phi) > worst) {
      worst = std::fabs(ratio - phi);
      s_worst = sv;
    }
    if (k % (nc / 2) == 0) std::printf("A4 s = %5.2f  L/L_inf = %.4f  Wagner %.4f  diff %+.4f\n", sv, ratio, phi, ratio - phi);
  }
  std::printf("A4: max |L/L_inf - phi| for s >= 1 = %.4f at s = %.2f (tolerance 0.03)\n", worst, s_worst);
  CHECK(worst <= 0.03);
}

namespace {
// A5's set-up: flat rectangular wing, chord 1, semi-span 10 with its mirror image (AR 20), 16
// half-cosine strips, 8 chordwise panels, U = 1; the panel wake as in A4, summed by the fast
// multipole method as there (the panel wake grows to 6300 panels at k = 0.1: direct summation,
// which gave the same printed figures, took 7.3 times as long: 711 s against 97 s). Motion: plunge
// z = 0.01 sin(w t) (positive up), or pitch 0.5 deg sin(w t) about the quarter chord, k = w b/U.
// The midspan strip's lift (positive up) is fitted over the last period, after 10 chords plus a
// quarter period of transient, by a sin + b cos + c; Theodorsen (h positive down):
//   L = pi rho b^2 (h'' + U alpha' - b a alpha'') + 2 pi rho U b C(k) (h' + U alpha + b (1/2 - a) alpha'),
//   C(k) = H1(k) / (H1(k) + i H0(k)),  H_n = J_n - i Y_n,  a = -1/2 (quarter chord).
// Returns the lattice's complex lift over Theodorsen's and prints both. A5Wing changes the wing
// and the wake (the particle wake with the model's default core, for instance).
struct A5Wing {
  double semi_span = 10.0;
  int spanwise = 16, chordwise = 8;
  bool particles = false;
  double core = 0.0;  // 0: the model's default with particles, 0.5 c / chordwise without
};
std::complex<double> a5_lift_ratio(Spacing chord_spacing, double dt, bool pitch, double k, const A5Wing& wing = {}) {
  using cd = std::complex<double>;
  const double U = 1.0, c = 1.0, b = 0.5, rho = 1.225, a = -0.5;
  const int nc = wing.chordwise;
  WingSpec w = flat_wing(wing.semi_span, c, wing.spanwise, nc, Spacing::half_cosine);
  w.chord_spacing = chord_spacing;
  UvlmOptions o;
  o.freestream_G = Vec3(U, 0.0, 0.0);
  o.density = rho;
  o.dt = dt;
  o.particles = wing.particles;
  o.core_radius = wing.core > 0.0 || wing.particles ? wing.core : 0.5 / nc;
  if (wing.particles) o.box_length = 30.0;  // the particles kept over the fitted period's 23 chords
  const UvlmModel m(build_surface(w), o, std::make_shared<FmmEvaluator>());
  const cd I(0.0, 1.0);
  auto H2 = [](int n, double x) { return cd(std::cyl_bessel_j(n, x), -std::cyl_neumann(n, x)); };
  const double om = k * U / b, T = 2.0 * pi / om;
  PrescribedMotion pm;
  const double th0 = 0.5 * pi / 180.0, z0 = 0.01;
  if (pitch) {
    pm.pitch_amplitude_rad = th0;
    pm.pitch_frequency_hz = 1.0 / T;
    pm.axis_x = 0.25 * c;  // the leading edge is at x = 0
  } else {
    pm.plunge_amplitude_m = z0;
    pm.plunge_frequency_hz = 1.0 / T;
  }
  const double t_fit = 10.0 * c / U + 0.25 * T, t_end = t_fit + T;
  UvlmState s = m.start(pm.at(0.0));
  std::vector<double> ts, ls;
  for (int n = 1; n * o.dt <= t_end + 1e-9; ++n) {
    m.advance(s, pm.at(n * o.dt));
    if (s.t >= t_fit - 1e-9) {
      ts.push_back(s.t);
      ls.push_back(m.strip_loads(s.loads)[0].force_per_span.z());
    }
  }
  Eigen::MatrixXd A(static_cast<Eigen::Index>(ts.size()), 3);
  Eigen::VectorXd y(static_cast<Eigen::Index>(ts.size()));
  for (std::size_t i = 0; i < ts.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    A(r, 0) = std::sin(om * ts[i]);
    A(r, 1) = std::cos(om * ts[i]);
    A(r, 2) = 1.0;
    y(r) = ls[i];
  }
  const Eigen::Vector3d fit = A.colPivHouseholderQr().solve(y);
  const cd L_vlm(fit(1), -fit(0));  // L = Re(L_hat e^{i w t})
  const cd C = H2(1, k) / (H2(1, k) + I * H2(0, k));
  cd L_th;
  if (pitch) {
    const cd al = -I * th0;  // th0 sin(w t)
    L_th = (pi * rho * b * b * (I * om * U + b * a * om * om) +
            2.0 * pi * rho * U * b * C * (U + b * (0.5 - a) * I * om)) * al;
  } else {
    const cd h = I * z0;  // h = -z = -z0 sin(w t)
    L_th = (-pi * rho * b * b * om * om + 2.0 * pi * rho * U * b * C * I * om) * h;
  }
  const cd ratio = L_vlm / L_th;
  std::printf("A5 %-6s k = %.1f, %s chordwise, dt = %.4f c/U%s: |L| = %.5f N/m, Theodorsen %.5f (%+.2f %%), phase "
              "%+.2f deg from Theodorsen's (C(k) = %.4f %+.4fi)\n",
              pitch ? "pitch" : "plunge", k, chord_spacing == Spacing::cosine ? "cosine" : "uniform", dt,
              wing.particles ? (", particles after " + std::to_string(m.wake_panel_rows()) + " rows").c_str() : "",
              std::abs(L_vlm), std::abs(L_th), 100.0 * (std::abs(ratio) - 1.0), std::arg(ratio) * 180.0 / pi,
              C.real(), C.imag());
  return ratio;
}
}  // namespace

TEST_CASE("A5: harmonic plunge and pitch of an AR 20 wing against Theodorsen, k = 0.1, 0.3, 0.5",
          "[validation][slow]") {
  // a5_lift_ratio's set-up with uniform chordwise panels and dt = c/(8 U)
  double worst_amp = 0.0, worst_phase = 0.0;
  for (const bool pitch : {false, true})
    for (const double k : {0.1, 0.3, 0.5}) {
      const std::complex<double> r = a5_lift_ratio(Spacing::uniform, 1.0 / 8.0, pitch, k);
      const double amp = std::abs(r) - 1.0, phase = std::arg(r) * 180.0 / pi;
      worst_amp = std::max(worst_amp, std::fabs(amp));
      worst_phase = std::max(worst_phase, std::fabs(phase));
      CHECK(std::fabs(amp) <= 0.05);
      CHECK(std::fabs(phase) <= 5.0);
    }
  std::printf("A5: largest amplitude error %.2f %% (limit 5 %%), largest phase error %.2f deg (limit 5)\n",
              100.0 * worst_amp, worst_phase);
}

TEST_CASE("A5 with cosine chordwise panels at two time steps: the newest shed vortex a quarter step behind the "
          "trailing edge", "[validation]") {
  // Cosine spacing makes the trailing-edge panel short (0.038 c at 8 panels), so a wake row of
  // U dt differs from it at any usual step. Shedding a quarter panel behind the edge (the scheme
  // until 2026-12) gave 0.61 / 0.83 of Theodorsen at dt = c/(4U) / c/(8U) in a 2D model of the
  // lattice; a quarter step, +1.5 / +1.8 % here. Plunge k = 0.5 at dt = c/(8U) and c/(16U): A5's
  // tolerances at both, and the two within 2 %.
  const std::complex<double> r1 = a5_lift_ratio(Spacing::cosine, 1.0 / 8.0, false, 0.5);
  const std::complex<double> r2 = a5_lift_ratio(Spacing::cosine, 1.0 / 16.0, false, 0.5);
  for (const auto& r : {r1, r2}) {
    CHECK(std::fabs(std::abs(r) - 1.0) <= 0.05);
    CHECK(std::fabs(std::arg(r) * 180.0 / pi) <= 5.0);
  }
  std::printf("A5, cosine: |L| ratio %.4f at c/(8U), %.4f at c/(16U) (within 2 %% of each other)\n", std::abs(r1),
              std::abs(r2));
  CHECK(std::abs(std::abs(r2) / std::abs(r1) - 1.0) <= 0.02);
}

TEST_CASE("A5 with the particle wake: a chord of wake panels before the particles keeps the plunge lift "
          "independent of the step", "[validation]") {
  // The seed example's lattice in chords: semi-span 4.56 c with its mirror image, 24 strips, 12
  // cosine chordwise panels, the default core (the strip width, 0.19 c), particles after a chord
  // of wake panels (8 / 16 rows). Plunge at k = 0.3 (the seed's critical mode: 0.32), dt = 0.13
  // and 0.065 c/U (the example's 1 ms and 0.5 ms at 130 m/s). Midspan lift of this AR 9.1 wing
  // against Theodorsen: A5's tolerances at both steps, and the two within 1.5 % and 0.5 deg of
  // each other. With one row (the lattice until 2026-12-14) they were 0.974 / 0.997 and +1.38 /
  // +2.08 deg (and 1.025, +3.61 deg at 0.0325 c/U): 2.3 % and 0.7 deg apart.
  A5Wing wing;
  wing.semi_span = 4.56;
  wing.spanwise = 24;
  wing.chordwise = 12;
  wing.particles = true;
  const std::complex<double> r1 = a5_lift_ratio(Spacing::cosine, 0.13, false, 0.3, wing);
  const std::complex<double> r2 = a5_lift_ratio(Spacing::cosine, 0.065, false, 0.3, wing);
  for (const auto& r : {r1, r2}) {
    CHECK(std::fabs(std::abs(r) - 1.0) <= 0.05);
    CHECK(std::fabs(std::arg(r) * 180.0 / pi) <= 5.0);
  }
  const double d_amp = std::abs(r2) / std::abs(r1) - 1.0, d_phase = (std::arg(r2) - std::arg(r1)) * 180.0 / pi;
  std::printf("A5 with particles: |L| ratio %.4f / %.4f, phase %+.3f / %+.3f deg at 0.13 / 0.065 c/U: %+.2f %% "
              "(limit 1.5 %%), %+.3f deg (limit 0.5) apart\n",
              std::abs(r1), std::abs(r2), std::arg(r1) * 180.0 / pi, std::arg(r2) * 180.0 / pi, 100.0 * d_amp, d_phase);
  CHECK(std::fabs(d_amp) <= 0.015);
  CHECK(std::fabs(d_phase) <= 0.5);
}

TEST_CASE("A6: a thin vortex ring of particles translates at Kelvin's speed", "[validation]") {
  // ring radius R, circulation Gamma, particle core sigma. A line of these particles forms the 2D
  // core zeta_2D(rho) = (2/pi)(1 + rho^2)^-3 / sigma^2, whose Saffman self-induced speed is
  // Gamma/(4 pi R)(ln(8R/sigma) - 5/12) = Kelvin's uniform core of radius a = sigma e^(1/6).
  const double R = 1.0, G = 1.0, sigma = 0.05;
  const int N = 400;  // spacing 2 pi R / N = 0.31 sigma
  const double a = sigma * kelvin_core_factor;
  const double U_ref = G / (4 * pi * R) * (std::log(8 * R / a) - 0.25);
  ParticleSet p(N);
  for (int k = 0; k < N; ++k) {
    const double ph = 2 * pi * k / N, dl = 2 * pi * R / N;
    p.add(R * std::cos(ph), R * std::sin(ph), 0.0, -G * dl * std::sin(ph), G * dl * std::cos(ph), 0.0, sigma);
  }
  // explicit AB2 needs dt well below the core's rotation time 2 pi sigma^2 / Gamma = 0.016
  const double dt = 0.002;
  const int steps = 250;
  DirectEvaluator ev;
  for (int k = 0; k < steps; ++k) advance_particles(p, ev, ParticleStep{dt, 0.0, Vec3::Zero(), false});
  double zc = 0.0, rmean = 0.0;
  for (int k = 0; k < N; ++k) {
    zc += p.z[k] / N;
    rmean += std::hypot(p.x[k], p.y[k]) / N;
  }
  const double U = zc / (steps * dt);
  std::printf("A6: ring speed %.5f, Kelvin (a = sigma e^(1/6) = %.4f) %.5f, %+.2f %%; radius after %.2f: %.5f\n",
              U, a, U_ref, 100 * (U / U_ref - 1), steps * dt, rmean);
  CHECK(std::fabs(U / U_ref - 1.0) <= 0.03);
  CHECK(std::fabs(rmean - R) < 1e-3);
}

// ---- equivalent paths -------------------------------------------------------------------------------

TEST_CASE("equivalent paths: zero motion and driven nodes equal the static wing, a yawing frame equals "
          "the geometry built yawed",
          "[regression]") {
  const double a = 5.0 * pi / 180.0;
  UvlmOptions o;
  o.freestream_G = 10.0 * Vec3(std::cos(a), 0.0, std::sin(a));
  o.dt = 0.02;
  o.panel_rows = 2;
  const int steps = 12;
  {
    const UvlmModel m(build_surface(flat_wing(4.0, 1.0, 8, 4)), o);
    UvlmState s0 = m.start(FrameMotion{});
    PrescribedMotion zero;
    zero.pitch_frequency_hz = 3.0;
    zero.plunge_frequency_hz = 2.0;
    zero.axis_x = 0.25;
    UvlmState s1 = m.start(zero.at(0.0));
    UvlmState s2 = m.start(FrameMotion{});
    const std::vector<Vec3> vel(m.grid().nodes.size(), Vec3::Zero());
    for (int k = 1; k <= steps; ++k) {
      m.advance(s0, FrameMotion{});
      m.advance(s1, zero.at(k * o.dt));
      m.advance(s2, m.grid().nodes, vel);
    }
    const double e1 = rel(s1.loads.force, s0.loads.force), e2 = rel(s2.loads.force, s0.loads.force);
    std::printf("static vs zero-amplitude motion: %.2e; vs driven nodes: %.2e (relative force, %zu particles)\n",
                e1, e2, s0.particles.size());
    REQUIRE(s0.particles.size() > 0);
    CHECK(e1 <= 1e-10);
    CHECK(e2 <= 1e-10);
    CHECK(rel(s2.loads.moment0, s0.loads.moment0) <= 1e-10);
  }
  {
    const double psi = 10.0 * pi / 180.0;
    WingSpec w = flat_wing(4.0, 1.0, 8, 4);
    w.symmetric = false;  // a yawed half wing and its mirror image are not mirror images
    const SurfaceGrid g = build_surface(w);
    SurfaceGrid gy = g;
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(psi, Vec3::UnitZ()).toRotationMatrix();
    for (auto& n : gy.nodes) n = Rz * n;
    const UvlmModel mf(g, o), mb(gy, o);
    FrameMotion yaw;
    yaw.R_GB = Rz;
    UvlmState sf = mf.start(yaw), sb = mb.start(FrameMotion{});
    for (int k = 1; k <= steps; ++k) {
      mf.advance(sf, yaw);
      mb.advance(sb, FrameMotion{});
    }
    const double e = rel(sf.loads.force, sb.loads.force);
    const double em = rel(sf.loads.moment0, sb.loads.moment0);
    std::printf("yawed by the frame vs built yawed: force %.2e, moment %.2e relative\n", e, em);
    CHECK(e <= 1e-10);
    CHECK(em <= 1e-10);
  }
}
