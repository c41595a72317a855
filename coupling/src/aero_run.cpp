#include "swirl/coupling/aero_run.hpp"

#include "swirl/aero/uvlm.hpp"
#include "swirl/aero/wing.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/run_check.hpp"
#include "swirl/coupling/trim_command.hpp"
#include "swirl/coupling/vtk.hpp"
#include "fully_coupled.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>

namespace swirl {

namespace aero = swirl::aero;
using aero::Vec3;

namespace {

aero::Spacing spacing_of(const std::string& s) {
  if (s == "uniform") return aero::Spacing::uniform;
  if (s == "half-cosine") return aero::Spacing::half_cosine;
  return aero::Spacing::cosine;
}

}  // namespace

aero::WingSpec wing_spec(const caseio::Case& c) {
  aero::WingSpec w;
  w.semi_span = c.real("wing.semi_span");
  w.symmetric = c.text("wing.root") == "symmetry";
  w.elliptic = c.text("wing.planform") == "elliptic";
  w.incidence_rad = c.radians("wing.incidence");
  w.twist_rad = c.radians("wing.twist");
  w.sweep_rad = c.radians("wing.sweep");
  w.dihedral_rad = c.radians("wing.dihedral");
  w.x_le = c.real("wing.x_le");
  const std::size_t ns = c.count("wing.sections");
  if (ns > 0) {
    for (std::size_t k = 0; k < ns; ++k) {
      const std::string p = fmt::format("wing.sections.{}.", k);
      aero::WingSection s;
      s.y = c.real(p + "y");
      s.chord = c.real(p + "chord");
      s.twist_rad = c.radians(p + "twist");
      s.x_le = c.real(p + "x_le");
      s.z_le = c.real(p + "z_le");
      w.sections.push_back(s);
    }
  } else {
    if (!c.has("wing.chord")) c.fail("wing", "give wing.chord or wing.sections");
    w.chord = c.real("wing.chord");
  }
  try {
    w.airfoil = aero::Airfoil::parse(c.text("wing.airfoil"));
  } catch (const std::invalid_argument& e) {
    c.fail("wing.airfoil", e.what());
  }
  w.spanwise = static_cast<int>(c.integer("wing.aero_mesh.spanwise"));
  // lifting lines: one vortex ring per strip
  w.chordwise = c.text("wing.aero_mesh.model") == "lifting_line" ? 1 : static_cast<int>(c.integer("wing.aero_mesh.chordwise"));
  w.span_spacing = spacing_of(c.text("wing.aero_mesh.spacing"));
  w.chord_spacing = spacing_of(c.text("wing.aero_mesh.chordwise_spacing"));
  return w;
}

aero::SurfaceGrid wing_grid(const caseio::Case& c, const aero::WingSpec& spec) {
  try {
    if (c.text("wing.aero_mesh.model") == "panel") return aero::build_thick_surface(spec);
    return aero::build_surface(spec);
  } catch (const aero::GeometryError& e) {
    const std::string key = c.has(e.key()) || e.key() == "wing.sections" ? e.key() : "wing";
    c.fail(key, e.what());
  }
}

long step_count(const caseio::Case& c) {
  const double dt = c.real("time.dt");
  const long steps = c.has("time.steps") ? c.integer("time.steps") : std::lround(c.real("time.duration") / dt);
  if (steps < 1) c.fail("time.duration", "shorter than one time step");
  return steps;
}

aero::Vec3 freestream(const caseio::Case& c, double U) {
  const double alpha = c.radians("flow.alpha");
  return U * Vec3(std::cos(alpha), 0.0, std::sin(alpha));
}

aero::UvlmOptions uvlm_options(const caseio::Case& c, long steps, int spanwise) {
  const double U = c.real("flow.speed");
  if (!(U > 0.0)) c.fail("flow.speed", "an aerodynamic run needs a positive free-stream speed");
  aero::UvlmOptions o;
  o.freestream_G = freestream(c, U);
  o.density = c.real("flow.density");
  o.dt = c.real("time.dt");
  o.panel_rows = static_cast<int>(c.integer("wake.panel_rows"));
  o.particles = c.boolean("wake.particles");
  o.box_length = c.real("wake.box_length");
  if (c.has("wake.core_radius")) o.core_radius = c.real("wake.core_radius");
  o.kinematic_viscosity = c.real("flow.kinematic_viscosity");
  o.max_stretch = c.real("wake.max_stretch");
  o.particle_capacity = static_cast<std::size_t>(steps + 1) * static_cast<std::size_t>(spanwise + 2) + 16;
  return o;
}

aero::RotorWakeOptions rotor_wake_options(const caseio::Case& c, std::size_t i, const Vec3& freestream_G) {
  aero::RotorWakeOptions o;
  o.freestream_G = freestream_G;
  o.density = c.real("flow.density");
  o.dt = c.real("time.dt");
  o.panel_rows = static_cast<int>(c.integer("wake.panel_rows"));
  if (c.has("wake.core_radius")) o.core_radius = c.real("wake.core_radius");
  o.nominal_omega = c.real(fmt::format("propellers.{}.rpm", i)) * 2.0 * std::numbers::pi / 60.0;
  o.kinematic_viscosity = c.real("flow.kinematic_viscosity");
  o.max_stretch = c.real("wake.max_stretch");
  return o;
}

std::shared_ptr<const aero::InducedVelocity> induced_evaluator(const caseio::Case& c) {
  if (c.text("wake.summation") == "direct") return std::make_shared<aero::DirectEvaluator>();
  aero::FmmOptions f;
  f.order = static_cast<int>(c.integer("wake.fmm_order"));
  f.check_samples = static_cast<std::size_t>(c.integer("wake.fmm_check"));
  return std::make_shared<aero::FmmEvaluator>(f);
}

nlohmann::json fast_summation_facts(const aero::InducedVelocity& ev) {
  nlohmann::json j;
  const auto* f = dynamic_cast<const aero::FmmEvaluator*>(&ev);
  if (!f) {
    j["method"] = "direct";
    return j;
  }
  const aero::FmmStats st = f->stats();
  j["method"] = "fmm";
  j["order"] = f->options().order;
  j["theta"] = f->options().theta;
  j["leaf_size"] = f->options().leaf_size;
  j["last_evaluation"] = {{"particles", st.sources}, {"targets", st.targets},
                          {"direct_chosen", st.direct}, {"m2l", st.m2l},
                          {"segment_gauss_points", st.segment_points},
                          {"segment_near_pairs", st.near_pairs},
                          {"segment_tree_of_their_own", st.segment_tree},
                          {"particle_core_groups", st.core_groups},
                          {"source_trees_reused", st.source_trees_reused},
                          {"kept_source_trees_bytes", st.kept_tree_bytes},
                          {"memory_bytes", st.bytes}, {"wall_s", st.evaluate_s}};
  if (st.checked > 0)
    j["check"] = {{"sampled_targets", st.checked},
                  {"rms_relative_error", st.rms_relative()},
                  {"max_error_relative_to_rms_velocity", st.max_relative()}};
  return j;
}

void report_fast_check(const aero::InducedVelocity& ev, bool quiet) {
  const auto* f = dynamic_cast<const aero::FmmEvaluator*>(&ev);
  if (!f || f->options().check_samples == 0 || quiet) return;
  const aero::FmmStats st = f->stats();
  std::cerr << fmt::format("fast summation check: {} sampled targets summed directly: rms relative "
                           "error {:.2e}, largest error {:.2e} of the rms velocity (order {})\n",
                           st.checked, st.rms_relative(), st.max_relative(), f->options().order);
}

aero::UvlmModel uvlm_model(const caseio::Case& c, const aero::SurfaceGrid& grid, const aero::UvlmOptions& o) {
  aero::UvlmOptions ol = o;
  if (c.text("wing.aero_mesh.model") == "lifting_line") ol.polar = coupling::shipped_polar(c, "wing.airfoil");
  try {
    return aero::UvlmModel(grid, ol, induced_evaluator(c));
  } catch (const aero::GeometryError& e) {
    c.fail(c.has(e.key()) ? e.key() : "wing.aero_mesh", e.what());
  }
}

aero::PanelModel panel_model(const caseio::Case& c, const aero::SurfaceGrid& thick, const aero::UvlmOptions& o) {
  aero::PanelOptions po;
  static_cast<aero::UvlmOptions&>(po) = o;
  try {
    return aero::PanelModel(thick, po, induced_evaluator(c));
  } catch (const aero::GeometryError& e) {
    c.fail(c.has(e.key()) ? e.key() : "wing.aero_mesh", e.what());
  }
}

namespace {

std::string csv_num(double x) { return fmt::format("{:.10g}", x); }

constexpr bool is_panel(const aero::PanelModel*) { return true; }
constexpr bool is_panel(const aero::UvlmModel*) { return false; }

template <class Model>
int run_aero_with(const caseio::Case& c, const AeroRunSettings& st, const aero::WingSpec& spec,
                  const aero::SurfaceGrid& grid, const aero::UvlmOptions& o, const Model& m,
                  std::chrono::steady_clock::time_point wall0) {
  constexpr bool panels = is_panel(static_cast<const Model*>(nullptr));
  const bool lines = c.text("wing.aero_mesh.model") == "lifting_line";
  const long steps = step_count(c);
  const double U = c.real("flow.speed"), rho = c.real("flow.density"), dt = c.real("time.dt");

  const double c_root = spec.sections.empty() ? spec.chord : spec.sections.front().chord;
  const double x_root = spec.sections.empty() ? spec.x_le : spec.sections.front().x_le;
  aero::PrescribedMotion motion;
  if (c.has("wing.motion.pitch")) {
    motion.pitch_amplitude_rad = c.radians("wing.motion.pitch.amplitude");
    motion.pitch_frequency_hz = c.real("wing.motion.pitch.frequency");
    motion.pitch_phase_rad = c.radians("wing.motion.pitch.phase");
    motion.axis_x = x_root + c.real("wing.motion.pitch.axis") * c_root;
  }
  if (c.has("wing.motion.plunge")) {
    motion.plunge_amplitude_m = c.real("wing.motion.plunge.amplitude");
    motion.plunge_frequency_hz = c.real("wing.motion.plunge.frequency");
    motion.plunge_phase_rad = c.radians("wing.motion.plunge.phase");
  }

  // propellers on the rigid wing, on their hubs at rest: hybrid, blade elements with Pitt-Peters
  // inflow beside the wing (no aerodynamic influence between them); fully_coupled, lifting lines in
  // the wing's particle wake (README, "With interaction: fully_coupled"). interaction: none leaves
  // them out. Trimmed first when the case asks (fully coupled: with the wing present).
  const std::size_t nprop = c.count("propellers");
  const bool hybrid = nprop > 0 && c.text("interaction") == "hybrid";
  const bool fc = nprop > 0 && c.text("interaction") == "fully_coupled";
  const std::vector<coupling::NodeFrame> hubs = (hybrid || fc) ? coupling::rest_hubs(c) : std::vector<coupling::NodeFrame>{};
  std::vector<aero::Rotor> rotors;
  std::vector<aero::RotorState> rotor_state;
  std::vector<aero::RotorInputs> rotor_in;
  std::vector<aero::RotorPose> poses;
  std::vector<double> collective, bem_collective;
  for (std::size_t i = 0; i < nprop && (hybrid || fc); ++i) {
    rotors.push_back(coupling::rotor_from_case(c, i));
    rotor_state.emplace_back();
    collective.push_back(coupling::trimmed_collective(c, i, rotors.back(), rotor_state.back()));
    bem_collective.push_back(collective.back());
    aero::RotorInputs in;
    in.freestream_G = o.freestream_G;
    in.R_GH = hubs[i].R;
    in.omega = c.real(fmt::format("propellers.{}.rpm", i)) * 2.0 * std::numbers::pi / 60.0;
    in.density = rho;
    in.collective = collective.back();
    rotor_in.push_back(in);
    aero::RotorPose ps;
    ps.hub_G = hubs[i].p;
    ps.R_GH = hubs[i].R;
    ps.omega = in.omega;
    ps.collective = in.collective;
    poses.push_back(ps);
  }
  const coupling::Interaction<Model> ia{m, fc ? coupling::lifting_line_rotors(c, o, grid.symmetric,
                                                                              coupling::fully_coupled_steps(c))
                                                 : std::vector<std::shared_ptr<const aero::LiftingLineRotor>>{},
                                        o.freestream_G, c.text("interaction_paths")};
  std::optional<coupling::LinesTrim> lines_trim;
  if (fc && c.text("trim.condition") != "none") {
    lines_trim = coupling::trim_lines(c, ia, poses, st.quiet);
    for (std::size_t i = 0; i < nprop; ++i) poses[i].collective = collective[i] = lines_trim->collective[i];
  }
  std::vector<aero::RotorLoads> rotor_now(rotors.size());

  const std::filesystem::path dir = c.text("output.dir");
  const Vec3 eD = o.freestream_G.normalized();
  const Vec3 eL = eD.cross(Vec3::UnitY()).normalized();
  const Vec3 eS = eL.cross(eD);
  const double q = 0.5 * rho * U * U;
  const double S = m.reference_area();
  const Vec3 p_ref(x_root + 0.25 * c_root, 0.0, 0.0);  // root quarter chord (B = G at rest)

  std::ostringstream hist;
  hist << "time_s,lift_N,drag_N,side_N,force_x_N,force_y_N,force_z_N,moment_x_Nm,moment_y_Nm,"
          "moment_z_Nm,CL,CD,CY,particles,wake_panel_rows,tip_heave_m,tip_pitch_rad";
  for (std::size_t i = 0; i < rotors.size(); ++i)
    hist << (i == 0 ? std::string(",thrust_N,torque_Nm") : fmt::format(",thrust{}_N,torque{}_Nm", i, i));
  hist << "\n";
  std::size_t propeller_wake_particles = 0;  // interaction_paths other than both: the propellers' own wakes
  double propeller_wake_stretch = 1.0;       // and their largest particle stretch
  auto record = [&](const aero::UvlmState& s) {
    const auto& F = s.loads.force;
    const aero::FrameMotion fm = motion.at(s.t);
    const Vec3 M = s.loads.moment_about(fm.R_GB * p_ref + fm.p_GB);
    const double th = motion.pitch_amplitude_rad *
                      std::sin(2.0 * std::numbers::pi * motion.pitch_frequency_hz * s.t + motion.pitch_phase_rad);
    const double h = motion.plunge_amplitude_m *
                     std::sin(2.0 * std::numbers::pi * motion.plunge_frequency_hz * s.t + motion.plunge_phase_rad);
    hist << csv_num(s.t) << ',' << csv_num(F.dot(eL)) << ',' << csv_num(F.dot(eD)) << ','
         << csv_num(F.dot(eS)) << ',' << csv_num(F.x()) << ',' << csv_num(F.y()) << ','
         << csv_num(F.z()) << ',' << csv_num(M.x()) << ',' << csv_num(M.y()) << ',' << csv_num(M.z())
         << ',' << csv_num(F.dot(eL) / (q * S)) << ',' << csv_num(F.dot(eD) / (q * S)) << ','
         << csv_num(F.dot(eS) / (q * S)) << ',' << s.particles.size() + propeller_wake_particles << ',' << s.wake_rows << ','
         << csv_num(h) << ',' << csv_num(th);
    for (const auto& rl : rotor_now) hist << ',' << csv_num(rl.thrust) << ',' << csv_num(rl.torque);
    hist << '\n';
  };
  auto loads_csv = [&](const aero::UvlmState& s) {
    std::ostringstream l;
    l << "y_m,chord_m,width_m,lift_per_span_N_per_m,drag_per_span_N_per_m,side_per_span_N_per_m,"
         "pitch_moment_per_span_Nm_per_m,cl,cd,cm_c4\n";
    const auto strips = m.strip_loads(s.loads);
    const int ns = grid.ns;
    // leading and trailing edge rows: 0 and nc on the mean surface, nc/2 and 0 around a section
    const int i_le = panels ? grid.nc / 2 : 0, i_te = panels ? 0 : grid.nc;
    for (int j = 0; j < ns; ++j) {
      const auto& sl = strips[static_cast<std::size_t>(j)];
      auto node = [&](int i, int jj) { return s.nodes[static_cast<std::size_t>(i * (ns + 1) + jj)]; };
      const Vec3 le = 0.5 * (node(i_le, j) + node(i_le, j + 1));
      const Vec3 te = 0.5 * (node(i_te, j) + node(i_te, j + 1));
      const Vec3 qc = le + 0.25 * (te - le);
      const Vec3 Mq = sl.moment0_per_span - qc.cross(sl.force_per_span);
      const double lift = sl.force_per_span.dot(eL), drag = sl.force_per_span.dot(eD);
      l << csv_num(sl.y) << ',' << csv_num(sl.chord) << ',' << csv_num(sl.width) << ','
        << csv_num(lift) << ',' << csv_num(drag) << ',' << csv_num(sl.force_per_span.dot(eS)) << ','
        << csv_num(Mq.y()) << ',' << csv_num(lift / (q * sl.chord)) << ','
        << csv_num(drag / (q * sl.chord)) << ',' << csv_num(Mq.y() / (q * sl.chord * sl.chord)) << '\n';
    }
    return l.str();
  };

  const int threads = omp_get_max_threads();
  auto write_all = [&](const aero::UvlmState& s, const std::string& status) {
    output::write_file_atomic(dir / "history.csv", hist.str());
    output::write_file_atomic(dir / "loads.csv", loads_csv(s));
    output::RunInfo info;
    info.command_line = st.command_line;
    info.threads = threads;
    info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    info.extra["status"] = status;
    if (const std::string v = coupling::wing_vtk_note(c.integer("output.vtk_every"), false, nprop, c.text("interaction"));
        !v.empty())
      info.extra["vtk"] = v;
    info.extra["steps"] = s.step;
    info.extra["simulated_time_s"] = s.t;
    info.extra["particles"] = s.particles.size() + propeller_wake_particles;
    info.extra["particles_created"] = s.particles_created;
    info.extra["particles_deleted"] = s.particles_deleted;
    info.extra["particles_reflected"] = s.particles_reflected;
    info.extra["particle_stretch_max"] = std::max(aero::max_stretch(s.particles), propeller_wake_stretch);
    info.extra["CL"] = s.loads.force.dot(eL) / (q * S);
    info.extra["reference_area_m2"] = S;
    info.extra["moment_reference_point_m"] = {p_ref.x(), p_ref.y(), p_ref.z()};
    info.extra["wake_core_radius_m"] = m.core_radius();
    info.extra["fast_summation"] = fast_summation_facts(m.evaluator());
    info.extra["wake_panel_rows"] = m.wake_panel_rows();
    if constexpr (panels) info.extra["panels"] = m.mesh().size();
    info.extra["schemes"] = {
        {"model", panels ? "surface panels: constant source + doublet, Dirichlet (Morino), implicit Kutta "
                           "panels, unsteady Bernoulli pressures"
                  : lines ? "lifting lines: one vortex ring per strip, circulation from the sectional polar by "
                            "Newton's method, quasi-steady polar loads"
                          : "vortex-lattice rings (Katz & Plotkin), Neumann at 3/4 chord, KJ loads + rho dGamma/dt A n"},
        {"kernel", "Winckelmans-Leonard high-order algebraic, core = wake_core_radius_m"},
        {"time_integration", "Adams-Bashforth 2 (Euler on a particle's first step)"},
        {"stretching", "transpose scheme"},
        {"diffusion", "core spreading d(sigma^2)/dt = 2 nu"},
        {"surface_protection", "particles crossing a panel are reflected across its plane"}};
    if (nprop > 0 && rotors.empty())
      info.extra["propellers"] = "left out: interaction none (the wing alone; the propellers' aerodynamics need "
                                 "hybrid or fully_coupled)";
    if (!rotors.empty()) {
      const double deg = 180.0 / std::numbers::pi;
      nlohmann::json pj = nlohmann::json::array();
      for (std::size_t i = 0; i < rotors.size(); ++i)
        pj.push_back({{"propeller", i},
                      {"model", fc ? coupling::lines_model(c.text("interaction_paths"))
                                      : "blade elements with Pitt-Peters 3-state inflow, no influence on the wing (hybrid)"},
                      {"collective_deg", collective[i] * deg},
                      {"blade_element_collective_deg", bem_collective[i] * deg},
                      {"trim", c.text("trim.condition")},
                      {"thrust_N", rotor_now[i].thrust},
                      {"torque_Nm", rotor_now[i].torque}});
      info.extra["propellers"] = pj;
      if (lines_trim) info.extra["fully_coupled_trim"] = {{"revolutions", lines_trim->revolutions}, {"history", lines_trim->log}};
    }
    output::write_run_json(dir, c, info);
  };

  aero::UvlmState s = m.start(motion.at(0.0), 0.0);
  std::vector<aero::RotorWakeState> rw;  // fully_coupled: the propellers' states
  if (fc) {
    // the propellers start in the wing's field, then the wing once more in theirs
    try {
      const auto wf = ia.wing_field(s);
      for (std::size_t i = 0; i < nprop; ++i) rw.push_back(ia.ll[i]->start(poses[i], 0.0, 0.0, wf));
      s = m.start(motion.at(0.0), 0.0, ia.rotors_field(rw, nprop));
    } catch (const std::runtime_error& e) {
      throw RunError(fmt::format("the fully coupled start (t = 0) failed: {}", e.what()));
    }
    for (std::size_t i = 0; i < nprop; ++i) rotor_now[i] = rw[i].loads;
  } else if (hybrid) {
    for (std::size_t i = 0; i < nprop; ++i) rotor_now[i] = aero::calc_rotor_loads(rotors[i], rotor_state[i], rotor_in[i]);
  }
  record(s);
  const long vtk_every = c.integer("output.vtk_every");
  auto write_vtk_all = [&](long step) {
    output::write_vtk(dir, s, grid.nc, grid.ns);
    for (std::size_t i = 0; i < rw.size(); ++i)
      output::write_vtk(dir, *ia.ll[i], rw[i], fmt::format("propeller{}_", i), step);
    if (hybrid)
      for (std::size_t i = 0; i < rotors.size(); ++i)
        output::write_vtk(dir, rotors[i], rotor_state[i], rotor_now[i], {hubs[i].p, hubs[i].R, collective[i]},
                          fmt::format("propeller{}_", i), step, static_cast<double>(step) * dt);
  };
  output::clear_vtk_snapshots(dir);  // an earlier run's snapshots would join this run's series
  if (vtk_every > 0) write_vtk_all(0);
  aero::UvlmState good = s;
  std::vector<aero::RotorLoads> rotor_good = rotor_now;
  auto last_print = std::chrono::steady_clock::now();
  try {
    for (long k = 1; k <= steps; ++k) {
      if (fc) {
        // the propellers first, in the wing's flow at t_n; the wing's wake convects in theirs at
        // t_n and the wing solves in theirs at t_n+1; then their new particles join its wake
        std::vector<aero::RotorWakeState> rn;
        try {
          ia.step_rotors(rw, poses, ia.wing_field(s), rn);
        } catch (const aero::NonFiniteError&) {
          throw;
        } catch (const aero::ConvergenceError&) {
          throw;
        } catch (const aero::CapacityError&) {
          throw;
        } catch (const std::runtime_error& e) {
          throw aero::ConvergenceError(fmt::format("propeller lifting lines: {}", e.what()));
        }
        s.external = ia.rotors_field(rw, nprop);
        const aero::ConvectedWake cw = m.convect_wake(s);
        s.external = ia.rotors_field(rn, nprop);
        m.advance(s, motion.at(static_cast<double>(k) * dt), cw);
        ia.absorb(s, rn);
        rw = std::move(rn);
        propeller_wake_particles = ia.own_wake_particles(rw);
        propeller_wake_stretch = ia.own_wake_stretch(rw);
        for (std::size_t i = 0; i < nprop; ++i) rotor_now[i] = rw[i].loads;
      } else {
        m.advance(s, motion.at(static_cast<double>(k) * dt));
        std::vector<aero::RotorLoads> next(rotors.size());
        for (std::size_t i = 0; i < rotors.size(); ++i) {
          const std::string what = fmt::format("propeller {} at step {} (t = {} s)", i, k, static_cast<double>(k) * dt);
          try {
            next[i] = aero::step_rotor(rotors[i], rotor_state[i], rotor_in[i], dt);
          } catch (const std::exception& e) {  // a non-finite inflow or angle of attack (polar lookup)
            throw aero::NonFiniteError(fmt::format("blade elements of {}: {}", what, e.what()));
          }
          if (!next[i].force_G.allFinite() || !next[i].moment_G.allFinite())
            throw aero::NonFiniteError(fmt::format("the loads of {} became non-finite", what));
        }
        rotor_now = std::move(next);
      }
      record(s);
      if (vtk_every > 0 && k % vtk_every == 0) write_vtk_all(k);
      good = s;
      rotor_good = rotor_now;
      const auto now = std::chrono::steady_clock::now();
      if (!st.quiet && (std::chrono::duration<double>(now - last_print).count() > 1.0 || k == steps)) {
        last_print = now;
        const double el = std::chrono::duration<double>(now - wall0).count();
        // the particle count grows linearly with the step and a step's cost with the count
        // (fast summation; direct summation is quadratic but chosen only while it is cheaper):
        // the remaining time by a quadratic law in the step count
        const double frac = static_cast<double>(k) / static_cast<double>(steps);
        const double rem = el * (1.0 / (frac * frac) - 1.0);
        std::cerr << fmt::format("step {}/{}  t = {:.4g} s  particles {}  elapsed {:.1f} s  remaining ~{:.0f} s\n",
                                 k, steps, s.t, s.particles.size(), el, std::min(rem, 1e7));
      }
    }
  } catch (const aero::NonFiniteError& e) {
    rotor_now = rotor_good;
    write_all(good, fmt::format("stopped: {}", aero::failure_kind(e)));
    throw RunError(fmt::format("{}; the output of the last good step (step {}, t = {} s) is in {}",
                               e.what(), good.step, good.t, dir.string()));
  } catch (const aero::ConvergenceError& e) {
    rotor_now = rotor_good;
    write_all(good, "stopped: solver did not converge");
    throw RunError(fmt::format("{}; the output of the last good step (step {}, t = {} s) is in {}",
                               e.what(), good.step, good.t, dir.string()));
  } catch (const aero::CapacityError& e) {
    rotor_now = rotor_good;
    write_all(good, "stopped: particle capacity");
    throw RunError(fmt::format("{} at step {} (t = {} s); the output of the last good step is in {}",
                               e.what(), good.step + 1, good.t + dt, dir.string()));
  }
  write_all(s, "completed");
  report_fast_check(m.evaluator(), st.quiet);
  if (!st.quiet)
    std::cerr << fmt::format("done: {} steps, {} particles, CL = {:.5f}, wall {:.2f} s ({} threads)\n",
                             s.step, s.particles.size(), s.loads.force.dot(eL) / (q * S),
                             std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(),
                             threads);
  return 0;
}

}  // namespace

int run_aero(const caseio::Case& c, const AeroRunSettings& st) {
  const auto wall0 = std::chrono::steady_clock::now();
  coupling::check_run(c);  // what swirl check asks too
  const aero::WingSpec spec = wing_spec(c);
  const aero::SurfaceGrid grid = wing_grid(c, spec);
  // with fully coupled propellers the wing's particle set also holds theirs
  const aero::UvlmOptions o = coupling::fully_coupled_options(c, spec);
  if (c.text("wing.aero_mesh.model") == "panel")
    return run_aero_with(c, st, spec, grid, o, panel_model(c, grid, o), wall0);
  return run_aero_with(c, st, spec, grid, o, uvlm_model(c, grid, o), wall0);
}

}  // namespace swirl
