#include "swirl/coupling/trim_command.hpp"

#include "swirl/aero/polar.hpp"
#include "swirl/aero/rotor.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/coupled_run.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/output.hpp"
#include "swirl/coupling/run_check.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>

namespace swirl::coupling {

std::string trim_missing(const caseio::Case& c) {
  if (c.text("interaction") == "fully_coupled" && !c.has("wing") && c.count("propellers") != 1)
    return fmt::format("one propeller without a wing for a lifting-line trim (this case has {}; isolated "
                       "propellers do not see each other's wakes)", c.count("propellers"));
  return "";
}

std::shared_ptr<const aero::Polar> shipped_polar(const caseio::Case& c, const std::string& key) {
  std::string name;
  for (char ch : c.text(key)) name += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (name != "NACA0012")
    c.fail(key, fmt::format("no polar table ships for '{}' (only NACA0012 so far)", c.text(key)));
  try {
    return std::make_shared<const aero::Polar>(aero::Polar::read_csv(aero::shipped_naca0012_polar_path()));
  } catch (const std::exception& e) {
    throw RunError(fmt::format("cannot read the shipped NACA 0012 polar: {}", e.what()));
  }
}

namespace {


// A thrust the blade elements cannot give is bad input: the largest steady BEM thrust over the
// collectives from the inflow angle at 0.75 R to 30 deg above it (past stall of the shipped
// polar) is compared with the target before any trim starts.

}  // namespace

void check_thrust_reachable(const caseio::Case& c, const aero::Rotor& rotor, double U, double omega, double rho) {
  if (c.text("trim.condition") != "thrusting") return;
  const double phi = std::atan2(U, omega * 0.75 * rotor.radius());
  double tmax = -1e300;
  for (int k = 0; k <= 30; ++k) {
    try {
      tmax = std::max(tmax, aero::solve_bem(rotor, U, omega, rho, phi + k * std::numbers::pi / 180.0).thrust);
    } catch (const std::runtime_error&) {
      // outside the momentum region at this collective: no thrust figure there
    }
  }
  if (tmax < c.real("trim.thrust"))
    c.fail("trim.thrust", fmt::format("{} N is out of reach at {} m/s and {} rpm: the blade elements give at most "
                                      "{:.0f} N (steady BEM, collectives up to 30 deg above the inflow angle)",
                                      c.real("trim.thrust"), U, omega * 60 / (2 * std::numbers::pi), tmax));
}

aero::Rotor rotor_from_case(const caseio::Case& c, std::size_t i) {
  const std::string p = fmt::format("propellers.{}", i);
  aero::RotorSpec s;
  s.blades = static_cast<int>(c.integer(p + ".blades"));
  s.radius = c.real(p + ".radius");
  s.hub_radius = c.real(p + ".hub_radius");
  for (const auto& r : c.table(p + ".chord")) {
    s.chord_r_over_R.push_back(r[0]);
    s.chord_m.push_back(r[1]);
  }
  for (const auto& r : c.table(p + ".twist")) {
    s.twist_r_over_R.push_back(r[0]);
    s.twist_rad.push_back(r[1] * std::numbers::pi / 180.0);
  }
  s.rotation = c.text(p + ".rotation") == "clockwise" ? aero::RotationSense::clockwise
                                                       : aero::RotationSense::counterclockwise;
  s.radial_elements = static_cast<int>(c.integer(p + ".aero_mesh.radial"));
  s.tip_loss = c.boolean(p + ".blade_elements.tip_loss");
  s.swirl = c.boolean(p + ".blade_elements.swirl");
  try {
    return aero::Rotor(s, shipped_polar(c, p + ".airfoil"));
  } catch (const std::invalid_argument& e) {
    c.fail(p, e.what());
  }
}

namespace {

double trimmed_in(const caseio::Case& c, std::size_t i, const aero::Rotor& rotor, aero::RotorState& state,
                  const Eigen::Vector3d& freestream) {
  const double U = freestream.norm();
  const double rho = c.real("flow.density");
  const double omega = c.real(fmt::format("propellers.{}.rpm", i)) * 2 * std::numbers::pi / 60.0;
  aero::RotorInputs in;
  in.freestream_G = freestream;
  in.omega = omega;
  in.density = rho;
  const std::string cond = c.text("trim.condition");
  if (cond == "none") {
    in.collective = c.radians(fmt::format("propellers.{}.collective", i));
    aero::march_revolutions(rotor, state, in, 10, 72);
    return in.collective;
  }
  aero::TrimTarget target;
  if (cond == "thrusting") {
    target.kind = aero::TrimTarget::Kind::thrust;
    target.thrust = c.real("trim.thrust");
  }
  check_thrust_reachable(c, rotor, U, omega, rho);
  try {
    // steady BEM at the axial component starts the blade elements' trim in the whole inflow
    in.collective = aero::trim_collective_bem(rotor, in.freestream_G.x(), omega, rho, target).collective;
    return aero::trim_collective(rotor, state, in, target).collective;
  } catch (const std::runtime_error& e) {
    trim_failed(c, i, U, e);
  }
}

}  // namespace

double trimmed_collective(const caseio::Case& c, std::size_t i, const aero::Rotor& rotor, aero::RotorState& state) {
  return trimmed_in(c, i, rotor, state, freestream(c, c.real("flow.speed")));
}

double trimmed_collective_axial(const caseio::Case& c, std::size_t i, const aero::Rotor& rotor, aero::RotorState& state,
                                double U) {
  return trimmed_in(c, i, rotor, state, Eigen::Vector3d(U, 0.0, 0.0));
}

void trim_failed(const caseio::Case& c, std::size_t i, double U, const std::exception& e) {
  // out of reach only when the search saw every collective it walked through (or stopped where
  // the model has no solution); a model that failed on the way is a failure of the run
  if (dynamic_cast<const aero::TrimUnreachableError*>(&e) && c.text("trim.condition") == "thrusting")
    c.fail("trim.thrust", fmt::format("propeller {} at {} m/s: {}", i, U, e.what()));
  throw RunError(fmt::format("trim of propeller {} at {} m/s did not converge: {}", i, U, e.what()));
}

int run_trim(const caseio::Case& c, const std::string& command_line, bool quiet) {
  const auto wall0 = std::chrono::steady_clock::now();
  check_trim(c);  // what swirl check --for trim asks too
  const std::string cond = c.text("trim.condition");
  const double U = c.real("flow.speed"), rho = c.real("flow.density");
  if (c.text("interaction") == "fully_coupled") return run_trim_fully_coupled(c, command_line, quiet);
  aero::TrimTarget target;
  if (cond == "thrusting") {
    target.kind = aero::TrimTarget::Kind::thrust;
    target.thrust = c.real("trim.thrust");
  }
  nlohmann::json out;
  out["condition"] = cond;
  out["speed_mps"] = U;
  out["alpha_deg"] = c.real("flow.alpha");
  out["density_kg_m3"] = rho;
  out["method"] = "blade elements with Pitt-Peters 3-state dynamic inflow in the free stream at flow.alpha, means "
                  "over whole revolutions; bem_*: steady BEM at the axial component U cos(alpha)";
  out["propellers"] = nlohmann::json::array();
  for (std::size_t i = 0; i < c.count("propellers"); ++i) {
    const aero::Rotor rotor = rotor_from_case(c, i);
    const double omega = c.real(fmt::format("propellers.{}.rpm", i)) * 2 * std::numbers::pi / 60.0;
    aero::TrimResult bem, pp;
    check_thrust_reachable(c, rotor, U, omega, rho);
    try {
      const Eigen::Vector3d V = freestream(c, U);
      bem = aero::trim_collective_bem(rotor, V.x(), omega, rho, target);
      aero::RotorState st;
      aero::RotorInputs in;
      in.freestream_G = V;
      in.omega = omega;
      in.density = rho;
      in.collective = bem.collective;
      pp = aero::trim_collective(rotor, st, in, target);
    } catch (const std::runtime_error& e) {
      trim_failed(c, i, U, e);
    }
    const double deg = 180.0 / std::numbers::pi;
    out["propellers"].push_back({{"propeller", i},
                                 {"collective_deg", pp.collective * deg},
                                 {"thrust_N", pp.thrust},
                                 {"torque_Nm", pp.torque},
                                 {"power_W", pp.power},
                                 {"bem_collective_deg", bem.collective * deg},
                                 {"bem_thrust_N", bem.thrust},
                                 {"bem_torque_Nm", bem.torque}});
    (void)quiet;  // the result is the command's output
    fmt::print("propeller {}: {} at {} m/s, {} rpm: collective {:.3f} deg at 0.75 R (thrust {:.1f} N, torque "
                 "{:.3f} N m); steady BEM with losses and swirl: {:.3f} deg\n",
                 i, cond, U, c.real(fmt::format("propellers.{}.rpm", i)), pp.collective * deg, pp.thrust, pp.torque,
                 bem.collective * deg);
  }
  write_trim_outputs(c, out, command_line, wall0);
  return 0;
}

void write_trim_outputs(const caseio::Case& c, const nlohmann::json& out, const std::string& command_line,
                        std::chrono::steady_clock::time_point wall0) {
  const std::filesystem::path dir = c.text("output.dir");
  output::write_file_atomic(dir / "trim.json", out.dump(2) + "\n");
  output::RunInfo info;
  info.command_line = command_line;
  info.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  info.extra["trim"] = out;
  output::write_run_json(dir, c, info);
}

}  // namespace swirl::coupling
