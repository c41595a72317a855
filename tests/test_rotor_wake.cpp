// Lifting-line rotor with a free vortex-particle wake: against steady blade-element momentum
// theory in axial flow (the seed propeller, thrusting and windmilling), the rotation-sense mirror,
// the step with its wake convected beforehand, and its errors.
#include "swirl/aero/fmm.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "seed_propeller.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

using namespace swirl::aero;

namespace {
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;
constexpr double rho = 1.225;
const double omega2500 = 2500.0 * 2 * pi / 60;

// The seed propeller (seed_propeller.hpp).
std::shared_ptr<const Rotor> seed_propeller(RotationSense sense, int radial) {
  static auto polar = std::make_shared<const Polar>(Polar::read_csv(shipped_naca0012_polar_path()));
  return std::make_shared<const Rotor>(seed_propeller_spec(sense, radial), polar);
}

RotorWakeOptions axial_options(double V, double steps_per_rev) {
  RotorWakeOptions o;
  o.freestream_G = Vec3(V, 0.0, 0.0);
  o.density = rho;
  o.dt = 2 * pi / (omega2500 * steps_per_rev);
  o.nominal_omega = omega2500;
  return o;
}
}  // namespace

TEST_CASE("A9: lifting lines and particle wake against steady BEM and against blade elements with Pitt-Peters "
          "inflow, seed propeller at 133 m/s, thrusting (750 N) and windmilling",
          "[validation]") {
  // Reference: steady BEM with Prandtl tip and hub loss and swirl (rotor.hpp), the same polar and
  // the same radial elements; its trim gives the collectives. The wake model is converged here:
  // 10 deg steps and 16 strips (5 deg or 24 strips change the thrust by < 0.3 %).
  const auto rotor = seed_propeller(RotationSense::counterclockwise, 16);
  const double V = 133.0;
  const LiftingLineRotor model(rotor, axial_options(V, 36), std::make_shared<FmmEvaluator>());
  TrimTarget thrusting;
  thrusting.kind = TrimTarget::Kind::thrust;
  thrusting.thrust = 750.0;
  const TrimResult tr_t = trim_collective_bem(*rotor, V, omega2500, rho, thrusting);
  const TrimResult tr_w = trim_collective_bem(*rotor, V, omega2500, rho, TrimTarget{});
  RotorPose pose;
  pose.omega = omega2500;
  pose.collective = tr_t.collective;
  const RotorWakeRun thrust_run = march_rotor_wake(model, pose, 5, 1);
  pose.collective = tr_w.collective;
  const RotorWakeRun wind_run = march_rotor_wake(model, pose, 5, 1);
  const double Qref = tr_t.torque;  // the torque scale of the windmilling check
  std::printf("axial flow 133 m/s, 2500 rpm (lifting lines, particle wake: %zu particles at the end; core %.3f m)\n",
              thrust_run.state.particles.size(), model.core_radius());
  std::printf("  thrusting, collective %.3f deg: T %.2f N (BEM %.2f, %+.2f %%), Q %.2f N m (BEM %.2f, %+.2f %%)\n",
              tr_t.collective / deg, thrust_run.mean.thrust, tr_t.thrust,
              100 * (thrust_run.mean.thrust / tr_t.thrust - 1), thrust_run.mean.torque, tr_t.torque,
              100 * (thrust_run.mean.torque / tr_t.torque - 1));
  std::printf("  windmilling, collective %.3f deg: T %.2f N (BEM %.2f, %+.2f %%), Q %.3f N m (BEM %.3f; %.2f %% of the "
              "thrusting torque)\n",
              tr_w.collective / deg, wind_run.mean.thrust, tr_w.thrust, 100 * (wind_run.mean.thrust / tr_w.thrust - 1),
              wind_run.mean.torque, tr_w.torque, 100 * std::fabs(wind_run.mean.torque - tr_w.torque) / Qref);
  // A9 (VALIDATION.md): the hybrid mode's rotor, blade elements with Pitt-Peters inflow (Prandtl
  // losses and swirl, the default), settled at the same collectives: thrust within 5 %, torque
  // within 10 % (at windmilling, where the torque crosses zero, 10 % of the thrusting torque)
  auto pitt_peters = [&](double collective) {
    RotorState st;
    return march_revolutions(*rotor, st, axial_inputs(V, omega2500, rho, collective), 30, 72);
  };
  const MeanLoads pp_t = pitt_peters(tr_t.collective), pp_w = pitt_peters(tr_w.collective);
  std::printf("  A9, blade elements with Pitt-Peters inflow at the same collectives: thrusting T %.2f N (lifting lines "
              "%+.2f %% from it), Q %.2f N m (%+.2f %%); windmilling T %.2f N (%+.2f %%), Q %.3f N m (difference %.2f %% "
              "of the thrusting torque)\n",
              pp_t.thrust, 100 * (thrust_run.mean.thrust / pp_t.thrust - 1), pp_t.torque,
              100 * (thrust_run.mean.torque / pp_t.torque - 1), pp_w.thrust, 100 * (wind_run.mean.thrust / pp_w.thrust - 1),
              pp_w.torque, 100 * std::fabs(wind_run.mean.torque - pp_w.torque) / Qref);
  CHECK(std::fabs(thrust_run.mean.thrust / pp_t.thrust - 1) < 0.05);
  CHECK(std::fabs(thrust_run.mean.torque / pp_t.torque - 1) < 0.10);
  CHECK(std::fabs(wind_run.mean.thrust / pp_w.thrust - 1) < 0.05);
  CHECK(std::fabs(wind_run.mean.torque - pp_w.torque) < 0.10 * Qref);
  CHECK(std::fabs(thrust_run.mean.thrust / tr_t.thrust - 1) < 0.05);
  CHECK(std::fabs(thrust_run.mean.torque / tr_t.torque - 1) < 0.10);
  CHECK(std::fabs(wind_run.mean.thrust / tr_w.thrust - 1) < 0.05);
  CHECK(std::fabs(wind_run.mean.torque - tr_w.torque) < 0.05 * Qref);
}

TEST_CASE("lifting-line rotor: the clockwise rotor is the mirror image of the counterclockwise one", "[unit]") {
  // Mirror in the plane y = 0 of the hub frame: a counterclockwise rotor with blade 0 at theta_0
  // maps to a clockwise one with blade 0 at pi - theta_0. Thrust and torque are equal, the hub's
  // side force F_y changes sign, F_z does not. Direct summation, so both runs are exact mirrors.
  const auto ccw = seed_propeller(RotationSense::counterclockwise, 8);
  const auto cw = seed_propeller(RotationSense::clockwise, 8);
  RotorWakeOptions o = axial_options(60.0, 24);
  o.freestream_G = Vec3(60.0, 0.0, 4.0);  // some inflow angle, so the in-plane loads are not zero
  const LiftingLineRotor a(ccw, o), b(cw, o);
  RotorPose pose;
  pose.omega = omega2500;
  pose.collective = 25 * deg;
  RotorWakeState sa = a.start(pose, 0.3), sb = b.start(pose, pi - 0.3);
  for (int n = 0; n < 30; ++n) {
    a.advance(sa, pose);
    b.advance(sb, pose);
  }
  const RotorLoads &la = sa.loads, &lb = sb.loads;
  std::printf("mirror: T %.12g / %.12g N, Q %.12g / %.12g N m, F_y %.6g / %.6g N, F_z %.6g / %.6g N\n", la.thrust,
              lb.thrust, la.torque, lb.torque, la.force_H.y(), lb.force_H.y(), la.force_H.z(), lb.force_H.z());
  const double tol = 1e-12 * std::fabs(la.thrust);
  CHECK(std::fabs(la.thrust - lb.thrust) < tol);
  CHECK(std::fabs(la.torque - lb.torque) < 1e-12 * std::fabs(la.torque));
  CHECK(std::fabs(la.force_H.y() + lb.force_H.y()) < tol);
  CHECK(std::fabs(la.force_H.z() - lb.force_H.z()) < tol);
  CHECK(std::fabs(la.force_H.z()) > 1e-3 * la.thrust);  // the in-plane load is there to compare
  CHECK(sa.particles.size() == sb.particles.size());
}

TEST_CASE("lifting-line rotor: bad options are errors, a non-finite inflow stops with what and when", "[unit]") {
  const auto rotor = seed_propeller(RotationSense::counterclockwise, 8);
  RotorWakeOptions o = axial_options(60.0, 24);
  RotorWakeOptions bad = o;
  bad.dt = 0.0;
  CHECK_THROWS_AS(LiftingLineRotor(rotor, bad), std::invalid_argument);
  bad = o;
  bad.nominal_omega = 0.0;  // no core radius and nothing to derive it from
  CHECK_THROWS_AS(LiftingLineRotor(rotor, bad), std::invalid_argument);
  const LiftingLineRotor model(rotor, o);
  RotorPose pose;
  pose.omega = omega2500;
  pose.collective = 25 * deg;
  RotorWakeState s = model.start(pose);
  model.advance(s, pose);
  RotorPose broken = pose;
  broken.hub_velocity_G = Vec3(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  try {
    model.advance(s, broken);
    FAIL("no error");
  } catch (const NonFiniteError& e) {
    std::printf("non-finite: %s\n", e.what());
    CHECK(std::string(e.what()).find("step 2") != std::string::npos);
  }
  pose.omega = 0.0;
  CHECK_THROWS_AS(model.start(pose), std::invalid_argument);
}

// A hover rotor with a core half the default's at 10 deg (the A8 rotor at 5 deg steps, whose default
// core halves too) is a particle method beyond its stability: the starting vortex's particles
// grow by stretching without bound. The run stops on the first particle stretched past the limit,
// before the circulation's Newton iteration fails on the blown-up flow (which is where it stopped
// before there was a limit).
TEST_CASE("lifting-line rotor: a particle blow-up stops the run at once naming the particle and the step",
          "[regression]") {
  static auto polar = std::make_shared<const Polar>(Polar::read_csv(shipped_naca0012_polar_path()));
  const auto rotor = std::make_shared<const Rotor>(a8_hover_rotor_spec(16), polar);
  const double omega = 1250.0 * 2 * pi / 60;
  RotorWakeOptions o;
  o.density = rho;
  o.dt = 5.0 * deg / omega;
  o.nominal_omega = omega;
  RotorPose pose;  // shaft along -z: thrust along +z
  pose.R_GH << 0, 1, 0, 0, 0, -1, -1, 0, 0;
  pose.omega = omega;
  pose.collective = 8.0 * deg;
  auto march = [&](double limit, long& step, double& stretch) -> std::string {
    RotorWakeOptions ol = o;
    ol.max_stretch = limit;
    const LiftingLineRotor model(rotor, ol, std::make_shared<FmmEvaluator>());
    RotorWakeState s = model.start(pose);
    stretch = 1.0;
    try {
      for (int n = 0; n < 8 * 72; ++n) {
        step = s.step + 1;
        model.advance(s, pose);
        stretch = max_stretch(s.particles);
      }
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  long blown = 0, failed = 0;
  double before = 0.0, unlimited = 0.0;
  const std::string e = march(kDefaultMaxStretch, blown, before);
  std::printf("limit %g: stopped at step %ld (largest stretch of the step before %.3g): %s\n", kDefaultMaxStretch,
              blown, before, e.c_str());
  const std::string f = march(0.0, failed, unlimited);
  std::printf("no limit: stopped at step %ld (largest stretch of the step before %.3g): %s\n", failed, unlimited,
              f.c_str());
  CHECK(e.find("particle blow-up at step " + std::to_string(blown)) != std::string::npos);
  CHECK(e.find("times the") != std::string::npos);
  // without the limit the same run ends later and less clearly: the lifting line's Newton fails
  REQUIRE(!f.empty());
  CHECK(f.find("blow-up") == std::string::npos);
  CHECK(f.find("did not converge") != std::string::npos);
  CHECK(failed > blown);
  CHECK(unlimited > kDefaultMaxStretch);
}

TEST_CASE("lifting-line rotor: a step with its wake convected beforehand equals the plain step bit for bit",
          "[unit]") {
  // What a coupled step does (coupled_run.cpp): the wake's convection depends on the state at t_n
  // alone, so it is computed once and reused by every sub-iteration, each of which moves the
  // blades to another pose. Each such step must equal the plain advance to the same pose exactly.
  // An external line vortex beside the disc (as a wing would be) takes part in the convection.
  const auto rotor = seed_propeller(RotationSense::counterclockwise, 8);
  RotorWakeOptions o = axial_options(60.0, 24);
  o.panel_rows = 2;
  o.particle_capacity = 20000;
  const LiftingLineRotor model(rotor, o);
  auto wing = std::make_shared<VortexField>(nullptr, 0.1, false);
  wing->add_segment(Vec3(0.5, -2.0, -1.0), Vec3(0.5, 2.0, -1.0), 8.0);
  RotorPose pose;
  pose.omega = omega2500;
  pose.collective = 25 * deg;
  pose.hub_velocity_G = Vec3(0.0, 0.0, 1.5);
  pose.pylon_angular_velocity_G = Vec3(0.0, 0.4, 0.0);
  RotorWakeState s = model.start(pose, 0.2, 0.0, wing);
  auto pose_at = [&](int n, double nudge) {
    RotorPose p = pose;
    p.hub_G = Vec3(0.0, 0.0, 1.5 * o.dt * n + nudge);
    p.R_GH = Eigen::AngleAxisd(0.4 * o.dt * n + nudge, Vec3::UnitY()).toRotationMatrix();
    return p;
  };
  auto same = [](const RotorWakeState& a, const RotorWakeState& b) {
    bool eq = a.gamma == b.gamma && a.loads.thrust == b.loads.thrust && a.loads.torque == b.loads.torque &&
              a.particles.size() == b.particles.size() && a.wakes.size() == b.wakes.size();
    for (std::size_t i = 0; eq && i < a.particles.size(); ++i)
      eq = a.particles.x[i] == b.particles.x[i] && a.particles.y[i] == b.particles.y[i] &&
           a.particles.z[i] == b.particles.z[i] && a.particles.ax[i] == b.particles.ax[i] &&
           a.particles.ay[i] == b.particles.ay[i] && a.particles.az[i] == b.particles.az[i] &&
           a.particles.sigma[i] == b.particles.sigma[i] && a.particles.dax[i] == b.particles.dax[i] &&
           a.particles.day[i] == b.particles.day[i] && a.particles.daz[i] == b.particles.daz[i] &&
           a.particles.alpha0[i] == b.particles.alpha0[i];
    for (std::size_t k = 0; eq && k < a.wakes.size(); ++k)
      eq = a.wakes[k].nodes == b.wakes[k].nodes && a.wakes[k].gamma == b.wakes[k].gamma &&
           a.wakes[k].u_prev == b.wakes[k].u_prev;
    return eq;
  };
  int compared = 0;
  for (int n = 1; n <= 12; ++n) {
    const ConvectedRotorWake cw = model.convect_wake(s);
    for (double nudge : {1e-4, -2e-4, 0.0}) {  // the sub-iterations' poses, the last one kept
      RotorWakeState plain = s, reused = s;
      model.advance(plain, pose_at(n, nudge));
      model.advance(reused, pose_at(n, nudge), cw);
      CHECK(same(plain, reused));
      ++compared;
      if (nudge == 0.0) s = std::move(reused);
    }
  }
  std::printf("convected beforehand: %d steps compared, %zu particles at the end, T %.6g N\n", compared,
              s.particles.size(), s.loads.thrust);
  CHECK(s.particles.size() > 0);  // the particles were convected too
  // another step's wake is refused
  const ConvectedRotorWake old = model.convect_wake(s);
  model.advance(s, pose_at(13, 0.0), old);
  CHECK_THROWS_AS(model.advance(s, pose_at(14, 0.0), old), std::logic_error);
}
