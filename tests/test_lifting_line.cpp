// The steady nonlinear lifting line against Prandtl's elliptic-wing result (VALIDATION.md A1).
#include "swirl/aero/lifting_line.hpp"
#include "swirl/aero/polar.hpp"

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
