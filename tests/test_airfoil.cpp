// NACA 4-digit geometry against its defining closed forms.
#include "swirl/aero/airfoil.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

using swirl::aero::Airfoil;

TEST_CASE("NACA 0012 thickness: 12 % maximum near 30 % chord, closed trailing edge", "[unit]") {
  const Airfoil a = Airfoil::parse("NACA0012");
  double tmax = 0, xmax = 0;
  for (int i = 0; i <= 10000; ++i) {
    const double x = i / 10000.0;
    if (2 * a.thickness(x) > tmax) {
      tmax = 2 * a.thickness(x);
      xmax = x;
    }
  }
  std::printf("NACA0012: t_max = %.5f at x = %.4f (reference 0.12 at 0.30); z_t(1) = %.2e (closed: 0)\n",
              tmax, xmax, a.thickness(1.0));
  CHECK(tmax == Approx(0.12).margin(2e-4));
  CHECK(xmax == Approx(0.30).margin(0.01));
  CHECK(std::fabs(a.thickness(1.0)) < 1e-4 * 0.12);
  CHECK(a.camber(0.5) == 0.0);
}

TEST_CASE("NACA 2412 camber: 2 % at 40 % chord, slope zero there", "[unit]") {
  const Airfoil a = Airfoil::parse("naca 2412");
  std::printf("NACA2412: z_c(0.4) = %.6f (reference 0.02), dz_c/dx(0.4) = %.2e (reference 0)\n",
              a.camber(0.4), a.camber_slope(0.4));
  CHECK(a.camber(0.4) == Approx(0.02).epsilon(1e-12));
  CHECK(std::fabs(a.camber_slope(0.4)) < 1e-14);
  // the mean line is continuous at p and meets the trailing edge at zero
  CHECK(std::fabs(a.camber(1.0)) < 1e-14);
  CHECK(a.name() == "NACA2412");
  double xu = 0, zu = 0;
  a.surface(0.4, true, xu, zu);
  CHECK(zu == Approx(0.02 + a.thickness(0.4)).epsilon(1e-12));
}

TEST_CASE("airfoil names are checked", "[unit]") {
  CHECK(Airfoil::parse("flat").is_flat());
  CHECK_THROWS_AS(Airfoil::parse("NACA00X2"), std::invalid_argument);
  CHECK_THROWS_AS(Airfoil::parse("NACA0000"), std::invalid_argument);
  CHECK_THROWS_AS(Airfoil::parse("clarky"), std::invalid_argument);
  CHECK_THROWS_AS(Airfoil::parse("NACA2012"), std::invalid_argument);  // camber without position
}
