#include "swirl/coupling/propeller_run.hpp"
#include "swirl/coupling/run_check.hpp"
#include "fully_coupled.hpp"  // the isolated lifting lines' trim

#include "swirl/aero/fmm.hpp"
#include "swirl/aero/rotor.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/trim_command.hpp"
#include "swirl/coupling/vtk.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>

namespace swirl::coupling {

namespace aero = swirl::aero;
using aero::Vec3;

std::string propeller_run_missing(const caseio::Case& c) {
  if (c.has("wing")) return "";  // not an isolated propeller
  if (c.count("propellers") != 1)
    return fmt::format("exactly one propeller without a wing (this case has {}; propellers do not see each "
                       "other's wakes yet)", c.count("propellers"));
  return "";
}

IsolatedLines isolated_lines(const caseio::Case& c, const aero::Rotor& rotor, double collective, long steps) {
  IsolatedLines l;
  l.freestream_G = freestream(c, c.real("flow.speed"));
  const std::vector<double>& h = c.reals("propellers.0.hub");  // required without a wing
  l.pose.hub_G = Vec3(h[0], h[1], h[2]);
  l.pose.omega = c.real("propellers.0.rpm") * 2.0 * std::numbers::pi / 60.0;
  l.pose.collective = collective;
  l.options = rotor_wake_options(c, 0, l.freestream_G);
  l.options.box_length = c.real("wake.box_length");
  const std::size_t per_step = static_cast<std::size_t>(rotor.spec().blades) *
                               static_cast<std::size_t>(rotor.spec().radial_elements + 2);
  l.options.particle_capacity = static_cast<std::size_t>(steps + 1) * per_step + 16;
  return l;
}

namespace {

std::string num(double x) { return fmt::format("{:.10g}", x); }

}  // namespace

int run_propeller(const caseio::Case& c, const PropellerRunSettings& st) {
  const auto wall0 = std::chrono::steady_clock::now();
  check_run(c);
  const bool lines = c.text("interaction") == "fully_coupled";
  const double rho = c.real("flow.density"), dt = c.real("time.dt");
  const long steps = step_count(c);
  const auto rotor = std::make_shared<const aero::Rotor>(rotor_from_case(c, 0));
  const double omega = c.real("propellers.0.rpm") * 2.0 * std::numbers::pi / 60.0;
  if (!(omega > 0.0)) c.fail("propellers.0.rpm", "an isolated propeller run needs a spinning rotor (rpm > 0)");
  const long vtk_every = c.integer("output.vtk_every");
  const std::string vtk_note = propeller_vtk_note(vtk_every, lines);
  aero::RotorState bem_state;
  const double be_collective = trimmed_collective(c, 0, *rotor, bem_state);
  // lifting lines with a trim condition: trimmed first in their own wake, from the blade
  // elements' collective and by the rules of `swirl trim` (the particles' capacity for the longer
  // of the trim and the run); the run then starts afresh at the trimmed collective, as a fully
  // coupled run with a wing does
  const bool trim_lines_first = lines && c.text("trim.condition") != "none";
  const long trim_steps = trim_lines_first ? trim_revolutions * trim_steps_per_revolution(omega, dt) : 0;
  IsolatedLines setting = isolated_lines(c, *rotor, be_collective, std::max(steps, trim_steps));
  std::optional<LinesTrim> lines_trim;
  double t_trim = 0.0;
  if (trim_lines_first) {
    const auto tt = std::chrono::steady_clock::now();
    const aero::LiftingLineRotor trimmer(rotor, setting.options, induced_evaluator(c));
    lines_trim = trim_isolated_lines(c, trimmer, setting.pose, st.quiet);
    setting.pose.collective = lines_trim->collective.front();
    t_trim = std::chrono::duration<double>(std::chrono::steady_clock::now() - tt).count();
  }
  const double collective = setting.pose.collective;
  const Vec3 vinf = setting.freestream_G;
  const std::filesystem::path dir = c.text("output.dir");

  std::ostringstream hist;
  hist << "time_s,thrust_N,torque_Nm,power_W,force_x_N,force_y_N,force_z_N,moment_x_Nm,moment_y_Nm,moment_z_Nm,"
          "particles,circulation_iterations\n";
  auto record = [&](double t, const aero::RotorLoads& L, std::size_t particles, int iterations) {
    hist << num(t) << ',' << num(L.thrust) << ',' << num(L.torque) << ',' << num(L.power) << ',' << num(L.force_G.x())
         << ',' << num(L.force_G.y()) << ',' << num(L.force_G.z()) << ',' << num(L.moment_G.x()) << ','
         << num(L.moment_G.y()) << ',' << num(L.moment_G.z()) << ',' << particles << ',' << iterations << '\n';
  };
  // means over the last whole revolution (trapezoidal, the window's start interpolated), from the
  // recorded histories
  std::vector<double> ts, Ts, Qs, Ps;
  auto keep = [&](double t, const aero::RotorLoads& L) {
    ts.push_back(t);
    Ts.push_back(L.thrust);
    Qs.push_back(L.torque);
    Ps.push_back(L.power);
  };
  auto mean_last_rev = [&]() {
    const double T_rev = 2.0 * std::numbers::pi / omega, t_end = ts.back(), t0 = t_end - T_rev;
    if (t0 < -1e-12 * T_rev) return nlohmann::json(nullptr);  // less than a revolution
    double T = 0, Q = 0, P = 0;
    for (std::size_t k = 1; k < ts.size(); ++k) {
      if (ts[k] <= t0) continue;
      double a = ts[k - 1], f = 0.0;  // f: where the window starts inside this step
      if (a < t0) {
        f = (t0 - a) / (ts[k] - a);
        a = t0;
      }
      const double h = ts[k] - a;
      auto part = [&](const std::vector<double>& y) { return 0.5 * h * (y[k - 1] + f * (y[k] - y[k - 1]) + y[k]); };
      T += part(Ts);
      Q += part(Qs);
      P += part(Ps);
    }
    return nlohmann::json{{"thrust_N", T / T_rev}, {"torque_Nm", Q / T_rev}, {"power_W", P / T_rev}, {"over_s", T_rev}};
  };
  auto loads_csv = [&](const aero::RotorLoads& L) {
    std::ostringstream l;
    l << "r_m,dT_dr_N_per_m,dF_dr_N_per_m,alpha_deg\n";
    if (L.blades.empty()) return l.str();
    const auto& b = L.blades.front();
    for (std::size_t j = 0; j < b.dT_dr.size(); ++j)
      l << num(rotor->r()[j]) << ',' << num(b.dT_dr[j]) << ',' << num(b.dF_dr[j]) << ',' << num(b.alpha[j] * 180.0 / std::numbers::pi)
        << '\n';
    return l.str();
  };
  const int threads = omp_get_max_threads();
  nlohmann::json model_facts;
  double stretch_max = 1.0;  // lifting lines: the largest particle stretch of the last good step
  auto write_all = [&](const aero::RotorLoads& L, const std::string& status, long done, double t) {
    output::write_file_atomic(dir / "history.csv", hist.str());
    output::write_file_atomic(dir / "loads.csv", loads_csv(L));
    output::RunInfo info;
    info.command_line = st.command_line;
    info.threads = threads;
    info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    info.extra["status"] = status;
    info.extra["steps"] = done;
    info.extra["simulated_time_s"] = t;
    info.extra["collective_deg"] = collective * 180.0 / std::numbers::pi;
    info.extra["trim"] = c.text("trim.condition");
    if (!vtk_note.empty()) info.extra["vtk"] = vtk_note;
    if (lines_trim)
      info.extra["lifting_line_trim"] = lines_trim_facts(*lines_trim, be_collective, t_trim);
    info.extra["mean_last_revolution"] = mean_last_rev();
    info.extra["propeller_model"] = model_facts;
    if (lines) info.extra["particle_stretch_max"] = stretch_max;
    output::write_run_json(dir, c, info);
  };
  auto last = std::chrono::steady_clock::now();
  auto progress = [&](long k, double t, std::size_t particles) {
    const auto now = std::chrono::steady_clock::now();
    if (st.quiet || (std::chrono::duration<double>(now - last).count() < 1.0 && k != steps)) return;
    last = now;
    std::cerr << fmt::format("step {}/{}  t = {:.4g} s  particles {}  elapsed {:.1f} s\n", k, steps, t, particles,
                             std::chrono::duration<double>(now - wall0).count());
  };

  if (!lines) {
    model_facts = {{"model", "blade elements with Pitt-Peters three-state dynamic inflow (rotor.hpp)"},
                   {"time_integration", "RK4 on the inflow states"}};
    aero::RotorInputs in;
    in.freestream_G = vinf;
    in.omega = omega;
    in.density = rho;
    in.collective = collective;
    aero::RotorState s;
    aero::RotorLoads L = aero::calc_rotor_loads(*rotor, s, in);
    const output::BladeElementPose drawn{setting.pose.hub_G, setting.pose.R_GH, collective};
    output::clear_vtk_snapshots(dir);  // an earlier run's snapshots would join this run's series
    if (vtk_every > 0) output::write_vtk(dir, *rotor, s, L, drawn, "", 0, 0.0);
    record(0.0, L, 0, 0);
    keep(0.0, L);
    aero::RotorLoads good = L;
    for (long k = 1; k <= steps; ++k) {
      const double t = static_cast<double>(k) * dt;
      std::string why;
      try {
        L = aero::step_rotor(*rotor, s, in, dt);
      } catch (const std::exception& e) {  // a non-finite inflow or angle of attack, a failed loss iteration
        why = e.what();
      }
      if (!why.empty() || !std::isfinite(L.thrust) || !std::isfinite(L.torque) || !L.force_G.allFinite() ||
          !L.moment_G.allFinite()) {
        write_all(good, why.empty() ? "stopped: non-finite propeller loads" : "stopped: blade elements failed", k - 1,
                  t - dt);
        throw RunError(fmt::format("the propeller loads {} at step {} (t = {} s); the output of the last good step is "
                                   "in {}", why.empty() ? "became non-finite" : "failed (" + why + ")", k, t,
                                   dir.string()));
      }
      record(t, L, 0, 0);
      keep(t, L);
      good = L;
      if (vtk_every > 0 && k % vtk_every == 0) output::write_vtk(dir, *rotor, s, L, drawn, "", k, t);
      progress(k, t, 0);
    }
    write_all(L, "completed", steps, static_cast<double>(steps) * dt);
  } else {
    const aero::LiftingLineRotor m(rotor, setting.options, induced_evaluator(c));
    model_facts = {{"model", "lifting lines (a vortex ring per strip, quarter chord to trailing edge, Newton on the "
                             "polar) with a free vortex-particle wake (rotor_wake.hpp)"},
                   {"wake_core_radius_m", m.core_radius()},
                   {"box_length_m", m.box_length()},
                   {"fast_summation", fast_summation_facts(m.evaluator())}};
    const aero::RotorPose pose = setting.pose;
    // the last good step's loads, step and time (the state itself is large: particle arrays at
    // capacity)
    aero::RotorLoads good_loads;
    long good_step = 0;
    double good_t = 0.0;
    auto stop = [&](const std::string& status, const std::string& what) {
      write_all(good_loads, status, good_step, good_t);
      return RunError(fmt::format("{}; the output of the last good step (step {}, t = {} s) is in {}", what, good_step,
                                  good_t, dir.string()));
    };
    aero::RotorWakeState s;
    output::clear_vtk_snapshots(dir);  // an earlier run's snapshots would join this run's series
    try {
      s = m.start(pose);
      if (vtk_every > 0) output::write_vtk(dir, m, s);
      record(0.0, s.loads, 0, s.iterations);
      keep(0.0, s.loads);
      good_loads = s.loads;
      for (long k = 1; k <= steps; ++k) {
        m.advance(s, pose);
        if (vtk_every > 0 && s.step % vtk_every == 0) output::write_vtk(dir, m, s);
        record(s.t, s.loads, s.particles.size(), s.iterations);
        keep(s.t, s.loads);
        good_loads = s.loads;
        good_step = s.step;
        good_t = s.t;
        stretch_max = aero::max_stretch(s.particles);
        progress(k, s.t, s.particles.size());
      }
    } catch (const aero::NonFiniteError& e) {
      throw stop(fmt::format("stopped: {}", aero::failure_kind(e)), e.what());
    } catch (const aero::CapacityError& e) {
      throw stop("stopped: particle capacity", e.what());
    } catch (const std::runtime_error& e) {  // the lifting-line circulation did not converge
      throw stop("stopped: solver failure", e.what());
    }
    write_all(s.loads, "completed", s.step, s.t);
    report_fast_check(m.evaluator(), st.quiet);
  }
  if (!st.quiet) {
    const auto mean = mean_last_rev();
    if (!mean.is_null())
      std::cerr << fmt::format("done: {} steps, mean over the last revolution: thrust {:.2f} N, torque {:.3f} N m "
                               "(collective {:.3f} deg)\n", steps, mean["thrust_N"].get<double>(),
                               mean["torque_Nm"].get<double>(), collective * 180.0 / std::numbers::pi);
  }
  return 0;
}

}  // namespace swirl::coupling
