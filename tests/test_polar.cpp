// Airfoil polars: the shipped NACA 0012 table (XFOIL + Viterna-Corrigan) and the CSV reader.
#include "swirl/aero/polar.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <numbers>
#include <sstream>

using namespace swirl::aero;

namespace {
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

// Message of the PolarError thrown when parsing `text` as file "t.csv".
std::string parse_error(const std::string& text) {
  std::istringstream in(text);
  try {
    (void)Polar::parse_csv(in, "t.csv");
  } catch (const PolarError& e) {
    return e.what();
  }
  return "(no error)";
}

// A valid two-row-per-end body for small hand-written tables.
const char* full_range = "-180,0,0.02,0\n0,0,0.01,0\n180,0,0.02,0\n";
}  // namespace

TEST_CASE("NACA 0012 table: lift slope in the attached range", "[validation]") {
  const Polar p = Polar::read_csv(shipped_naca0012_polar_path());
  // least-squares slope of cl through the table points in -4...4 deg
  double sxy = 0, sxx = 0;
  const PolarBlock& b = p.blocks().front();
  for (std::size_t i = 0; i < b.alpha_rad.size(); ++i)
    if (std::abs(b.alpha_rad[i]) <= 4.0 * deg + 1e-12) {
      sxy += b.alpha_rad[i] * b.cl[i];
      sxx += b.alpha_rad[i] * b.alpha_rad[i];
    }
  const double slope = sxy / sxx;
  const double ref = 2 * pi * (1 + 0.77 * 0.12);  // thick-airfoil potential-flow estimate
  std::printf("NACA 0012 (XFOIL, Re 1e6): dcl/dalpha = %.3f /rad, 2 pi (1 + 0.77 t/c) = %.3f /rad, "
              "ratio %.3f\n", slope, ref, slope / ref);
  // The viscous slope lies below the inviscid one (boundary-layer decambering), by 5-15 %
  // for NACA 0012 at Re = 1e6.
  CHECK(slope / ref > 0.85);
  CHECK(slope / ref < 1.0);
}

TEST_CASE("NACA 0012 table: zero lift at zero incidence and symmetry", "[unit]") {
  const Polar p = Polar::read_csv(shipped_naca0012_polar_path());
  const PolarCoefficients c0 = p.at(0.0);
  std::printf("cl(0) = %.5f (reference 0), cm(0) = %.5f (reference 0)\n", c0.cl, c0.cm);
  CHECK(std::abs(c0.cl) < 1e-4);
  CHECK(std::abs(c0.cm) < 1e-4);
  double dcl = 0, dcd = 0, dcm = 0;
  for (double a = 0.0; a <= 180.0; a += 0.25) {
    const PolarCoefficients u = p.at(a * deg), l = p.at(-a * deg);
    dcl = std::max(dcl, std::abs(u.cl + l.cl));
    dcd = std::max(dcd, std::abs(u.cd - l.cd));
    dcm = std::max(dcm, std::abs(u.cm + l.cm));
  }
  std::printf("symmetry: max |cl(a) + cl(-a)| = %.5f, |cd(a) - cd(-a)| = %.5f, "
              "|cm(a) + cm(-a)| = %.5f (XFOIL's two sweeps; reference 0)\n", dcl, dcd, dcm);
  CHECK(dcl < 0.005);
  CHECK(dcd < 0.001);
  CHECK(dcm < 0.002);
  // periodic: +-180 deg agree and angles wrap
  CHECK(std::abs(p.at(pi).cl - p.at(-pi).cl) < 1e-12);
  CHECK(std::abs(p.at(pi).cd - p.at(-pi).cd) < 1e-12);
  CHECK(std::abs(p.at(190 * deg).cl - p.at(-170 * deg).cl) < 1e-12);
  CHECK(std::abs(p.at(-400 * deg).cd - p.at(-40 * deg).cd) < 1e-12);
}

TEST_CASE("NACA 0012 table: continuity at the XFOIL/Viterna junction", "[unit]") {
  const Polar p = Polar::read_csv(shipped_naca0012_polar_path());
  const PolarBlock& b = p.blocks().front();
  // the junction: the row of largest cl (the stall point, last XFOIL row on that side)
  std::size_t js = 0;
  for (std::size_t i = 0; i < b.cl.size(); ++i)
    if (b.cl[i] > b.cl[js]) js = i;
  for (int side : {+1, -1}) {
    std::size_t j = js;
    if (side < 0)
      for (std::size_t i = 0; i < b.cl.size(); ++i)
        if (b.cl[i] < b.cl[j]) j = i;
    const double as = b.alpha_rad[j];
    // the first two Viterna rows beyond the junction, extrapolated back to it
    const std::size_t k1 = side > 0 ? j + 1 : j - 1, k2 = side > 0 ? j + 2 : j - 2;
    const double t = (as - b.alpha_rad[k1]) / (b.alpha_rad[k2] - b.alpha_rad[k1]);
    const double cl_ex = b.cl[k1] + t * (b.cl[k2] - b.cl[k1]);
    const double cd_ex = b.cd[k1] + t * (b.cd[k2] - b.cd[k1]);
    const double cm_ex = b.cm[k1] + t * (b.cm[k2] - b.cm[k1]);
    std::printf("junction %+.2f deg: XFOIL cl %.4f cd %.4f cm %.4f; Viterna extrapolated back "
                "cl %.4f cd %.4f cm %.4f\n", as / deg, b.cl[j], b.cd[j], b.cm[j], cl_ex, cd_ex,
                cm_ex);
    CHECK(std::abs(cl_ex - b.cl[j]) < 0.02);
    CHECK(std::abs(cd_ex - b.cd[j]) < 0.005);
    CHECK(std::abs(cm_ex - b.cm[j]) < 0.005);
  }
  // no jumps anywhere: |dcl/dalpha| below 0.15 /deg between neighbouring rows (the attached
  // slope is about 0.11 /deg), |dcd/dalpha| below 0.05 /deg
  double mcl = 0, mcd = 0;
  for (std::size_t i = 1; i < b.cl.size(); ++i) {
    const double da = (b.alpha_rad[i] - b.alpha_rad[i - 1]) / deg;
    mcl = std::max(mcl, std::abs(b.cl[i] - b.cl[i - 1]) / da);
    mcd = std::max(mcd, std::abs(b.cd[i] - b.cd[i - 1]) / da);
  }
  std::printf("largest |dcl/dalpha| %.4f /deg (bound 0.15), |dcd/dalpha| %.4f /deg (bound 0.05)\n",
              mcl, mcd);
  CHECK(mcl < 0.15);
  CHECK(mcd < 0.05);
  // beyond stall: the flat-plate-like maximum drag near 90 deg
  CHECK(p.at(90 * deg).cd == Approx(2.01).margin(0.01));
  CHECK(std::abs(p.at(90 * deg).cl) < 0.01);
}

TEST_CASE("Polar reader: errors name the file, line and problem", "[unit]") {
  CHECK_THAT(parse_error("# only comments\n"), Catch::Contains("t.csv: no header"));
  CHECK_THAT(parse_error("alpha_deg,cl,cd,cx\n"),
             Catch::Contains("t.csv:1: unknown column 'cx'"));
  CHECK_THAT(parse_error("# c\nalpha_deg,cl,cd\n"), Catch::Contains("t.csv:2: missing column 'cm'"));
  CHECK_THAT(parse_error("alpha_deg,cl,cd,cm,cl\n"), Catch::Contains("t.csv:1: column 'cl' appears twice"));
  CHECK_THAT(parse_error("alpha_deg,cl,cd,cm\n-180,0,0.02,0\n0,zero,0.01,0\n"),
             Catch::Contains("t.csv:3: cl: 'zero' is not a finite number"));
  CHECK_THAT(parse_error("alpha_deg,cl,cd,cm\n-180,0,0.02,0\n0,0,0.01\n"),
             Catch::Contains("t.csv:3: expected 4 values, found 3"));
  CHECK_THAT(parse_error("alpha_deg,cl,cd,cm\n-180,0,0.02,0\n10,0,0.01,0\n5,0,0.01,0\n"),
             Catch::Contains("t.csv:4: alpha_deg must increase strictly"));
  CHECK_THAT(parse_error("alpha_deg,cl,cd,cm\n-20,0,0.02,0\n20,0,0.02,0\n"),
             Catch::Contains("t.csv:2: alpha_deg must span -180 to 180 deg"));
  CHECK_THAT(parse_error("alpha_deg,cl,cd,cm\n-180,0,-0.02,0\n"), Catch::Contains("t.csv:2: cd must be >= 0"));
  CHECK_THAT(parse_error("alpha_deg,cl,cd,cm\n-180,0,nan,0\n"), Catch::Contains("t.csv:2: cd:"));
  CHECK_THAT(parse_error(std::string("reynolds,alpha_deg,cl,cd,cm\n") + "2e6,-180,0,0.02,0\n" +
                         "2e6,180,0,0.02,0\n1e6,-180,0,0.02,0\n"),
             Catch::Contains("t.csv:4: Reynolds blocks must be contiguous and in increasing order"));
  CHECK_THAT(parse_error(std::string("alpha_deg,cl,cd,cm\n") + full_range), Catch::Equals("(no error)"));
  try {
    (void)Polar::read_csv("/nonexistent/polar.csv");
    FAIL("no error for a missing file");
  } catch (const PolarError& e) {
    CHECK_THAT(e.what(), Catch::Contains("/nonexistent/polar.csv: cannot open"));
  }
}

TEST_CASE("Polar: interpolation in alpha and in log Reynolds between blocks", "[unit]") {
  // cl = k 2 pi sin(alpha) sampled every 10 deg, k = 0.9 at Re 1e5 and 1.0 at Re 1e6
  std::ostringstream s;
  s.precision(17);
  s << "# two blocks\ncm,cd,cl,alpha_deg,reynolds\n";
  for (double re : {1e5, 1e6})
    for (int a = -180; a <= 180; a += 10)
      s << 0.0 << "," << 0.01 << "," << (re == 1e5 ? 0.9 : 1.0) * 2 * pi * std::sin(a * deg) << ","
        << a << "," << re << "\n";
  std::istringstream in(s.str());
  const Polar p = Polar::parse_csv(in, "two.csv");
  REQUIRE(p.blocks().size() == 2);
  // alpha halfway between rows, Re at the geometric mean: w = 1/2 in log Re
  const double a = 15 * deg, re = std::sqrt(1e5 * 1e6);
  const double lin = 0.5 * (std::sin(10 * deg) + std::sin(20 * deg)) * 2 * pi;
  const double expect = 0.95 * lin;
  std::printf("cl(15 deg, Re 3.16e5) = %.6f, reference %.6f\n", p.at(a, re).cl, expect);
  CHECK(p.at(a, re).cl == Approx(expect).epsilon(1e-12));
  CHECK(p.at(a, 1e3).cl == Approx(0.9 * lin).epsilon(1e-12));   // clamped below
  CHECK(p.at(a, 1e8).cl == Approx(lin).epsilon(1e-12));         // clamped above
  CHECK_THROWS_AS(p.at(a, 0.0), std::invalid_argument);         // blocks need a Reynolds number
}
