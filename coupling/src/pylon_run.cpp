// `swirl run` for an isolated propeller on its pylon hinges, excited at the hub: the whirl of a
// propeller on a rigid mount in the time domain (see propeller_run.hpp, run_pylon).
#include "fully_coupled.hpp"  // frame_of; the isolated lifting lines' trim
#include "swirl/coupling/propeller_run.hpp"

#include "swirl/aero/rotor.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "swirl/coupling/acceleration.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/run_check.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/structure_from_case.hpp"
#include "swirl/coupling/trim_command.hpp"
#include "swirl/coupling/vtk.hpp"
#include "swirl/multibody/structure.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <algorithm>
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

namespace {

std::string num(double x) { return fmt::format("{:.10g}", x); }

}  // namespace

int run_pylon(const caseio::Case& c, const PropellerRunSettings& st) {
  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  check_run(c);
  auto since = [](clock::time_point a) { return std::chrono::duration<double>(clock::now() - a).count(); };
  const bool lines = c.text("interaction") == "fully_coupled";
  const double rho = c.real("flow.density"), dt = c.real("time.dt");
  const long steps = step_count(c);
  const auto rotor = std::make_shared<const aero::Rotor>(rotor_from_case(c, 0));
  const double omega = c.real("propellers.0.rpm") * 2.0 * std::numbers::pi / 60.0;
  if (!(omega > 0.0)) c.fail("propellers.0.rpm", "a propeller run needs a spinning rotor (rpm > 0)");
  const long vtk_every = c.integer("output.vtk_every");
  const std::string vtk_note = propeller_vtk_note(vtk_every, lines, true);
  const double R = rotor->radius();

  // --- the structure: the pylon on its pitch and yaw hinges about the pivot, the rotor spinning
  const auto structure_model = build_structure(c);
  multibody::Structure structure(*structure_model);
  const int hub = structure_model->marker("hub0");
  const NodeFrame rest = frame_of(structure.marker(hub));
  auto pack = [&](const NodeFrame& f) { return pack_frames({f}, {rest}); };
  const Eigen::VectorXd z_rest = pack(rest);

  // --- the aerodynamics at the trim condition's collective (lifting lines: trimmed first in their
  // own wake on the hub at rest, as `swirl run` of a rigidly mounted propeller does)
  aero::RotorState be_state;
  const double be_collective = trimmed_collective(c, 0, *rotor, be_state);
  const bool trim_lines_first = lines && c.text("trim.condition") != "none";
  const long trim_steps = trim_lines_first ? trim_revolutions * trim_steps_per_revolution(omega, dt) : 0;
  IsolatedLines setting = isolated_lines(c, *rotor, be_collective, std::max(steps, trim_steps));
  setting.pose.hub_G = rest.p;
  setting.pose.R_GH = rest.R;
  std::optional<LinesTrim> lines_trim;
  double t_trim = 0.0;
  std::shared_ptr<const aero::LiftingLineRotor> ll;
  if (lines) {
    ll = std::make_shared<const aero::LiftingLineRotor>(rotor, setting.options, induced_evaluator(c));
    if (trim_lines_first) {
      const auto tt = clock::now();
      lines_trim = trim_isolated_lines(c, *ll, setting.pose, st.quiet);
      setting.pose.collective = lines_trim->collective.front();
      t_trim = since(tt);
    }
  }
  const double collective = setting.pose.collective;
  const Vec3 vinf = setting.freestream_G;
  auto inputs = [&](const NodeFrame& h) { return hub_rotor_inputs(h, vinf, omega, rho, collective); };
  auto pose_of = [&](const NodeFrame& h) { return hub_rotor_pose(h, omega, collective); };

  // --- the excitation: F(t) = F0 (1 - cos(2 pi (t - t0) / T)) / 2 along +z at the hub centre
  const double F0 = c.real("excitation.force"), T_imp = c.real("excitation.duration"), t0_imp = c.real("excitation.start");
  auto impulse = [&](double t) { return blended_impulse(t, F0, t0_imp, T_imp); };
  auto marker_loads = [&](const aero::RotorLoads& a, const aero::RotorLoads& b, double ta, double tb) {
    std::vector<multibody::MarkerLoad> loads(structure_model->markers().size());
    auto& L = loads[static_cast<std::size_t>(hub)];
    L.F_G = 0.5 * (a.force_G + b.force_G) + Vec3(0.0, 0.0, blended_impulse_mean(ta, tb, F0, t0_imp, T_imp));
    L.M_G = 0.5 * (a.moment_G + b.moment_G);
    return loads;
  };
  // residual scaling: lengths (rotations times the radius, rates times dt)
  auto scaled = [&](const Eigen::VectorXd& z) {
    Eigen::VectorXd s = z;
    s.segment<3>(3) *= R;
    s.segment<3>(6) *= dt;
    s.segment<3>(9) *= dt * R;
    return s;
  };

  // --- outputs
  const std::filesystem::path dir = c.text("output.dir");
  std::ostringstream hist;
  hist << "time_s,pylon_pitch_rad,pylon_yaw_rad,hub_pitch_rad,hub_yaw_rad,thrust_N,torque_Nm,hub_force_y_N,"
          "hub_force_z_N,hub_moment_y_Nm,hub_moment_z_Nm,excitation_N,particles,coupling_iterations,coupling_residual\n";
  auto record = [&](double t, const NodeFrame& f, const aero::RotorLoads& L, std::size_t particles, int it, double res) {
    // the hub's attitude from rest: pitch about +y, yaw nose toward +y (about -z); on a rigid mount
    // the pylon's angles are the hub's
    const Vec3 r = rotation_vector(f.R * rest.R.transpose());
    hist << num(t) << ',' << num(r.y()) << ',' << num(-r.z()) << ',' << num(r.y()) << ',' << num(-r.z()) << ','
         << num(L.thrust) << ',' << num(L.torque) << ',' << num(L.force_G.y()) << ',' << num(L.force_G.z()) << ','
         << num(L.moment_G.y()) << ',' << num(L.moment_G.z()) << ',' << num(impulse(t)) << ',' << particles << ','
         << it << ',' << num(res) << '\n';
  };
  const Acceleration scheme = parse_acceleration(c.text("coupling.acceleration"));
  const double tol = c.real("coupling.tolerance");
  const int max_it = static_cast<int>(c.integer("coupling.max_iterations"));
  long total_iterations = 0;
  int worst_iterations = 0;
  double t_aero = 0.0, t_struct = 0.0, stretch_max = 1.0;
  auto write_all = [&](const std::string& status, long done) {
    output::write_file_atomic(dir / "history.csv", hist.str());
    output::RunInfo info;
    info.command_line = st.command_line;
    info.threads = omp_get_max_threads();
    info.wall_time_s = since(wall0);
    info.extra["status"] = status;
    info.extra["steps"] = done;
    info.extra["simulated_time_s"] = static_cast<double>(done) * dt;
    info.extra["hub"] = "on its pylon's pitch and yaw hinges (rigid mount), excited at the hub";
    info.extra["collective_deg"] = collective * 180.0 / std::numbers::pi;
    info.extra["trim"] = c.text("trim.condition");
    if (!vtk_note.empty()) info.extra["vtk"] = vtk_note;
    if (lines_trim)
      info.extra["lifting_line_trim"] = lines_trim_facts(*lines_trim, be_collective, t_trim);
    info.extra["propeller_model"] = lines ? "lifting lines with a free vortex-particle wake (rotor_wake.hpp)"
                                          : "blade elements with Pitt-Peters three-state dynamic inflow (rotor.hpp)";
    if (lines) {
      info.extra["particle_stretch_max"] = stretch_max;
      info.extra["fast_summation"] = fast_summation_facts(ll->evaluator());
    }
    info.extra["coupling"] = {{"acceleration", c.text("coupling.acceleration")},
                              {"predictor", "linear extrapolation of the last two hub frames (coupling.predictor "
                                            "applies to a wing's beam only)"},
                              {"reuse", c.integer("coupling.reuse")},
                              {"mean_iterations", done > 0 ? double(total_iterations) / double(done) : 0.0},
                              {"max_iterations_in_a_step", worst_iterations}};
    info.extra["structure_substeps_per_step"] = structure_model->substeps(dt);
    info.extra["time_breakdown_s"] = {{"propeller", t_aero}, {"structure", t_struct}, {"trim", t_trim}};
    output::write_run_json(dir, c, info);
  };

  // --- start: the hub at rest, the rotor's loads there
  NodeFrame f_now = rest, f_prev = rest;
  aero::RotorState be = be_state;  // the blade elements' inflow as the trim left it
  aero::RotorWakeState lw;
  aero::RotorLoads loads_now;
  if (lines) {
    lw = ll->start(pose_of(rest));
    loads_now = lw.loads;
  } else {
    loads_now = aero::calc_rotor_loads(*rotor, be, inputs(rest));
  }
  output::clear_vtk_snapshots(dir);  // an earlier run's snapshots would join this run's series
  record(0.0, f_now, loads_now, 0, 0, 0.0);
  // VTK: the pylon from its pivot (hub_ahead behind the hub centre along the hub's axis) to the hub,
  // and the propeller: the lifting lines' blades, wake panels and particles, or the blade elements
  const double hub_ahead = c.real("propellers.0.hub_ahead");
  auto write_vtk_all = [&](long step, double t) {
    output::StructureSnapshot sn;
    sn.add_pylon(f_now.p, f_now.R, rest.p, rest.R, hub_ahead);
    output::write_vtk(dir, sn, step, t);
    if (lines)
      output::write_vtk(dir, *ll, lw, "", step);
    else
      output::write_vtk(dir, *rotor, be, loads_now, {f_now.p, f_now.R, collective}, "", step, t);
  };
  if (vtk_every > 0) write_vtk_all(0, 0.0);
  Accelerator acc(scheme, c.real("coupling.relaxation"), static_cast<int>(c.integer("coupling.reuse")));
  auto last_print = clock::now();
  for (long n = 0; n < steps; ++n) {
    const double t0 = static_cast<double>(n) * dt, t1 = static_cast<double>(n + 1) * dt;
    const multibody::StructureState struct_chk = structure.checkpoint();
    // the wake's convection over the step depends on t_n alone: once for all iterations
    std::optional<aero::ConvectedRotorWake> wake;
    if (lines) {
      const auto ta = clock::now();
      try {
        wake.emplace(ll->convect_wake(lw));
      } catch (const aero::NonFiniteError& e) {
        write_all(fmt::format("stopped: {}", aero::failure_kind(e)), n);
        throw RunError(fmt::format("{} (step {}, t = {} s); the output of the last good step is in {}", e.what(), n + 1,
                                   t1, dir.string()));
      } catch (const std::runtime_error& e) {
        write_all("stopped: propeller lifting lines failed", n);
        throw RunError(fmt::format("propeller lifting lines: {} (step {}, t = {} s); the output of the last good step "
                                   "is in {}", e.what(), n + 1, t1, dir.string()));
      }
      t_aero += since(ta);
    }
    Eigen::VectorXd x = n == 0 ? pack(f_now) : Eigen::VectorXd(2.0 * pack(f_now) - pack(f_prev));
    acc.begin_step();
    int it = 0;
    double res = 0.0;
    NodeFrame f_new;
    aero::RotorState be_trial;
    aero::RotorWakeState lw_trial;
    aero::RotorLoads loads_new;
    while (true) {
      ++it;
      const NodeFrame guess = unpack_frames(x, {rest}).front();
      const auto ta = clock::now();
      try {
        if (lines) {
          lw_trial = lw;
          ll->advance(lw_trial, pose_of(guess), *wake);
          loads_new = lw_trial.loads;
        } else {
          be_trial = be;
          loads_new = aero::step_rotor(*rotor, be_trial, inputs(guess), dt);
        }
      } catch (const aero::CapacityError& e) {
        write_all("stopped: particle capacity", n);
        throw RunError(fmt::format("{} at step {} (t = {} s); the output of the last good step is in {}", e.what(),
                                   n + 1, t1, dir.string()));
      } catch (const std::exception& e) {  // non-finite loads, a failed Newton or loss iteration
        write_all(lines ? "stopped: propeller lifting lines failed" : "stopped: blade elements failed", n);
        throw RunError(fmt::format("the propeller's {} failed at step {} (t = {} s, coupling iteration {}): {}; the "
                                   "output of the last good step is in {}", lines ? "lifting lines" : "blade elements",
                                   n + 1, t1, it, e.what(), dir.string()));
      }
      t_aero += since(ta);
      if (!std::isfinite(loads_new.thrust) || !loads_new.force_G.allFinite() || !loads_new.moment_G.allFinite()) {
        write_all("stopped: non-finite propeller loads", n);
        throw RunError(fmt::format("the propeller loads became non-finite at step {} (t = {} s, coupling iteration {}); "
                                   "the output of the last good step is in {}", n + 1, t1, it, dir.string()));
      }
      structure.restore(struct_chk);
      structure.set_loads(marker_loads(loads_now, loads_new, t0, t1));
      const auto ts = clock::now();
      structure.step(dt);
      t_struct += since(ts);
      f_new = frame_of(structure.marker(hub));
      const Eigen::VectorXd Hx = pack(f_new);
      if (!Hx.allFinite()) {
        write_all("stopped: non-finite structure", n);
        throw RunError(fmt::format("the structure became non-finite at step {} (t = {} s, coupling iteration {}); the "
                                   "output of the last good step is in {}", n + 1, t1, it, dir.string()));
      }
      const double scale = std::max(scaled(Hx - z_rest).norm(), 1e-9 * R);
      res = scaled(Hx - x).norm() / scale;
      if (res <= tol) break;
      if (it >= max_it) {
        write_all("stopped: coupling did not converge", n);
        throw RunError(coupling_failure_message(n + 1, t1, res, it, tol, c.text("coupling.acceleration"),
                                                dir.string()));
      }
      x = acc.next(x, Hx);
    }
    acc.end_step();
    total_iterations += it;
    worst_iterations = std::max(worst_iterations, it);
    f_prev = f_now;
    f_now = f_new;
    loads_now = loads_new;
    std::size_t particles = 0;
    if (lines) {
      lw = std::move(lw_trial);
      particles = lw.particles.size();
      stretch_max = aero::max_stretch(lw.particles);
    } else {
      be = be_trial;
    }
    record(t1, f_now, loads_now, particles, it, res);
    if (vtk_every > 0 && (n + 1) % vtk_every == 0) write_vtk_all(n + 1, t1);
    if (!st.quiet && (since(last_print) > 1.0 || n + 1 == steps)) {
      last_print = clock::now();
      std::cerr << fmt::format("step {}/{}  t = {:.4g} s  coupling iterations {}  elapsed {:.1f} s\n", n + 1, steps, t1,
                               it, since(wall0));
    }
  }
  write_all("completed", steps);
  if (lines) report_fast_check(ll->evaluator(), st.quiet);
  return 0;
}

}  // namespace swirl::coupling
