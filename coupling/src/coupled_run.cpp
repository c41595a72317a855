#include "swirl/coupling/coupled_run.hpp"
#include "swirl/coupling/run_check.hpp"
#include "fully_coupled.hpp"
#include "swirl/coupling/vtk.hpp"

#include "swirl/coupling/acceleration.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/structure_from_case.hpp"
#include "swirl/coupling/transfer.hpp"
#include "swirl/coupling/trim_command.hpp"
#include "swirl/multibody/structure.hpp"

#include "swirl/aero/rotor_wake.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <type_traits>

namespace swirl::coupling {

namespace {

using aero::Vec3;

std::string num(double x) { return fmt::format("{:.10g}", x); }

// The corners of panel p (indices into the surface nodes) and the panel count, per model.
std::array<std::size_t, 4> corners(const aero::UvlmModel& m, int p) {
  const std::size_t ns = static_cast<std::size_t>(m.grid().ns);
  const std::size_t i = static_cast<std::size_t>(p) / ns, j = static_cast<std::size_t>(p) % ns;
  return {i * (ns + 1) + j, i * (ns + 1) + j + 1, (i + 1) * (ns + 1) + j, (i + 1) * (ns + 1) + j + 1};
}
int panel_count(const aero::UvlmModel& m) { return m.grid().panel_count(); }
std::array<std::size_t, 4> corners(const aero::PanelModel& m, int p) {
  const auto& v = m.mesh().vertices[static_cast<std::size_t>(p)];
  return {static_cast<std::size_t>(v[0]), static_cast<std::size_t>(v[1]), static_cast<std::size_t>(v[2]),
          static_cast<std::size_t>(v[3])};
}
int panel_count(const aero::PanelModel& m) { return m.mesh().size(); }
template <class Model>
int run_coupled_with(const caseio::Case& c, const CoupledRunSettings& st, std::chrono::steady_clock::time_point wall0,
                     const aero::SurfaceGrid& grid, const aero::UvlmOptions& o, const Model& aero_model) {
  double t_aero = 0, t_struct = 0, t_trim = 0;
  // the aerodynamics' parts: wake convection (once a step), the propellers, the wing (each iteration)
  double t_wake = 0, t_props = 0, t_wing = 0;
  using clock = std::chrono::steady_clock;
  auto since = [](clock::time_point a) { return std::chrono::duration<double>(clock::now() - a).count(); };

  // --- the two models
  const long steps = step_count(c);
  const auto structure_model = build_structure(c);
  multibody::Structure structure(*structure_model);
  const int ne = static_cast<int>(c.integer("wing.structure.elements"));
  std::vector<int> node_marker;
  for (int k = 0; k <= ne; ++k) node_marker.push_back(structure_model->marker("node" + std::to_string(k)));
  // hybrid: a blade-element rotor with Pitt-Peters inflow at every hub, driven by the hub's motion;
  // fully_coupled: a lifting-line rotor at every hub, whose particles join the wing's wake
  const bool hybrid = c.text("interaction") == "hybrid";
  const bool lines = c.text("interaction") == "fully_coupled";
  std::vector<aero::Rotor> rotors;
  std::vector<aero::RotorState> rotor_state;
  std::vector<double> collective, rotor_omega;
  if (hybrid || lines)
    for (std::size_t i = 0; i < c.count("propellers"); ++i) {
      rotors.push_back(rotor_from_case(c, i));
      rotor_state.emplace_back();
      collective.push_back(trimmed_collective(c, i, rotors.back(), rotor_state.back()));
      rotor_omega.push_back(c.real(fmt::format("propellers.{}.rpm", i)) * 2 * std::numbers::pi / 60.0);
      node_marker.push_back(structure_model->marker("hub" + std::to_string(i)));
    }
  const Interaction<Model> ia{aero_model, lines ? lifting_line_rotors(c, o, grid.symmetric, fully_coupled_steps(c))
                                                : std::vector<std::shared_ptr<const aero::LiftingLineRotor>>{},
                              o.freestream_G, c.text("interaction_paths")};
  const auto& ll = ia.ll;
  const std::size_t nb = static_cast<std::size_t>(ne + 1);  // beam nodes; hubs follow in the frames
  auto frames = [&]() {
    std::vector<NodeFrame> f;
    for (int m : node_marker) f.push_back(frame_of(structure.marker(m)));
    return f;
  };
  const std::vector<NodeFrame> rest = frames();
  // pylons: hub marker and the beam node it hangs from, for the pylon angles
  struct PylonRef { int hub, node; Eigen::Matrix3d R0, Rhub0; Vec3 hub_rest; };  // R0 relative to the node, Rhub0 in G
  std::vector<PylonRef> pylons;
  for (std::size_t i = 0; i < c.count("propellers"); ++i) {
    PylonRef pr;
    pr.hub = structure_model->marker("hub" + std::to_string(i));
    // the pylon hangs from segment floor(y / l) (as the structure attaches it), whose frame is
    // node marker segment + 1
    const double y = c.real(fmt::format("propellers.{}.span_fraction", i)) * c.real("wing.semi_span");
    const double l = c.real("wing.semi_span") / ne;
    const int seg = std::clamp(static_cast<int>(std::floor(y / l + 1e-9)), 0, ne - 1);
    pr.node = seg + 1;
    pr.Rhub0 = structure.marker(pr.hub).R_GM;
    pr.hub_rest = structure.marker(pr.hub).p_G;
    pr.R0 = rest[static_cast<std::size_t>(pr.node)].R.transpose() * pr.Rhub0;
    pylons.push_back(pr);
  }

  // --- the transfer: every lattice node, then the excitation point
  const double chord = c.real("wing.chord"), dt = c.real("time.dt");
  const double x_ea = c.real("wing.x_le") + c.real("wing.structure.elastic_axis") * chord;
  std::vector<Vec3> X = grid.nodes;
  const bool excite = c.has("excitation");
  double F0 = 0, T_imp = 1, t0_imp = 0;
  if (excite) {
    const double y = c.is_choice("excitation.station", "tip") ? c.real("wing.semi_span") : c.real("excitation.station");
    X.emplace_back(x_ea + c.real("excitation.chord_offset") * chord, y, 0.0);
    F0 = c.real("excitation.force");
    T_imp = c.real("excitation.duration");
    t0_imp = c.real("excitation.start");
  }
  const std::vector<NodeFrame> rest_beam(rest.begin(), rest.begin() + static_cast<long>(nb));
  const WingTransfer transfer(X, rest_beam);
  const std::size_t n_aero = grid.node_count();
  auto impulse = [&](double t) { return excite ? blended_impulse(t, F0, t0_imp, T_imp) : 0.0; };
  // the beam's marker loads of point forces F and moments C at the transfer points, frames f
  auto beam_loads = [&](const std::vector<NodeFrame>& f_all, const std::vector<Vec3>& F, const std::vector<Vec3>& C) {
    const std::vector<NodeFrame> f(f_all.begin(), f_all.begin() + static_cast<long>(nb));
    std::vector<Vec3> Fn, Mn;
    transfer.loads(f, F, C, Fn, Mn);
    std::vector<multibody::MarkerLoad> loads(structure_model->markers().size());
    for (std::size_t k = 0; k < nb; ++k) {
      loads[static_cast<std::size_t>(node_marker[k])].F_G = Fn[k];
      loads[static_cast<std::size_t>(node_marker[k])].M_G = Mn[k];
    }
    return loads;
  };
  // the beam loads of an excitation force Fz alone
  auto excitation_loads = [&](const std::vector<NodeFrame>& f_all, double Fz) {
    std::vector<Vec3> F(X.size(), Vec3::Zero()), C(X.size(), Vec3::Zero());
    F[n_aero] = Vec3(0.0, 0.0, Fz);
    return beam_loads(f_all, F, C);
  };
  // point loads: panel forces shared by their four corners (same resultant and moment)
  auto node_loads = [&](const aero::UvlmState& s, const std::vector<NodeFrame>& f_all, double t) {
    std::vector<Vec3> F(X.size(), Vec3::Zero()), C(X.size(), Vec3::Zero());
    const int np = panel_count(aero_model);
    for (int pp = 0; pp < np; ++pp) {
      const std::size_t p = static_cast<std::size_t>(pp);
      const auto corner = corners(aero_model, pp);
      Vec3 cen = Vec3::Zero();
      for (std::size_t q : corner) cen += 0.25 * s.nodes[q];
      const Vec3 Fp = s.loads.panel_force[p];
      const Vec3 Cp = s.loads.panel_moment0[p] - cen.cross(Fp);
      for (std::size_t q : corner) {
        F[q] += 0.25 * Fp;
        C[q] += 0.25 * Cp;
      }
    }
    if (excite) F[n_aero] = Vec3(0.0, 0.0, impulse(t));
    return beam_loads(f_all, F, C);
  };
  // rotor loads at the hubs for hub frames f (beam nodes first), from the rotor checkpoints
  const Vec3 V_inf = o.freestream_G;
  std::vector<aero::RotorLoads> rotor_now(rotors.size());
  auto rotor_step = [&](const std::vector<aero::RotorState>& chk, const std::vector<NodeFrame>& f,
                        std::vector<aero::RotorState>& out, std::vector<aero::RotorLoads>& loads) {
    out = chk;
    loads.resize(rotors.size());
    for (std::size_t i = 0; i < rotors.size(); ++i) {
      const aero::RotorInputs in = hub_rotor_inputs(f[nb + i], V_inf, rotor_omega[i], o.density, collective[i]);
      try {
        loads[i] = aero::step_rotor(rotors[i], out[i], in, dt);
      } catch (const std::exception& e) {  // a non-finite inflow or angle of attack (polar lookup)
        throw aero::NonFiniteError(fmt::format("blade elements of propeller {}: {}", i, e.what()));
      }
      if (!loads[i].force_G.allFinite() || !loads[i].moment_G.allFinite())
        throw aero::NonFiniteError(fmt::format("the loads of propeller {} became non-finite", i));
    }
  };
  auto add_rotor = [&](std::vector<multibody::MarkerLoad>& loads, const std::vector<aero::RotorLoads>& a,
                       const std::vector<aero::RotorLoads>& b) {
    for (std::size_t i = 0; i < rotors.size(); ++i) {
      auto& L = loads[static_cast<std::size_t>(node_marker[nb + i])];
      L.F_G += 0.5 * (a[i].force_G + b[i].force_G);
      L.M_G += 0.5 * (a[i].moment_G + b[i].moment_G);
    }
  };
  // fully_coupled: the hub pose of propeller i in frame h; the wing's vorticity as the propellers
  // see it (from a frozen copy of a wing state); the propellers' as the wing sees it
  auto rotor_pose = [&](std::size_t i, const NodeFrame& h) { return hub_rotor_pose(h, rotor_omega[i], collective[i]); };
  auto wing_field = [&](const aero::UvlmState& s) { return ia.wing_field(s); };
  auto rotors_field = [&](const std::vector<aero::RotorWakeState>& s, std::size_t skip) { return ia.rotors_field(s, skip); };
  auto lines_step = [&](const std::vector<aero::RotorWakeState>& chk, const std::vector<NodeFrame>& f,
                        const std::shared_ptr<const aero::ExternalField>& wing_n,
                        const std::vector<aero::ConvectedRotorWake>& convected,
                        std::vector<aero::RotorWakeState>& out, std::vector<aero::RotorLoads>& loads) {
    std::vector<aero::RotorPose> poses;
    for (std::size_t i = 0; i < ll.size(); ++i) poses.push_back(rotor_pose(i, f[nb + i]));
    ia.step_rotors(chk, poses, wing_n, out, &convected);
    loads.resize(ll.size());
    for (std::size_t i = 0; i < ll.size(); ++i) loads[i] = out[i].loads;
  };
  // fully_coupled: trim with the wing present, from the blade-element collectives
  std::optional<LinesTrim> lines_trim;
  if (lines && c.text("trim.condition") != "none") {
    std::vector<aero::RotorPose> poses;
    for (std::size_t i = 0; i < ll.size(); ++i) poses.push_back(rotor_pose(i, rest[nb + i]));
    auto tt = clock::now();
    lines_trim = trim_lines(c, ia, poses, st.quiet);
    collective = lines_trim->collective;
    t_trim = since(tt);
  }
  auto average = [](const std::vector<multibody::MarkerLoad>& a, const std::vector<multibody::MarkerLoad>& b) {
    std::vector<multibody::MarkerLoad> m(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      m[i].F_G = 0.5 * (a[i].F_G + b[i].F_G);
      m[i].M_G = 0.5 * (a[i].M_G + b[i].M_G);
    }
    return m;
  };
  // residual scaling: lengths
  auto scaled = [&](const Eigen::VectorXd& z) {
    Eigen::VectorXd s = z;
    for (Eigen::Index k = 0; k < z.size() / 12; ++k) {
      s.segment<3>(12 * k + 3) *= chord;
      s.segment<3>(12 * k + 6) *= dt;
      s.segment<3>(12 * k + 9) *= dt * chord;
    }
    return s;
  };
  const Eigen::VectorXd z_rest = pack_frames(rest, rest);

  // --- outputs
  const std::filesystem::path dir = c.text("output.dir");
  const Vec3 eD = o.freestream_G.normalized(), eL = eD.cross(Vec3::UnitY()).normalized();
  std::ostringstream hist;
  hist << "time_s,tip_heave_m,tip_pitch_rad,lift_N,drag_N,excitation_N,particles,coupling_iterations,"
          "coupling_residual";
  for (std::size_t i = 0; i < pylons.size(); ++i)
    hist << (i == 0 ? std::string(",pylon_pitch_rad,pylon_yaw_rad") : fmt::format(",pylon{}_pitch_rad,pylon{}_yaw_rad", i, i));
  for (std::size_t i = 0; i < rotors.size(); ++i)
    hist << (i == 0 ? std::string(",thrust_N,torque_Nm") : fmt::format(",thrust{}_N,torque{}_Nm", i, i));
  for (std::size_t i = 0; i < pylons.size(); ++i)
    hist << (i == 0 ? std::string(",hub_pitch_rad,hub_yaw_rad") : fmt::format(",hub{}_pitch_rad,hub{}_yaw_rad", i, i));
  hist << "\n";
  std::size_t propeller_wake_particles = 0;  // interaction_paths other than both: the propellers' own wakes
  double propeller_wake_stretch = 1.0;       // and their largest particle stretch
  auto record = [&](double t, const std::vector<NodeFrame>& f, const aero::UvlmState& s, int it, double res) {
    const NodeFrame& tip = f[nb - 1];
    const Vec3 rot = rotation_vector(tip.R * rest[nb - 1].R.transpose());
    hist << num(t) << ',' << num(tip.p.z() - rest[nb - 1].p.z()) << ',' << num(rot.y()) << ','
         << num(s.loads.force.dot(eL)) << ',' << num(s.loads.force.dot(eD)) << ',' << num(impulse(t)) << ','
         << s.particles.size() + propeller_wake_particles << ',' << it << ',' << num(res);
    // pylon angles: the hub's rotation relative to its wing node (pitch about +y, yaw nose
    // toward +y = about -z)
    for (const auto& pr : pylons) {
      const Eigen::Matrix3d Rrel = f[static_cast<std::size_t>(pr.node)].R.transpose() * structure.marker(pr.hub).R_GM * pr.R0.transpose();
      const Vec3 r = rotation_vector(Rrel);
      hist << ',' << num(r.y()) << ',' << num(-r.z());
    }
    for (const auto& rl : rotor_now) hist << ',' << num(rl.thrust) << ',' << num(rl.torque);
    // the hub's attitude in the global frame, from rest (the wing's motion and the pylon's): its
    // orbit gives the whirl sense of a mode (swirl sweep)
    for (const auto& pr : pylons) {
      const Vec3 r = rotation_vector(structure.marker(pr.hub).R_GM * pr.Rhub0.transpose());
      hist << ',' << num(r.y()) << ',' << num(-r.z());
    }
    hist << '\n';
  };
  const Acceleration scheme = parse_acceleration(c.text("coupling.acceleration"));
  const double tol = c.real("coupling.tolerance");
  const int max_it = static_cast<int>(c.integer("coupling.max_iterations"));
  long total_iterations = 0;
  int worst_iterations = 0;
  auto write_all = [&](const aero::UvlmState& s, const std::string& status, long done) {
    output::write_file_atomic(dir / "history.csv", hist.str());
    std::ostringstream l;
    l << "y_m,chord_m,width_m,lift_per_span_N_per_m,drag_per_span_N_per_m\n";
    for (const auto& sl : aero_model.strip_loads(s.loads))
      l << num(sl.y) << ',' << num(sl.chord) << ',' << num(sl.width) << ',' << num(sl.force_per_span.dot(eL)) << ','
        << num(sl.force_per_span.dot(eD)) << '\n';
    output::write_file_atomic(dir / "loads.csv", l.str());
    output::RunInfo info;
    info.command_line = st.command_line;
    info.wall_time_s = since(wall0);
    info.extra["status"] = status;
    if (const std::string v = wing_vtk_note(c.integer("output.vtk_every"), true, c.count("propellers"), c.text("interaction"));
        !v.empty())
      info.extra["vtk"] = v;
    info.extra["steps"] = done;
    info.extra["particles"] = s.particles.size() + propeller_wake_particles;
    info.extra["particle_stretch_max"] = std::max(aero::max_stretch(s.particles), propeller_wake_stretch);
    info.extra["coupling"] = {{"acceleration", c.text("coupling.acceleration")},
                              {"predictor", c.text("coupling.predictor")},
                              {"reuse", c.integer("coupling.reuse")},
                              {"mean_iterations", done > 0 ? double(total_iterations) / double(done) : 0.0},
                              {"max_iterations_in_a_step", worst_iterations}};
    info.extra["structure_substeps_per_step"] = structure_model->substeps(dt);
    info.extra["aerodynamics"] = model_name(aero_model);
    info.extra["wake_panel_rows"] = aero_model.wake_panel_rows();
    if constexpr (std::is_same_v<std::decay_t<decltype(aero_model)>, aero::PanelModel>)
      info.extra["surface_panel_factorisations"] = s.panel_factorisations;  // the rest: refinement (panels.hpp)
    if (!rotors.empty()) {
      info.extra["propellers"] = nlohmann::json::array();
      for (std::size_t i = 0; i < rotors.size(); ++i)
        info.extra["propellers"].push_back({{"model", lines ? lines_model(c.text("interaction_paths"))
                                                            : "blade elements with Pitt-Peters 3-state inflow (hybrid)"},
                                            {"trim_method", c.text("trim.condition") == "none" ? "none: the case's collective"
                                                            : lines ? "lifting lines with the rigid wing present"
                                                                    : "blade elements with Pitt-Peters inflow, isolated propeller"},
                                            {"collective_deg", collective[i] * 180.0 / std::numbers::pi},
                                            {"trim", c.text("trim.condition")}});
    }
    info.extra["time_breakdown_s"] = {{"aerodynamics", t_aero},
                                      {"wake_convection", t_wake},
                                      {"wing_solve_and_loads", t_wing},
                                      {"propellers", t_props},
                                      {"structure", t_struct},
                                      {"trim", t_trim}};
    if (lines_trim) info.extra["fully_coupled_trim"] = {{"revolutions", lines_trim->revolutions}, {"history", lines_trim->log}};
    info.extra["fast_summation"] = fast_summation_facts(aero_model.evaluator());
    output::write_run_json(dir, c, info);
  };

  // --- march
  aero::UvlmState aero_state = aero_model.start(aero::FrameMotion{}, 0.0);
  std::vector<NodeFrame> f_now = rest, f_prev = rest;
  std::vector<multibody::MarkerLoad> loads_now = node_loads(aero_state, f_now, 0.0);
  std::vector<multibody::MarkerLoad> loads_prev;  // the step before (the structure predictor)
  std::vector<NodeFrame> f_loads_now = f_now;      // the frames loads_now was transferred with
  std::vector<aero::RotorLoads> rotor_prev;
  std::vector<aero::RotorWakeState> ll_state;
  if (lines) {
    // the propellers start in the wing's field, then the wing once more in theirs
    const auto wf = wing_field(aero_state);
    for (std::size_t i = 0; i < ll.size(); ++i) ll_state.push_back(ll[i]->start(rotor_pose(i, rest[nb + i]), 0.0, 0.0, wf));
    aero_state = aero_model.start(aero::FrameMotion{}, 0.0, rotors_field(ll_state, ll.size()));
    loads_now = node_loads(aero_state, f_now, 0.0);
    for (std::size_t i = 0; i < ll.size(); ++i) rotor_now[i] = ll_state[i].loads;
  } else {
    for (std::size_t i = 0; i < rotors.size(); ++i) {
      aero::RotorInputs in;
      in.freestream_G = V_inf;
      in.omega = rotor_omega[i];
      in.density = o.density;
      in.collective = collective[i];
      rotor_now[i] = aero::calc_rotor_loads(rotors[i], rotor_state[i], in);
    }
  }
  output::clear_vtk_snapshots(dir);  // an earlier run's snapshots would join this run's series
  record(0.0, f_now, aero_state, 0, 0.0);
  const long vtk_every = c.integer("output.vtk_every");
  // the structure as drawn: beam nodes, and each pylon from its pivot (hub_ahead behind the hub
  // centre along the hub's axis) to its hub
  auto structure_snapshot = [&](const std::vector<NodeFrame>& f) {
    output::StructureSnapshot sn;
    for (std::size_t k = 0; k < nb; ++k) {
      sn.beam.push_back(f[k].p);
      sn.beam_rest.push_back(rest[k].p);
    }
    for (std::size_t i = 0; i < pylons.size(); ++i) {
      const double a = c.real(fmt::format("propellers.{}.hub_ahead", i));
      const multibody::MarkerState h = structure.marker(pylons[i].hub);
      sn.add_pylon(h.p_G, h.R_GM, pylons[i].hub_rest, pylons[i].Rhub0, a);
    }
    return sn;
  };
  auto write_structure_and_propellers_vtk = [&](long step, double t) {
    output::write_vtk(dir, structure_snapshot(f_now), step, t);
    for (std::size_t i = 0; i < ll_state.size(); ++i)
      output::write_vtk(dir, *ll[i], ll_state[i], fmt::format("propeller{}_", i), step);
    if (!lines)
      for (std::size_t i = 0; i < rotors.size(); ++i)
        output::write_vtk(dir, rotors[i], rotor_state[i], rotor_now[i], {f_now[nb + i].p, f_now[nb + i].R, collective[i]},
                          fmt::format("propeller{}_", i), step, t);
  };
  if (vtk_every > 0) {
    output::write_vtk(dir, aero_state, grid.nc, grid.ns);
    write_structure_and_propellers_vtk(0, 0.0);
  }
  Accelerator acc(scheme, c.real("coupling.relaxation"), static_cast<int>(c.integer("coupling.reuse")));
  const bool predict_structure = c.text("coupling.predictor") == "structure";
  auto last_print = clock::now();
  for (long n = 0; n < steps; ++n) {
    const double t1 = static_cast<double>(n + 1) * dt;
    // fully_coupled: the wing's wake moves in the propellers' field at t_n
    if (lines) aero_state.external = rotors_field(ll_state, ll.size());
    const aero::UvlmState aero_chk = aero_state;
    std::shared_ptr<const aero::ExternalField> wing_n;
    std::vector<aero::RotorWakeState> ll_trial;
    if (lines) wing_n = wing_field(aero_chk);
    const multibody::StructureState struct_chk = structure.checkpoint();
    const std::vector<aero::RotorState> rotor_chk = rotor_state;
    std::vector<aero::RotorState> rotor_trial;
    std::vector<aero::RotorLoads> rotor_new;
    Eigen::VectorXd x = 2.0 * pack_frames(f_now, rest) - pack_frames(f_prev, rest);
    if (n == 0) x = pack_frames(f_now, rest);
    if (predict_structure && n >= 1) {
      // the structure stepped under the loads at t_n+1 extrapolated linearly from t_n and t_n-1
      // (aerodynamic, excitation and propeller loads alike): its node frames start the iterations
      std::vector<multibody::MarkerLoad> l_pred(loads_now.size());
      for (std::size_t k = 0; k < l_pred.size(); ++k) {
        l_pred[k].F_G = 2.0 * loads_now[k].F_G - loads_prev[k].F_G;
        l_pred[k].M_G = 2.0 * loads_now[k].M_G - loads_prev[k].M_G;
      }
      std::vector<aero::RotorLoads> r_pred = rotor_now;
      for (std::size_t i = 0; i < r_pred.size(); ++i) {
        r_pred[i].force_G = 2.0 * rotor_now[i].force_G - rotor_prev[i].force_G;
        r_pred[i].moment_G = 2.0 * rotor_now[i].moment_G - rotor_prev[i].moment_G;
      }
      std::vector<multibody::MarkerLoad> predicted = average(loads_now, l_pred);
      add_rotor(predicted, rotor_now, r_pred);
      structure.restore(struct_chk);
      structure.set_loads(predicted);
      const auto tp = clock::now();
      structure.step(dt);
      t_struct += since(tp);
      x = pack_frames(frames(), rest);
      if (!x.allFinite()) x = 2.0 * pack_frames(f_now, rest) - pack_frames(f_prev, rest);
    }
    // the wake's convection over this step depends on t_n alone: once for all sub-iterations
    auto tc = clock::now();
    std::optional<aero::ConvectedWake> wake;
    try {
      wake.emplace(aero_model.convect_wake(aero_chk));
    } catch (const aero::NonFiniteError& e) {
      write_all(aero_chk, fmt::format("stopped: {}", aero::failure_kind(e, "non-finite aerodynamics")), n);
      throw RunError(fmt::format("{} (coupled step {}, t = {} s); the output of the last good step is in {}",
                                 e.what(), n + 1, t1, dir.string()));
    }
    t_wake += since(tc);
    // so does the propellers' (their wakes in the wing's field at t_n and, with paths both, each other's)
    std::vector<aero::ConvectedRotorWake> ll_wakes;
    if (lines) {
      const auto tp = clock::now();
      try {
        ll_wakes = ia.convect_rotors(ll_state, wing_n);
      } catch (const aero::NonFiniteError& e) {  // their own wakes (interaction_paths other than both)
        write_all(aero_chk, fmt::format("stopped: {}", aero::failure_kind(e, "non-finite propeller wake")), n);
        throw RunError(fmt::format("propeller lifting lines: {} (coupled step {}, t = {} s); the output of the last "
                                   "good step is in {}", e.what(), n + 1, t1, dir.string()));
      } catch (const std::runtime_error& e) {
        write_all(aero_chk, "stopped: propeller lifting lines failed", n);
        throw RunError(fmt::format("propeller lifting lines: {} (coupled step {}, t = {} s); the output of the last "
                                   "good step is in {}", e.what(), n + 1, t1, dir.string()));
      }
      t_props += since(tp);
    }
    acc.begin_step();
    int it = 0;
    double res = 0;
    std::vector<NodeFrame> f_new, f_loads_new;
    std::vector<multibody::MarkerLoad> loads_new;
    while (true) {
      ++it;
      const std::vector<NodeFrame> f_guess = unpack_frames(x, rest);
      f_loads_new = f_guess;
      std::vector<Vec3> xa, va;
      transfer.motion(f_guess, xa, va);
      xa.resize(n_aero);
      va.resize(n_aero);
      auto ta = clock::now();
      if (lines) {
        // the propellers first (in the wing's field at t_n), then the wing in theirs at t_n+1
        try {
          lines_step(ll_state, f_guess, wing_n, ll_wakes, ll_trial, rotor_new);
        } catch (const std::runtime_error& e) {
          write_all(aero_chk, "stopped: propeller lifting lines failed", n);
          throw RunError(fmt::format("propeller lifting lines: {} (coupled step {}, t = {} s, coupling iteration {}); "
                                     "the output of the last good step is in {}", e.what(), n + 1, t1, it, dir.string()));
        }
      }
      if (lines) t_props += since(ta);
      const auto tw = clock::now();
      {
        // surface panels: a factorisation made in an earlier iteration is a cache, not part of
        // the state at t_n, and serves this one (panels.hpp, keep_factorisation)
        auto factor = aero_state.panel_factor;
        const long factorised = aero_state.panel_factorisations;
        aero_state = aero_chk;
        if (factorised > aero_state.panel_factorisations) {
          aero_state.panel_factor = std::move(factor);
          aero_state.panel_factorisations = factorised;
        }
      }
      if (lines) aero_state.external = rotors_field(ll_trial, ll.size());
      try {
        aero_model.advance(aero_state, xa, va, *wake);
      } catch (const aero::NonFiniteError& e) {
        write_all(aero_chk, "stopped: non-finite aerodynamics", n);
        throw RunError(fmt::format("{} (coupled step {}, t = {} s, coupling iteration {}); the output of the last "
                                   "good step is in {}", e.what(), n + 1, t1, it, dir.string()));
      } catch (const aero::ConvergenceError& e) {
        write_all(aero_chk, "stopped: aerodynamic solver did not converge", n);
        throw RunError(fmt::format("{} (coupled step {}, t = {} s, coupling iteration {}); the output of the last "
                                   "good step is in {}", e.what(), n + 1, t1, it, dir.string()));
      } catch (const aero::CapacityError& e) {
        write_all(aero_chk, "stopped: particle capacity", n);
        throw RunError(fmt::format("{} at step {} (t = {} s)", e.what(), n + 1, t1));
      }
      t_wing += since(tw);
      loads_new = node_loads(aero_state, f_guess, t1);
      const auto th = clock::now();
      if (hybrid) try {
        rotor_step(rotor_chk, f_guess, rotor_trial, rotor_new);
      } catch (const aero::NonFiniteError& e) {
        write_all(aero_chk, "stopped: non-finite propeller loads", n);
        throw RunError(fmt::format("{} at step {} (t = {} s, coupling iteration {}); the output of the last good "
                                   "step is in {}", e.what(), n + 1, t1, it, dir.string()));
      }
      if (hybrid) t_props += since(th);
      t_aero = t_wake + t_props + t_wing;
      std::vector<multibody::MarkerLoad> step_loads = average(loads_now, loads_new);
      if (excite) {
        // the excitation by its exact mean over the step, not the mean of its end samples
        const double t0s = static_cast<double>(n) * dt, mean = blended_impulse_mean(t0s, t1, F0, t0_imp, T_imp);
        const double d0 = mean - impulse(t0s), d1 = mean - impulse(t1);
        if (d0 != 0.0 || d1 != 0.0) {
          // each half in the frames its end sample was transferred with, so the sample cancels exactly
          const auto e0 = excitation_loads(f_loads_now, 0.5 * d0), e1 = excitation_loads(f_guess, 0.5 * d1);
          for (std::size_t k = 0; k < step_loads.size(); ++k) {
            step_loads[k].F_G += e0[k].F_G + e1[k].F_G;
            step_loads[k].M_G += e0[k].M_G + e1[k].M_G;
          }
        }
      }
      add_rotor(step_loads, rotor_now, rotor_new);
      structure.restore(struct_chk);
      structure.set_loads(step_loads);
      auto ts = clock::now();
      structure.step(dt);
      t_struct += since(ts);
      f_new = frames();
      const Eigen::VectorXd Hx = pack_frames(f_new, rest);
      if (!Hx.allFinite()) {
        write_all(aero_chk, "stopped: non-finite structure", n);
        throw RunError(fmt::format("the structure became non-finite at step {} (t = {} s, coupling iteration {}); "
                                   "the output of the last good step is in {}", n + 1, t1, it, dir.string()));
      }
      const double scale = std::max(scaled(Hx - z_rest).norm(), 1e-9 * chord);
      res = scaled(Hx - x).norm() / scale;
      if (res <= tol) break;
      if (it >= max_it) {
        write_all(aero_chk, "stopped: coupling did not converge", n);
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
    loads_prev = loads_now;
    rotor_prev = rotor_now;
    loads_now = loads_new;
    f_loads_now = f_loads_new;
    rotor_state = rotor_trial;
    rotor_now = rotor_new;
    if (lines) {
      // the propellers' new particles join the wing's wake: one particle wake
      try {
        ia.absorb(aero_state, ll_trial);
      } catch (const aero::CapacityError& e) {
        write_all(aero_chk, "stopped: particle capacity", n);
        throw RunError(fmt::format("{} at step {} (t = {} s)", e.what(), n + 1, t1));
      }
      ll_state = std::move(ll_trial);
      propeller_wake_particles = ia.own_wake_particles(ll_state);
      propeller_wake_stretch = ia.own_wake_stretch(ll_state);
    }
    record(t1, f_now, aero_state, it, res);
    if (vtk_every > 0 && (n + 1) % vtk_every == 0) {
      output::write_vtk(dir, aero_state, grid.nc, grid.ns);
      write_structure_and_propellers_vtk(n + 1, t1);
    }
    if (!st.quiet && (since(last_print) > 1.0 || n + 1 == steps)) {
      last_print = clock::now();
      const double el = since(wall0), frac = double(n + 1) / double(steps);
      std::cerr << fmt::format("step {}/{}  t = {:.4g} s  particles {}  coupling iterations {} (mean {:.2f})  "
                               "elapsed {:.1f} s  remaining ~{:.0f} s\n",
                               n + 1, steps, t1, aero_state.particles.size(), it,
                               double(total_iterations) / double(n + 1), el, el * (1.0 / frac - 1.0));
    }
  }
  write_all(aero_state, "completed", steps);
  swirl::report_fast_check(aero_model.evaluator(), st.quiet);
  if (!st.quiet)
    std::cerr << fmt::format("done: {} steps, {} particles, {:.2f} coupling iterations per step, wall {:.1f} s "
                             "(aerodynamics {:.1f} s: wake convection {:.1f} s, wing {:.1f} s, propellers {:.1f} s; "
                             "structure {:.1f} s)\n", steps, aero_state.particles.size(),
                             double(total_iterations) / double(steps), since(wall0), t_aero, t_wake, t_wing, t_props,
                             t_struct);
  return 0;
}

}  // namespace

int run_coupled(const caseio::Case& c, const CoupledRunSettings& st) {
  const auto wall0 = std::chrono::steady_clock::now();
  check_run(c);
  const aero::WingSpec spec = wing_spec(c);
  const aero::SurfaceGrid grid = wing_grid(c, spec);
  const aero::UvlmOptions o = fully_coupled_options(c, spec);
  if (c.text("wing.aero_mesh.model") == "panel")
    return run_coupled_with(c, st, wall0, grid, o, panel_model(c, grid, o));
  return run_coupled_with(c, st, wall0, grid, o, uvlm_model(c, grid, o));
}

}  // namespace swirl::coupling
