// Blade-element rotor: steady BEM against momentum theory, Pitt-Peters dynamic inflow against
// the steady solution and its own time constant, hub-motion derivatives, windmilling trim.
#include "swirl/aero/rotor.hpp"
#include "seed_propeller.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

using namespace swirl::aero;

namespace {
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;
constexpr double rho = 1.225;
constexpr double V133 = 133.0;
const double omega2500 = 2500.0 * 2 * pi / 60;

std::shared_ptr<const Polar> naca0012() {
  static auto p = std::make_shared<const Polar>(Polar::read_csv(shipped_naca0012_polar_path()));
  return p;
}

// The seed propeller (seed_propeller.hpp) with 24 radial elements.
Rotor seed_rotor(RotationSense sense = RotationSense::counterclockwise) {
  return Rotor(seed_propeller_spec(sense, 24), naca0012());
}

RotorInputs axial(double V, double collective) { return axial_inputs(V, omega2500, rho, collective); }

// Settles the Pitt-Peters state; returns the mean loads over the last revolution.
MeanLoads settle(const Rotor& r, RotorState& st, const RotorInputs& in, int revs = 30,
                 const RotorOptions& o = {}) {
  return march_revolutions(r, st, in, revs, 72, o);
}
}  // namespace

TEST_CASE("Steady BEM in hover against momentum theory (ideal twist, uniform inflow)", "[validation]") {
  // Linear lift cl = 2 pi alpha, no drag, no losses; ideal twist beta = theta_t / x makes the
  // inflow uniform; closed form (small angles, no swirl):
  //   lambda = (sigma a / 16) (sqrt(1 + 32 theta_t / (sigma a)) - 1),  sigma = N c / (pi R)
  PolarBlock b;
  for (double a : {-180.0, -20.0, 20.0, 180.0}) {
    b.alpha_rad.push_back(a * deg);
    b.cl.push_back(std::abs(a) <= 20 ? 2 * pi * a * deg : 0.0);
    b.cd.push_back(0.0);
    b.cm.push_back(0.0);
  }
  auto polar = std::make_shared<const Polar>(Polar::from_blocks({b}, "linear"));
  RotorSpec s;
  s.blades = 3;
  s.radius = 1.0;
  s.hub_radius = 0.2;
  s.chord_r_over_R = {0.0, 1.0};
  s.chord_m = {0.06, 0.06};
  const double theta_t = 4.0 * deg;
  for (int k = 0; k <= 80; ++k) {
    const double x = 0.2 + 0.8 * k / 80.0;
    s.twist_r_over_R.push_back(x);
    s.twist_rad.push_back(theta_t / x);
  }
  s.radial_elements = 40;
  const Rotor rotor(s, polar);
  const double omega = 100.0, OmR = omega * s.radius;
  const double collective = theta_t / 0.75;  // pitch at 0.75 R
  const BemResult r = solve_bem(rotor, 0.0, omega, rho, collective, BemOptions{false, false});
  const double A = pi * (1.0 - 0.2 * 0.2);  // the bladed annulus
  const double T_mom = 2 * rho * A * r.mean_v * r.mean_v;
  const double sigma = 3 * 0.06 / pi, a = 2 * pi;
  const double lam = sigma * a / 16 * (std::sqrt(1 + 32 * theta_t / (sigma * a)) - 1);
  double vmin = 1e9, vmax = -1e9;
  for (double v : r.v) vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  std::printf("hover BEM: T = %.3f N, 2 rho A v^2 (BEM's mean inflow) = %.3f N (ratio %.5f); "
              "inflow %.4f..%.4f m/s, closed-form uniform %.4f m/s (ratio %.4f)\n",
              r.thrust, T_mom, r.thrust / T_mom, vmin, vmax, lam * OmR, r.mean_v / (lam * OmR));
  CHECK(r.thrust / T_mom == Approx(1.0).margin(0.005));  // uniform to 0.5 % in thrust
  CHECK((vmax - vmin) / r.mean_v < 0.03);                 // ideal twist: near-uniform inflow
  // closed form neglects swirl and uses small angles (phi up to 0.15 rad at the root)
  CHECK(r.mean_v / (lam * OmR) == Approx(1.0).margin(0.02));
}

TEST_CASE("Pitt-Peters inflow converges to the steady momentum/BEM solution (seed propeller, 133 m/s)",
          "[validation]") {
  // Two checks at the BEM's windmilling and 750 N collectives. (1) Without losses and swirl the
  // blade elements with the uniform Pitt-Peters inflow against the same elements with annulus
  // momentum (BEM without losses and swirl): the momentum balance, and the uniform against the
  // annular inflow. (2) With Prandtl's losses (v = v_i / F) and swirl, the default, against the
  // full BEM (Prandtl tip and hub loss, swirl): the model the hybrid mode flies.
  const Rotor rotor = seed_rotor();
  const TrimResult wm = trim_collective_bem(rotor, V133, omega2500, rho, {}, BemOptions{});
  const TrimResult th = trim_collective_bem(rotor, V133, omega2500, rho,
                                            {TrimTarget::Kind::thrust, 750.0}, BemOptions{});
  RotorSpec ps = seed_propeller_spec(RotationSense::counterclockwise, 24);
  ps.tip_loss = false;
  ps.swirl = false;
  const Rotor plain(ps, naca0012());
  for (const auto& [name, coll] : {std::pair{"windmilling", wm.collective}, std::pair{"thrusting", th.collective}}) {
    RotorState st, sf;
    const RotorInputs in = axial(V133, coll);
    const MeanLoads m = settle(plain, st, in);
    const MeanLoads mf = settle(rotor, sf, in);
    const RotorLoads l = calc_rotor_loads(plain, st, in);
    const PittPeters pp = calc_pitt_peters(plain, st, in, l.mean_inverse_loss);
    const double CT = l.forcing(0), mom = 2 * pp.V_T * st.lambda(0);
    const RotorLoads lf = calc_rotor_loads(rotor, sf, in);
    const double CTf = lf.forcing(0),
                 momf = 2 * calc_pitt_peters(rotor, sf, in, lf.mean_inverse_loss).V_T * sf.lambda(0);
    // the same blade elements with annulus momentum: no losses and no swirl (as plain Pitt-Peters)
    const BemResult b0 = solve_bem(rotor, V133, omega2500, rho, coll, BemOptions{false, false, false});
    const BemResult b1 = solve_bem(rotor, V133, omega2500, rho, coll, BemOptions{});
    const BemResult b2 = solve_bem(rotor, V133, omega2500, rho, coll, BemOptions{false, false, true});
    // torque scale: its change per degree of collective (the windmilling torque is near zero)
    const double dQ = solve_bem(rotor, V133, omega2500, rho, coll + 0.5 * deg, BemOptions{false, false, false}).torque -
                      solve_bem(rotor, V133, omega2500, rho, coll - 0.5 * deg, BemOptions{false, false, false}).torque;
    const double OmR = omega2500 * rotor.radius();
    std::printf("%s at %.3f deg: Pitt-Peters without losses and swirl T = %.2f N, Q = %.3f N m, v0 = %.4f m/s, "
                "|ls|,|lc| = %.1e, %.1e; C_T = %.6e vs 2 V_T l0 = %.6e\n  BEM no losses, no swirl: T = %.2f N, "
                "Q = %.3f N m, mean v = %.4f m/s (dQ per deg %.1f N m)\n  BEM no losses, swirl: T = %.2f N, "
                "Q = %.3f N m\n  Pitt-Peters with Prandtl losses and swirl T = %.2f N, Q = %.3f N m against BEM with "
                "them T = %.2f N (%+.2f %%), Q = %.3f N m (%+.2f %% of the larger of |Q| and dQ per deg)\n",
                name, coll / deg, m.thrust, m.torque, st.lambda(0) * OmR, std::abs(st.lambda(1)),
                std::abs(st.lambda(2)), CT, mom, b0.thrust, b0.torque, b0.mean_v, dQ, b2.thrust, b2.torque,
                mf.thrust, mf.torque, b1.thrust, 100 * (mf.thrust / b1.thrust - 1), b1.torque,
                100 * (mf.torque - b1.torque) / std::max(std::abs(b1.torque), std::abs(dQ)));
    CHECK(std::abs(CT - mom) <= 1e-6 * std::abs(CT));          // momentum balance reached
    CHECK(std::abs(CTf - momf) <= 1e-6 * std::abs(CTf));
    CHECK(std::abs(st.lambda(1)) < 1e-9);                       // no harmonic inflow in axial flow
    CHECK(std::abs(st.lambda(2)) < 1e-9);
    // uniform (Pitt-Peters) against annulus (BEM) momentum with the same blade elements:
    // thrust within 5 % (of at least 50 N), torque within 10 % or, at windmilling where it
    // crosses zero, within the torque of 0.1 deg of collective
    CHECK(std::abs(m.thrust - b0.thrust) <= 0.05 * std::max(std::abs(b0.thrust), 50.0));
    CHECK(std::abs(m.torque - b0.torque) <= std::max(0.10 * std::abs(b0.torque), 0.1 * std::abs(dQ)));
    CHECK(std::abs(st.lambda(0) * OmR - b0.mean_v) <= 0.10 * std::abs(b0.mean_v));
    // with losses and swirl against the full BEM: the same bounds
    CHECK(std::abs(mf.thrust - b1.thrust) <= 0.05 * std::max(std::abs(b1.thrust), 50.0));
    CHECK(std::abs(mf.torque - b1.torque) <= std::max(0.10 * std::abs(b1.torque), 0.1 * std::abs(dQ)));
  }
}

TEST_CASE("Pitt-Peters with Prandtl losses settles at the BEM thrust in hover and slow climb (A8's rotor)",
          "[validation]") {
  // A8's hover rotor (2 blades, R 1.143 m, c 0.1905 m, root 0.2 R, NACA 0012, 1250 rpm, 8 deg),
  // untwisted and with the twist 2 deg + 4.5 deg R / r, in hover and climbing at 2 and 8 m/s:
  // the blade elements with the uniform Pitt-Peters inflow, Prandtl's losses (v = v_i / F) and
  // swirl against the BEM with the same elements, losses and swirl. The two momentum balances
  // agree when the Pitt-Peters mass flow is the disc's mean through-flow V + <1/F> v_0 (the
  // annuli's 4 pi r rho F U_P v summed with v = v_0 / F); without the <1/F> the model took
  // v_0 from V + v_0 and settled at 0.896 of BEM in hover (session 27). Bound: the thrust band of
  // the seed propeller's check above and of A8/A9 (5 %); the lossless pair agrees within 0.2 % in
  // hover (710.9 against 709.7 N, untwisted; not asserted here). The torque is printed, not
  // asserted: it is 13-16 % below BEM in hover and 2-6 % at 8 m/s (README: three inflow states
  // do not carry the extra induced power of BEM's annuli with Prandtl's F).
  const double omega = 1250.0 * 2 * pi / 60;
  for (const bool twisted : {false, true}) {
    RotorSpec sp = a8_hover_rotor_spec(16);
    if (twisted) {
      sp.twist_r_over_R.clear();
      sp.twist_rad.clear();
      for (int k = 0; k <= 40; ++k) {
        const double x = 0.2 + 0.8 * k / 40.0;
        sp.twist_r_over_R.push_back(x);
        sp.twist_rad.push_back((2.0 + 4.5 / x) * deg);
      }
    }
    const Rotor rotor(sp, naca0012());
    for (const double V : {0.0, 2.0, 8.0}) {
      RotorState st;
      const RotorInputs in = axial_inputs(V, omega, rho, 8.0 * deg);
      const MeanLoads m = march_revolutions(rotor, st, in, 40, 72);
      const BemResult b = solve_bem(rotor, V, omega, rho, 8.0 * deg, BemOptions{});
      const double kappa = calc_rotor_loads(rotor, st, in).mean_inverse_loss;
      std::printf("A8 rotor, %s, climb %.0f m/s: Pitt-Peters with losses T = %.2f N, Q = %.3f N m (<1/F> = %.4f); "
                  "BEM T = %.2f N (ratio %.4f), Q = %.3f N m (ratio %.4f)\n",
                  twisted ? "twist 2 + 4.5 R/r deg" : "untwisted", V, m.thrust, m.torque, kappa, b.thrust,
                  m.thrust / b.thrust, b.torque, m.torque / b.torque);
      CHECK(kappa > 1.0);
      CHECK(m.thrust == Approx(b.thrust).epsilon(0.05));
      CHECK(m.torque > 0.0);
    }
  }
}

TEST_CASE("Pitt-Peters uniform inflow follows a collective step with the model's time constant",
          "[unit]") {
  const Rotor rotor = seed_rotor();
  RotorInputs in = axial(V133, 45 * deg);
  RotorState st;
  settle(rotor, st, in);
  const double l_start = st.lambda(0);
  in.collective += 0.2 * deg;
  // the model's own time constant t = M11 / (Omega (2 V - dC_T/dl0)), dC_T/dl0 by central
  // differences of the blade loads at the new collective, frozen inflow
  RotorState lo = st, hi = st;
  const double h = 1e-6;
  lo.lambda(0) -= h;
  hi.lambda(0) += h;
  const double dCT = (calc_rotor_loads(rotor, hi, in).forcing(0) - calc_rotor_loads(rotor, lo, in).forcing(0)) / (2 * h);
  const PittPeters pp = calc_pitt_peters(rotor, st, in, calc_rotor_loads(rotor, st, in).mean_inverse_loss);
  const double tau = (8 / (3 * pi)) / (omega2500 * (2 * pp.V - dCT));
  // final value and the response
  RotorState fin = st;
  settle(rotor, fin, in);
  const double l_end = fin.lambda(0);
  const double dt = tau / 200;
  double t = 0, t63 = -1, prev = 0;
  while (t < 3 * tau) {
    step_rotor(rotor, st, in, dt);
    t += dt;
    const double frac = (st.lambda(0) - l_start) / (l_end - l_start);
    if (t63 < 0 && frac >= 1 - std::exp(-1.0)) t63 = t - dt * (frac - (1 - std::exp(-1.0))) / (frac - prev);
    prev = frac;
  }
  std::printf("collective step 45 -> 45.2 deg at 133 m/s: l0 %.6f -> %.6f; 63 %% rise time %.4f ms, "
              "model tau = M11 / (Omega (2 V - dC_T/dl0)) = %.4f ms (V = %.4f, dC_T/dl0 = %.4f; "
              "without blade feedback %.4f ms)\n",
              l_start, l_end, t63 * 1e3, tau * 1e3, pp.V, dCT, (8 / (3 * pi)) / (omega2500 * 2 * pp.V) * 1e3);
  CHECK(l_end > l_start);
  CHECK(t63 == Approx(tau).epsilon(0.02));
}

TEST_CASE("Hub motion: pitch-rate damping, P-factor, sense mirror and 4-blade isotropy", "[unit]") {
  const double coll = 40 * deg;
  struct Run {
    Eigen::Vector3d F, M;
  };
  auto run = [&](RotationSense sense, const Eigen::Vector3d& w, double pitch) {
    const Rotor rotor = seed_rotor(sense);
    RotorInputs in = axial(V133, coll);
    in.hub_angular_velocity_H = w;
    in.R_GH = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
    RotorState st;
    st.azimuth = 0.3;
    const MeanLoads m = settle(rotor, st, in, 30);
    return Run{m.force_H, m.moment_H};
  };
  const double q = 0.5;  // rad/s
  const auto ccw = RotationSense::counterclockwise, cw = RotationSense::clockwise;
  const Run base = run(ccw, Eigen::Vector3d::Zero(), 0.0);
  const Run pq = run(ccw, {0, q, 0}, 0.0), pr = run(ccw, {0, 0, q}, 0.0);
  const Run cq = run(cw, {0, q, 0}, 0.0);
  const double Mq = (pq.M(1) - base.M(1)) / q, Nq = (pq.M(2) - base.M(2)) / q;
  const double Mr = (pr.M(1) - base.M(1)) / q, Nr = (pr.M(2) - base.M(2)) / q;
  std::printf("pitch rate %.2f rad/s (ccw): dM_y/dq = %.3f N m s (damping: < 0), dM_z/dq = %.3e; "
              "yaw rate: dM_z/dr = %.3f, dM_y/dr = %.3e; clockwise dM_y/dq = %.3f\n",
              q, Mq, Nq, Nr, Mr, (cq.M(1) - base.M(1)) / q);
  CHECK(Mq < 0);
  CHECK(Nr == Approx(Mq).epsilon(1e-4));                 // isotropy
  CHECK(std::abs(Nq) < 1e-3 * std::abs(Mq));             // no cross term in axial flow
  CHECK(std::abs(Mr) < 1e-3 * std::abs(Mq));
  CHECK((cq.M(1) - base.M(1)) / q == Approx(Mq).epsilon(1e-6));  // mirror: same damping
  // P-factor: shaft pitched nose up by 2 deg in the freestream (crossflow along +z_H)
  const double a = 2 * deg;
  const Run pa = run(ccw, Eigen::Vector3d::Zero(), a), ca = run(cw, Eigen::Vector3d::Zero(), a);
  const Run ya = run(ccw, Eigen::Vector3d::Zero(), 0.0);
  std::printf("2 deg nose up: ccw M_z = %.3f N m, cw M_z = %.3f N m (P-factor, opposite signs), "
              "F_z = %.3f N (ccw), %.3f N (cw), M_y = %.3f N m (ccw)\n",
              pa.M(2), ca.M(2), pa.F(2), ca.F(2), pa.M(1));
  // quasi-steady sign: for clockwise (s = +1) the -y side (advancing into the crossflow) carries
  // more thrust, M_z < 0; counterclockwise M_z > 0
  CHECK(pa.M(2) > 0);
  CHECK(ca.M(2) < 0);
  CHECK(ca.M(2) == Approx(-pa.M(2)).epsilon(1e-6));
  CHECK(pa.F(2) > 0);                                  // normal force along the crossflow
  CHECK(ca.F(2) == Approx(pa.F(2)).epsilon(1e-6));
  CHECK(std::abs(ya.M(2)) < 1e-6 * std::abs(pa.M(2)) + 1e-9);
}

TEST_CASE("Windmilling trim at 133 m/s and 2500 rpm (seed propeller)", "[validation]") {
  const Rotor rotor = seed_rotor();
  const TrimResult bem = trim_collective_bem(rotor, V133, omega2500, rho, {}, BemOptions{});
  RotorState st;
  RotorInputs in = axial(V133, bem.collective);
  TrimOptions o;
  const TrimResult pp = trim_collective(rotor, st, in, {}, {}, o);
  RotorInputs at38 = axial(V133, 38.2 * deg);
  RotorState s38;
  const MeanLoads m38 = settle(rotor, s38, at38);
  const BemResult b38 = solve_bem(rotor, V133, omega2500, rho, 38.2 * deg);
  std::printf("windmilling collective: BEM (Prandtl tip+hub) %.3f deg (Q = %.4f N m, T = %.2f N), "
              "Pitt-Peters %.3f deg (Q = %.4f N m, T = %.2f N, %d evaluations); seed (DUST) 38.2 deg\n"
              "at 38.2 deg: Pitt-Peters T = %.2f N, Q = %.3f N m; BEM T = %.2f N, Q = %.3f N m\n",
              bem.collective / deg, bem.torque, bem.thrust, pp.collective / deg, pp.torque, pp.thrust,
              pp.iterations, m38.thrust, m38.torque, b38.thrust, b38.torque);
  CHECK(std::abs(bem.torque) <= o.torque_tolerance);
  CHECK(std::abs(pp.torque) <= o.torque_tolerance);
  // the two inflow models agree on the trim collective
  CHECK(std::abs(pp.collective - bem.collective) < 1.0 * deg);
  // the trimmed state is settled: one more revolution keeps the mean torque within tolerance
  const MeanLoads again = march_revolutions(rotor, st, axial(V133, pp.collective), 1, o.steps_per_revolution);
  CHECK(std::abs(again.torque) <= 2 * o.torque_tolerance);
  // an unreachable thrust is a clear error
  // (searched over 30...60 deg, where the BEM stays in its momentum region at 133 m/s)
  TrimOptions narrow;
  narrow.collective_min = 30 * deg;
  narrow.collective_max = 60 * deg;
  CHECK_THROWS_WITH(trim_collective_bem(rotor, V133, omega2500, rho, {TrimTarget::Kind::thrust, 1e6}, {}, narrow),
                    Catch::Contains("no collective in [30, 60] deg reaches the target thrust"));
  CHECK_THROWS_AS(trim_collective_bem(rotor, V133, omega2500, rho, {TrimTarget::Kind::thrust, 1e6}, {}, narrow),
                  TrimUnreachableError);
  // means that cannot settle in two revolutions (from a state at rest) are the model's failure,
  // not an unreachable target, even when the walk finds no bracket before them
  TrimOptions hasty = o;
  hasty.max_revolutions = 2;
  hasty.settle_fraction = 1e-9;
  RotorState rest;
  CHECK_THROWS_AS(trim_collective(rotor, rest, axial(V133, pp.collective), {}, {}, hasty), UnsettledError);
}

TEST_CASE("the trims' collective search: a root bracketed from the start, and a search cut short says why",
          "[unit]") {
  using detail::TrimEval;
  TrimOptions o;  // -0.35 .. 1.4 rad in steps of scan_step
  const double tol = 1e-10;
  // f = x - 0.9 from 0.2: bracketed upwards, refined to the tolerance
  const TrimResult r = detail::find_collective([](double x) { return TrimEval{x - 0.9, 0, 0, 0}; }, 0.2, tol, o, "f 0");
  std::printf("find_collective: root %.12f rad (exact 0.9) after %d evaluations\n", r.collective, r.iterations);
  CHECK(std::abs(r.collective - 0.9) <= tol);
  // the root lies above 0.5 rad, where the model fails; the walk downwards finds no sign change
  auto failing_above = [](auto error) {
    return [error](double x) {
      if (x > 0.5) throw decltype(error)("no model above 0.5 rad");
      return TrimEval{x - 0.9, 0, 0, 0};
    };
  };
  // where the model has no solution (steady BEM outside its momentum region) the target is out of reach
  CHECK_THROWS_AS(detail::find_collective(failing_above(BemRegionError("")), 0.2, tol, o, "f 0"), TrimUnreachableError);
  // where it did not settle, or failed otherwise, the search says that, not "out of reach"
  CHECK_THROWS_AS(detail::find_collective(failing_above(UnsettledError("")), 0.2, tol, o, "f 0"), UnsettledError);
  try {
    detail::find_collective(failing_above(ConvergenceError("")), 0.2, tol, o, "f 0");
    FAIL("no exception");
  } catch (const TrimUnreachableError&) {
    FAIL("a failed blade-element iteration taken for an unreachable target");
  } catch (const ConvergenceError& e) {
    CHECK(std::string(e.what()).find("no collective in [") != std::string::npos);
  }
  // no bracket and no failure: out of reach, with the range of the residual
  CHECK_THROWS_WITH(detail::find_collective([](double x) { return TrimEval{x + 1.0, 0, 0, 0}; }, 0.2, tol, o, "f 0"),
                    Catch::Contains("the residual ranges from 0.65 to 2.4"));
  CHECK_THROWS_AS(detail::find_collective([](double x) { return TrimEval{x + 1.0, 0, 0, 0}; }, 0.2, tol, o, "f 0"),
                  TrimUnreachableError);
}
