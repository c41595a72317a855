// `swirl trim` with interaction: fully_coupled, and the wing options of fully coupled runs.
#include "swirl/coupling/coupled_run.hpp"
#include "fully_coupled.hpp"

#include "swirl/coupling/output.hpp"
#include "swirl/coupling/propeller_run.hpp"
#include "swirl/coupling/trim_command.hpp"

#include <chrono>
#include <filesystem>

namespace swirl::coupling {

namespace {

// The steady BEM trim (swirl, Prandtl losses) of propeller i alone: the lifting lines' reference
// in axial flow, at the free stream's axial component U cos(alpha), as `swirl trim`'s bem_* (the
// hybrid trim) takes it.
aero::TrimResult steady_bem_trim(const caseio::Case& c, std::size_t i, const aero::Rotor& rotor) {
  aero::TrimTarget target;
  if (c.text("trim.condition") == "thrusting") {
    target.kind = aero::TrimTarget::Kind::thrust;
    target.thrust = c.real("trim.thrust");
  }
  try {
    return aero::trim_collective_bem(rotor, freestream(c, c.real("flow.speed")).x(),
                                     c.real(fmt::format("propellers.{}.rpm", i)) * 2 * std::numbers::pi / 60.0,
                                     c.real("flow.density"), target);
  } catch (const std::runtime_error& e) {
    trim_failed(c, i, c.real("flow.speed"), e);
  }
}

// trim.json of a lifting-line trim: the trimmed collectives beside the blade elements' (bem_col)
// and the steady BEM's, printed as well (`where` says with what present).
void write_lines_trim(const caseio::Case& c, const std::string& command_line,
                      std::chrono::steady_clock::time_point wall0, const std::string& method, const std::string& where,
                      const LinesTrim& tr, const std::vector<aero::RotorPose>& poses, const std::vector<double>& bem_col,
                      const std::vector<aero::TrimResult>& steady) {
  const double deg = 180.0 / std::numbers::pi;
  nlohmann::json out;
  out["condition"] = c.text("trim.condition");
  out["speed_mps"] = c.real("flow.speed");
  out["density_kg_m3"] = c.real("flow.density");
  out["method"] = method;
  out["revolutions"] = tr.revolutions;
  out["propellers"] = nlohmann::json::array();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    out["propellers"].push_back({{"propeller", i},
                                 {"collective_deg", tr.collective[i] * deg},
                                 {"thrust_N", tr.thrust[i]},
                                 {"torque_Nm", tr.torque[i]},
                                 {"power_W", tr.torque[i] * poses[i].omega},
                                 {"blade_element_collective_deg", bem_col[i] * deg},
                                 {"steady_bem_collective_deg", steady[i].collective * deg},
                                 {"steady_bem_thrust_N", steady[i].thrust},
                                 {"steady_bem_torque_Nm", steady[i].torque}});
    fmt::print("propeller {}: {} at {} m/s {}: collective {:.3f} deg at 0.75 R (thrust {:.1f} N, "
               "torque {:.3f} N m, {} revolutions); blade elements with Pitt-Peters inflow, isolated: {:.3f} deg\n",
               i, c.text("trim.condition"), c.real("flow.speed"), where, tr.collective[i] * deg, tr.thrust[i],
               tr.torque[i], tr.revolutions, bem_col[i] * deg);
  }
  out["history"] = tr.log;
  write_trim_outputs(c, out, command_line, wall0);
}

template <class Model>
int trim_with(const caseio::Case& c, const std::string& command_line, bool quiet,
              std::chrono::steady_clock::time_point wall0, const aero::SurfaceGrid& grid, const aero::UvlmOptions& o,
              const Model& wing) {
  const Interaction<Model> ia{wing, lifting_line_rotors(c, o, grid.symmetric, fully_coupled_steps(c)), o.freestream_G,
                              c.text("interaction_paths")};
  const std::vector<NodeFrame> hubs = rest_hubs(c);
  std::vector<aero::RotorPose> poses;
  std::vector<double> bem_col;
  std::vector<aero::TrimResult> steady;
  for (std::size_t i = 0; i < ia.ll.size(); ++i) {
    aero::RotorState bem;
    bem_col.push_back(trimmed_collective(c, i, ia.ll[i]->rotor(), bem));
    steady.push_back(steady_bem_trim(c, i, ia.ll[i]->rotor()));
    aero::RotorPose p;
    p.hub_G = hubs[i].p;
    p.R_GH = hubs[i].R;
    p.omega = c.real(fmt::format("propellers.{}.rpm", i)) * 2 * std::numbers::pi / 60.0;
    p.collective = bem_col.back();
    poses.push_back(p);
  }
  const LinesTrim tr = trim_lines(c, ia, poses, quiet);
  const std::string method =
      fmt::format("lifting lines in the particle wake of the rigid wing ({}), means over whole revolutions{}",
                  model_name(wing), ia.paths == "both" ? std::string() : fmt::format(" (interaction_paths: {})", ia.paths));
  write_lines_trim(c, command_line, wall0, method, "with the wing present", tr, poses, bem_col, steady);
  return 0;
}

}  // namespace

int run_trim_fully_coupled(const caseio::Case& c, const std::string& command_line, bool quiet) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (!c.has("wing")) {
    // an isolated propeller: its lifting lines in their own particle wake, on the case's hub
    const auto rotor = std::make_shared<const aero::Rotor>(rotor_from_case(c, 0));
    aero::RotorState bem;
    const double collective = trimmed_collective(c, 0, *rotor, bem);
    const double omega = c.real("propellers.0.rpm") * 2 * std::numbers::pi / 60.0;
    const long steps = trim_revolutions * trim_steps_per_revolution(omega, c.real("time.dt"));
    const IsolatedLines setting = isolated_lines(c, *rotor, collective, steps);
    const aero::RotorPose& pose = setting.pose;
    const aero::LiftingLineRotor m(rotor, setting.options, induced_evaluator(c));
    const aero::TrimResult steady = steady_bem_trim(c, 0, *rotor);  // before the long part: it can fail
    const LinesTrim tr = trim_isolated_lines(c, m, pose, quiet);
    write_lines_trim(c, command_line, wall0,
                     "lifting lines with their free vortex-particle wake, isolated propeller, means over whole revolutions",
                     "alone", tr, {pose}, {pose.collective}, {steady});
    return 0;
  }
  const aero::WingSpec spec = wing_spec(c);
  const aero::SurfaceGrid grid = wing_grid(c, spec);
  const aero::UvlmOptions o = fully_coupled_options(c, spec);
  if (c.text("wing.aero_mesh.model") == "panel")
    return trim_with(c, command_line, quiet, wall0, grid, o, panel_model(c, grid, o));
  return trim_with(c, command_line, quiet, wall0, grid, o, uvlm_model(c, grid, o));
}


long fully_coupled_steps(const caseio::Case& c) {
  long steps = step_count(c);
  double omega_min = 1e300;
  for (std::size_t i = 0; i < c.count("propellers"); ++i)
    omega_min = std::min(omega_min, c.real(fmt::format("propellers.{}.rpm", i)) * 2 * std::numbers::pi / 60.0);
  if (omega_min > 0 && omega_min < 1e300 && c.text("trim.condition") != "none")
    steps = std::max(steps, trim_revolutions * trim_steps_per_revolution(omega_min, c.real("time.dt")));
  return steps;
}

aero::UvlmOptions fully_coupled_options(const caseio::Case& c, const aero::WingSpec& spec) {
  if (c.text("interaction") != "fully_coupled") return uvlm_options(c, step_count(c), spec.spanwise);
  // the propellers' particles join the wing's wake, in the run and in the trim before it
  const long steps = fully_coupled_steps(c);
  aero::UvlmOptions o = uvlm_options(c, steps, spec.spanwise);
  for (std::size_t i = 0; i < c.count("propellers"); ++i) {
    const aero::Rotor r = rotor_from_case(c, i);
    o.particle_capacity += static_cast<std::size_t>(steps + 1) * static_cast<std::size_t>(r.blades() * (r.spec().radial_elements + 2));
  }
  return o;
}


}  // namespace swirl::coupling
