#include "swirl/coupling/derivatives_command.hpp"
#include "fully_coupled.hpp"  // the isolated lifting lines' trim

#include "swirl/aero/rotor.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/propeller_derivatives.hpp"
#include "swirl/coupling/ranges.hpp"
#include "swirl/coupling/trim_command.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <array>
#include <exception>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>

namespace swirl::coupling {
namespace {

constexpr double kPi = std::numbers::pi;

// The quasi-steady derivatives of the same propeller (coupling/propeller_derivatives.cpp).
flutter::PropellerDerivatives quasi_steady(const aero::Rotor& r, double collective, double rho, double U, double omega) {
  flutter::PropellerGeometry g;
  g.blades = r.blades();
  g.radius = r.radius();
  g.hub_radius = r.hub_radius();
  for (std::size_t i = 0; i < r.r().size(); ++i) {
    g.r_over_R.push_back(r.r()[i] / r.radius());
    g.chord.push_back(r.chord()[i]);
    g.pitch_rad.push_back(r.pitch(i, collective));
  }
  g.rotation_sign = r.sense();
  return flutter::propeller_derivatives(g, rho, U, omega);
}

// Least squares of the loads f = f0 + a sin(w t) + b cos(w t) over the measured steps; motion m
// of amplitude A gives the stiffness a / A and the damping b / (A w) of every load.
struct HarmonicFit {
  double w = 0.0;
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 4> B = Eigen::Matrix<double, 3, 4>::Zero();
  void add(double t, const aero::RotorLoads& L, double k) {
    const Eigen::Vector3d phi(1.0, std::sin(w * t), std::cos(w * t));
    const Eigen::Vector4d f(L.force_G.y(), L.force_G.z(), L.moment_G.y(), L.moment_G.z());
    if (!f.allFinite()) throw RunError(fmt::format("derivatives: non-finite rotor loads at k = {}", k));
    N += phi * phi.transpose();
    B += phi * f.transpose();
  }
  void store(int m, double A, flutter::PropellerDerivatives& d) const {
    const Eigen::Matrix<double, 3, 4> sol = N.ldlt().solve(B);
    for (int l = 0; l < 4; ++l) {
      d.K(l, m) = sol(1, l) / A;
      d.C(l, m) = sol(2, l) / (A * w);
    }
  }
};

}  // namespace

flutter::PropellerDerivatives identify_derivatives(const aero::Rotor& rotor, const aero::RotorState& settled,
                                                   double collective, double rho, double U, double omega, double k) {
  aero::RotorOptions ro;
  ro.sampling = aero::BladeSampling::revolution_average;
  ro.azimuths = 36;
  const double w = k * U / rotor.radius(), T = 2 * kPi / w;
  const int per_period = std::max(200, static_cast<int>(std::ceil(T / 5e-4)));
  const double dt = T / per_period;
  flutter::PropellerDerivatives d;
  d.K.setZero();
  d.C.setZero();
  // the four motions are independent runs from the settled state: one thread each (each has its
  // own copy of the state, so the result does not depend on the thread count)
  std::array<HarmonicFit, 4> fits;
  std::array<std::exception_ptr, 4> failed;
#pragma omp parallel for schedule(dynamic, 1)
  for (int m = 0; m < 4; ++m) try {
    const double A = m < 2 ? 1e-3 : 0.5 * kPi / 180.0;
    aero::RotorState st = settled;
    HarmonicFit& fit = fits[static_cast<std::size_t>(m)];
    fit.w = w;
    for (int n = 0; n < 8 * per_period; ++n) {
      const double t = (n + 0.5) * dt;  // the inputs are held over the step: its mid-point
      const double x = A * std::sin(w * t), xd = A * w * std::cos(w * t);
      aero::RotorInputs in;
      in.freestream_G = Eigen::Vector3d(U, 0, 0);
      in.omega = omega;
      in.density = rho;
      in.collective = collective;
      if (m == 0) in.hub_velocity_H = Eigen::Vector3d(0, xd, 0);
      if (m == 1) in.hub_velocity_H = Eigen::Vector3d(0, 0, xd);
      if (m == 2) {
        in.R_GH = Eigen::AngleAxisd(x, Eigen::Vector3d::UnitY()).toRotationMatrix();
        in.hub_angular_velocity_H = Eigen::Vector3d(0, xd, 0);
      }
      if (m == 3) {
        in.R_GH = Eigen::AngleAxisd(x, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        in.hub_angular_velocity_H = Eigen::Vector3d(0, 0, xd);
      }
      in.hub_velocity_H = in.R_GH.transpose() * in.hub_velocity_H;
      const aero::RotorLoads L = aero::step_rotor(rotor, st, in, dt, ro);
      if (n < 4 * per_period) continue;
      fit.add((n + 1) * dt, L, k);  // the loads are at the end of the step
    }
  } catch (...) {
    failed[static_cast<std::size_t>(m)] = std::current_exception();
  }
  for (int m = 0; m < 4; ++m) {
    if (failed[static_cast<std::size_t>(m)]) std::rethrow_exception(failed[static_cast<std::size_t>(m)]);
    fits[static_cast<std::size_t>(m)].store(m, m < 2 ? 1e-3 : 0.5 * kPi / 180.0, d);
  }
  return d;
}

flutter::PropellerDerivatives identify_derivatives_lines(const aero::LiftingLineRotor& model,
                                                         const aero::RotorWakeState& settled,
                                                         const aero::RotorPose& pose0, double U, double k, int settle,
                                                         int measure) {
  const double w = k * U / model.rotor().radius(), T = 2 * kPi / w, dt = model.options().dt;
  const long per_period = std::lround(T / dt);
  if (per_period < 8)
    throw InputError(fmt::format("--k {}: a period of {:.4g} s is under 8 of the case's time steps ({} s)", k, T, dt));
  flutter::PropellerDerivatives d;
  d.K.setZero();
  d.C.setZero();
  for (int m = 0; m < 4; ++m) {
    const double A = m < 2 ? 1e-2 : kPi / 180.0;
    aero::RotorWakeState st = settled;
    HarmonicFit fit{w};
    for (long n = 0; n < (settle + measure) * per_period; ++n) {
      const double t = (n + 1) * dt;  // the pose at the end of the step, where the loads are
      const double x = A * std::sin(w * t), xd = A * w * std::cos(w * t);
      aero::RotorPose p = pose0;
      if (m == 0) {
        p.hub_G += Eigen::Vector3d(0, x, 0);
        p.hub_velocity_G = Eigen::Vector3d(0, xd, 0);
      }
      if (m == 1) {
        p.hub_G += Eigen::Vector3d(0, 0, x);
        p.hub_velocity_G = Eigen::Vector3d(0, 0, xd);
      }
      if (m == 2) {
        p.R_GH = Eigen::AngleAxisd(x, Eigen::Vector3d::UnitY()).toRotationMatrix() * pose0.R_GH;
        p.pylon_angular_velocity_G = Eigen::Vector3d(0, xd, 0);
      }
      if (m == 3) {
        p.R_GH = Eigen::AngleAxisd(x, Eigen::Vector3d::UnitZ()).toRotationMatrix() * pose0.R_GH;
        p.pylon_angular_velocity_G = Eigen::Vector3d(0, 0, xd);
      }
      model.advance(st, p);
      if (n < settle * per_period) continue;
      fit.add(t, st.loads, k);
    }
    fit.store(m, A, d);
  }
  return d;
}

int run_derivatives(const caseio::Case& c, const std::string& k_range, const std::string& command_line, bool quiet) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (c.count("propellers") == 0) c.fail("propellers", "swirl derivatives needs a propeller");
  const double U = c.real("flow.speed"), rho = c.real("flow.density");
  if (!(U > 0)) c.fail("flow.speed", "derivatives need a freestream speed > 0");
  const double omega = c.real("propellers.0.rpm") * 2 * kPi / 60.0;
  if (!(omega > 0)) c.fail("propellers.0.rpm", "derivatives need a spinning rotor (rpm > 0)");
  const std::vector<double> ks = parse_range(k_range, "--k", "reduced frequency w R / U", true);
  if (ks.front() <= 0) throw InputError(fmt::format("--k {}: reduced frequencies must be > 0", k_range));
  const bool lines = c.text("interaction") == "fully_coupled";
  // the forced motions' length grows as 1/k: a bound, so that a tiny k is bad input rather than a
  // run without end (the quasi-steady columns beside are the low-k limit)
  const double radius = c.real("propellers.0.radius");
  auto steps_per_motion = [&](double k) {
    const double T = 2 * kPi / (k * U / radius);
    return lines ? 4.0 * std::round(T / c.real("time.dt")) : 8.0 * std::max(200.0, std::ceil(T / 5e-4));
  };
  constexpr double kMaxStepsPerMotion = 2e5;
  for (double k : ks)
    if (steps_per_motion(k) > kMaxStepsPerMotion)
      throw InputError(fmt::format("--k {}: k = {:g} forces a period of {:.4g} s, {:.3g} steps of the {} per motion "
                                   "(at most {:g}); the quasi-steady columns are the low-k limit",
                                   k_range, k, 2 * kPi / (k * U / radius), steps_per_motion(k),
                                   lines ? "lifting lines" : "blade elements", kMaxStepsPerMotion));

  const aero::Rotor rotor = rotor_from_case(c, 0);
  if (!quiet) fmt::print(stderr, "derivatives: trimming the blade elements at {} m/s...\n", U);
  aero::RotorState settled;
  const double collective = trimmed_collective_axial(c, 0, rotor, settled, c.real("flow.speed"));
  const flutter::PropellerDerivatives qs = quasi_steady(rotor, collective, rho, U, omega);
  // the blade-element-momentum set is a comparison: where the local momentum has no solution (an
  // element beyond the momentum region at this collective) its columns are nan, with a warning
  flutter::PropellerDerivatives qb;
  try {
    qb = flutter::propeller_derivatives_bem(rotor, collective, rho, U, omega, bem_options(rotor));
  } catch (const std::runtime_error& e) {
    qb.K.setConstant(std::numeric_limits<double>::quiet_NaN());
    qb.C.setConstant(std::numeric_limits<double>::quiet_NaN());
    fmt::print(stderr, "swirl: warning: no blade-element-momentum derivatives (bem_* columns are nan): {}\n", e.what());
  }
  // the hub's rotations about +y and +z of the global frame: theta_y is the README's pitch (nose
  // up), theta_z turns the nose toward -y, the opposite of the README's yaw (until session 35 the
  // column said "pitch" and "yaw")
  const char* motion[4] = {"y_hub", "z_hub", "theta_y", "theta_z"};
  const char* load[4] = {"F_y", "F_z", "M_y", "M_z"};
  const char* units_k[4][4] = {{"N/m", "N/m", "N/rad", "N/rad"}, {"N/m", "N/m", "N/rad", "N/rad"},
                               {"N m/m", "N m/m", "N m/rad", "N m/rad"}, {"N m/m", "N m/m", "N m/rad", "N m/rad"}};
  const char* units_c[4][4] = {{"N s/m", "N s/m", "N s/rad", "N s/rad"}, {"N s/m", "N s/m", "N s/rad", "N s/rad"},
                               {"N m s/m", "N m s/m", "N m s/rad", "N m s/rad"},
                               {"N m s/m", "N m s/m", "N m s/rad", "N m s/rad"}};
  // the units of a row's stiffness and damping columns (all three sets) are in its last columns
  std::string csv = "reduced_frequency,frequency_hz,motion,load,stiffness,damping,stiffness_unit,"
                    "quasi_steady_stiffness,quasi_steady_damping,bem_stiffness,bem_damping,damping_unit\n";
  nlohmann::json j = nlohmann::json::array();
  // interaction: fully_coupled: the lifting-line rotor with its particle wake (an isolated
  // propeller: hub at the origin, shaft along +x). With a trim condition it is trimmed in its own
  // wake (`swirl trim`'s rules, from the blade elements' collective) and identified from the
  // trim's last state, the wake developed over at least four revolutions; with trim: none it
  // settles over four revolutions at the case's collective. The quasi-steady and BEM comparison
  // sets stay at the blade elements' collective.
  std::optional<aero::LiftingLineRotor> ll;
  aero::RotorWakeState ll_settled;
  aero::RotorPose pose0;
  std::optional<LinesTrim> ll_trim;
  if (lines) {
    aero::RotorWakeOptions o = rotor_wake_options(c, 0, Eigen::Vector3d(U, 0, 0));
    o.box_length = c.real("wake.box_length");  // as swirl run and swirl trim
    // every reduced frequency's period spans 8 steps or more (bad input, before the trim's cost)
    for (double k : ks) {
      const double T = 2 * kPi / (k * U / rotor.radius());
      if (std::lround(T / o.dt) < 8)
        throw InputError(fmt::format("--k {}: a period of {:.4g} s is under 8 of the case's time steps ({} s)", k, T, o.dt));
    }
    ll.emplace(std::make_shared<const aero::Rotor>(rotor), o, induced_evaluator(c));
    pose0.omega = omega;
    pose0.collective = collective;
    if (c.text("trim.condition") != "none") {
      ll_trim = trim_isolated_lines(c, *ll, pose0, quiet, &ll_settled);
      pose0.collective = ll_trim->collective.front();
    } else {
      try {
        ll_settled = aero::march_rotor_wake(*ll, pose0, 4).state;
      } catch (const std::runtime_error& e) {
        throw RunError(fmt::format("derivatives: the lifting-line rotor failed while its wake developed: {}", e.what()));
      }
    }
  }
  for (std::size_t ik = 0; ik < ks.size(); ++ik) {
    const double k = ks[ik];
    const double w = k * U / rotor.radius();
    if (!quiet)
      fmt::print(stderr, "derivatives: k = {:g} ({} of {}): four forced motions of {:.0f} steps each\n", k, ik + 1,
                 ks.size(), steps_per_motion(k));
    flutter::PropellerDerivatives id;
    try {
      id = lines ? identify_derivatives_lines(*ll, ll_settled, pose0, U, k)
                 : identify_derivatives(rotor, settled, collective, rho, U, omega, k);
    } catch (const aero::NonFiniteError& e) {
      throw RunError(fmt::format("derivatives at k = {}: {}", k, e.what()));
    } catch (const aero::ConvergenceError& e) {
      throw RunError(fmt::format("derivatives at k = {}: {}", k, e.what()));
    } catch (const aero::CapacityError& e) {
      throw RunError(fmt::format("derivatives at k = {}: {}", k, e.what()));
    }
    const Eigen::Matrix4d& K = id.K;
    const Eigen::Matrix4d& C = id.C;
    nlohmann::json jk;
    jk["reduced_frequency"] = k;
    for (int l = 0; l < 4; ++l)
      for (int m = 0; m < 4; ++m) {
        csv += fmt::format("{:.6g},{:.6g},{},{},{:.8g},{:.8g},{},{:.8g},{:.8g},{:.8g},{:.8g},{}\n", k, w / (2 * kPi),
                           motion[m], load[l], K(l, m), C(l, m), units_k[l][m], qs.K(l, m), qs.C(l, m), qb.K(l, m),
                           qb.C(l, m), units_c[l][m]);
        jk["stiffness"].push_back(K(l, m));
        jk["damping"].push_back(C(l, m));
      }
    j.push_back(jk);
    fmt::print("k = {:.3f}: dM_y/dtheta_z {:.1f} N m/rad (quasi-steady {:.1f}, BEM {:.1f}), dF_z/dtheta_y {:.1f} N/rad "
               "({:.1f}, {:.1f}), dM_y/dtheta_y' {:.2f} N m s/rad ({:.2f}, {:.2f})\n", k, K(2, 3), qs.K(2, 3), qb.K(2, 3),
               K(1, 2), qs.K(1, 2), qb.K(1, 2), C(2, 2), qs.C(2, 2), qb.C(2, 2));
  }
  const std::filesystem::path dir = c.text("output.dir");
  output::write_file_atomic(dir / "derivatives.csv", csv);
  output::RunInfo info;
  info.command_line = command_line;
  info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (ll_trim)
    info.extra["lifting_line_trim"] = {{"revolutions", ll_trim->revolutions}, {"history", ll_trim->log}};
  info.extra["derivatives"] = {{"collective_deg", (lines ? pose0.collective : collective) * 180 / kPi},
                               {"blade_element_collective_deg", collective * 180 / kPi},
                               {"rotor_model", !lines ? std::string("blade elements with Pitt-Peters inflow (4 periods settling, 4 fitted)")
                                               : fmt::format("lifting lines with a free particle wake ({}; 2 periods settling, "
                                                             "2 fitted; amplitudes 0.01 m, 1 deg)",
                                                             ll_trim ? fmt::format("trimmed in their own wake over {} revolutions",
                                                                                   ll_trim->revolutions)
                                                                     : std::string("4 revolutions settled"))},
                               {"rows_columns", "[F_y, F_z, M_y, M_z] x [y_h, z_h, theta_y, theta_z]"},
                               {"by_k", j}};
  output::write_run_json(dir, c, info);
  return 0;
}

}  // namespace swirl::coupling
