// The steady nonlinear lifting line against Prandtl's elliptic-wing result (VALIDATION.md A1), and
// the unsteady lifting-line wing with its free particle wake (uvlm.hpp, UvlmOptions::polar)
// against the steady one.
#include "swirl/aero/lifting_line.hpp"
#include "swirl/aero/polar.hpp"
#include "swirl/aero/rotor.hpp"  // air_dynamic_viscosity
#include "swirl/aero/uvlm.hpp"

#include <memory>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace swirl::aero;

namespace {
constexpr double pi = std::numbers::pi;

WingSpec wing(double semi_span, double chord, bool elliptic, int ns) {
  WingSpec w;
  w.semi_span = semi_span;
  w.chord = chord;
  w.elliptic = elliptic;
  w.spanwise = ns;
  w.chordwise = 1;
  w.span_spacing = Spacing::half_cosine;
  w.chord_spacing = Spacing::uniform;
  return w;
}
}  // namespace

TEST_CASE("A1: elliptic flat wing AR 8 by the lifting line against 2 pi / (1 + 2 / AR)", "[validation]") {
  const double AR = 8.0, s = 4.0, c0 = 8.0 * s / (pi * AR), alpha = 2.0 * pi / 180;
  const double ref = 2 * pi / (1 + 2 / AR);
  LiftingLineOptions o;
  o.freestream = 10.0 * Vec3(std::cos(alpha), 0.0, std::sin(alpha));
  const SectionLift thin = [](double a) { return 2 * pi * a; };
  std::printf("A1 elliptic AR 8, lifting line (thin-airfoil sections, half-cosine strips):\n");
  double last = 0;
  for (int ns : {20, 40, 80, 160}) {
    const LiftingLineResult r = solve_lifting_line(build_surface(wing(s, c0, true, ns)), thin, o);
    const double q = 0.5 * o.density * 100.0;
    const Vec3 eL(-std::sin(alpha), 0.0, std::cos(alpha));
    last = r.force.dot(eL) / (q * r.area) / alpha;
    std::printf("  %4d strips  C_L_alpha = %.4f /rad  (reference %.3f, %+.2f %%), %d Newton iterations\n", ns, last, ref,
                100 * (last / ref - 1), r.iterations);
  }
  CHECK(std::fabs(last / ref - 1) <= 0.02);
}

TEST_CASE("lifting line with the NACA 0012 polar: converges, below the 2D polar, bending over toward stall", "[unit]") {
  const Polar polar = Polar::read_csv(shipped_naca0012_polar_path());
  const SectionLift cl = [&](double a) { return polar.at(a).cl; };
  const SurfaceGrid g = build_surface(wing(4.0, 1.0, false, 40));
  double prev_CL = 0, slope8 = 0;
  for (double deg : {2.0, 8.0, 14.0}) {
    const double a = deg * pi / 180;
    LiftingLineOptions o;
    o.freestream = 20.0 * Vec3(std::cos(a), 0.0, std::sin(a));
    const LiftingLineResult r = solve_lifting_line(g, cl, o);
    const double CL = r.force.dot(Vec3(-std::sin(a), 0.0, std::cos(a))) / (0.5 * o.density * 400.0 * r.area);
    std::printf("rectangular AR 8, NACA 0012 polar, alpha %4.1f deg: C_L = %.4f (C_L/alpha %.3f /rad), %d iterations\n",
                deg, CL, CL / a, r.iterations);
    CHECK(CL > prev_CL);                // lift grows with alpha
    CHECK(CL < polar.at(a).cl);         // the finite wing lifts less than its section
    if (deg == 8.0) slope8 = CL / a;
    if (deg == 14.0) CHECK(CL / a < slope8);  // the section polar bends over toward stall
    prev_CL = CL;
  }
}

TEST_CASE("unsteady lifting lines with a free particle wake: an impulsive start converges to the steady nonlinear "
          "lifting line", "[validation]") {
  // AR 8 rectangular NACA 0012 wing (root: symmetry), 16 cosine strips, U = 10 m/s, 30 chords of
  // travel with a wake kept for 60 m. The steady solution (Phillips & Snyder) has a flat wake of
  // straight legs along V_inf; the free wake rolls up and is deflected by its own downwash, so the
  // two part with the lift: limits 0.5 % in the linear range (5 deg) and 1.5 % at 12 deg, where
  // the polar bends over (cl 1.19 against 2 pi alpha = 1.32).
  const auto polar = std::make_shared<const Polar>(Polar::read_csv(shipped_naca0012_polar_path()));
  WingSpec w;
  w.semi_span = 4.0;
  w.chord = 1.0;
  w.symmetric = true;
  w.airfoil = Airfoil::parse("NACA0012");
  w.chordwise = 1;
  w.spanwise = 16;
  w.span_spacing = Spacing::cosine;
  const SurfaceGrid g = build_surface(w);
  for (const double deg : {5.0, 12.0}) {
    const double a = deg * pi / 180.0, U = 10.0, rho = 1.225;
    UvlmOptions o;
    o.freestream_G = U * Vec3(std::cos(a), 0.0, std::sin(a));
    o.dt = 0.1;
    o.box_length = 60.0;
    o.polar = polar;
    o.particle_capacity = 20000;
    const UvlmModel m(g, o);
    const Vec3 eL(-std::sin(a), 0.0, std::cos(a));
    const double q = 0.5 * rho * U * U * m.reference_area();
    UvlmState s = m.start(FrameMotion{});
    for (int k = 0; k < 300; ++k) m.advance(s, FrameMotion{});
    LiftingLineOptions lo;
    lo.freestream = o.freestream_G;
    lo.density = rho;
    const double Re = rho * U * 1.0 / air_dynamic_viscosity;
    const auto st = solve_lifting_line(g, [&](double al) { return polar->at(al, Re).cl; }, lo);
    const double cl = s.loads.force.dot(eL) / q, cl_st = st.force.dot(eL) / q;
    const double lim = deg < 10.0 ? 0.005 : 0.015;
    std::printf("lifting-line wing at %4.1f deg after 30 chords: CL %.5f, steady lifting line %.5f (%+.2f %%, limit "
                "%.1f %%), %zu particles\n", deg, cl, cl_st, 100.0 * (cl / cl_st - 1.0), 100.0 * lim,
                s.particles.size());
    CHECK(std::fabs(cl / cl_st - 1.0) <= lim);
    CHECK(s.particles.size() > 0);
  }
  // the lattice's steady solve is not a lifting line's: asking for it is an error
  UvlmOptions o;
  o.polar = polar;
  CHECK_THROWS_AS(UvlmModel(g, o).solve_steady(), std::logic_error);
  WingSpec w2 = w;
  w2.chordwise = 2;
  CHECK_THROWS_AS(UvlmModel(build_surface(w2), o), std::invalid_argument);
}
