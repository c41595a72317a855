// Coupled time marching through the swirl program: equivalent paths, coupling convergence and
// failure reporting.
#include "cli_util.hpp"
#include "coupled_cases.hpp"

#include "swirl/aero/rotor_wake.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/trim_command.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace swirl_test;

namespace {
Output run_case(const fs::path& work, const std::string& name, const std::string& text, const std::string& extra = "") {
  const fs::path file = work / (name + ".yaml");
  std::ofstream(file) << text;
  return run_swirl("run " + quote(file.string()) + " -q --out " + quote((work / name).string()) + extra, work);
}
}  // namespace

TEST_CASE("a coupled run on a nearly rigid beam equals the aero-only run", "[regression]") {
  // the beam is 1e12 times stiffer and heavier than a light wing: its frequencies are those of
  // the light wing, its deflection under the aerodynamic loads 1e12 times smaller (~1e-15 m).
  // For the lattice and for surface panels (whose coupled run rebuilds the influence matrices
  // from the moving nodes each iteration, the aero-only run reuses the body frame's)
  for (const std::string model : {"vortex_lattice", "panel"}) {
    std::string wing = kWing;
    if (model == "panel") {
      wing.replace(wing.find("airfoil: flat"), 13, "airfoil: NACA0012");
      wing.replace(wing.find("model: vortex_lattice"), 21, "model: panel");
      wing.replace(wing.find("chordwise: 3"), 12, "chordwise: 4");
    }
    const fs::path work = scratch("coupled_rigid_" + model);
    const Output a = run_case(work, "aero", wing + kWake);
    INFO(a.err);
    REQUIRE(a.code == 0);
    const std::string stiff = wing +
        "  structure: {elements: 8, elastic_axis: 0.35, cg: 0.4, mass_per_length: 2.0e13, inertia_per_length: 2.0e12,\n"
        "              EI_flap: 1.0e18, EI_lag: 1.0e19, GJ: 1.0e17}\n" + kWake;
    const Output b = run_case(work, "coupled", stiff);
    INFO(b.err);
    REQUIRE(b.code == 0);
    std::vector<std::string> na, nb;
    const auto ra = read_rows(work / "aero" / "history.csv", na), rb = read_rows(work / "coupled" / "history.csv", nb);
    REQUIRE(ra.size() == rb.size());
    const int la = col(na, "lift_N"), lb = col(nb, "lift_N");
    double worst = 0, scale = 0;
    for (std::size_t i = 0; i < ra.size(); ++i) {
      worst = std::max(worst, std::fabs(ra[i][la] - rb[i][lb]));
      scale = std::max(scale, std::fabs(ra[i][la]));
    }
    std::printf("%s: rigid-beam coupled run vs aero-only: largest lift difference %.2e N of %.2f N (relative %.1e, "
                "limit 1e-10)\n", model.c_str(), worst, scale, worst / scale);
    CHECK(worst / scale < 1e-10);
  }
}

namespace {
// The seed system's wing (coarse lattice, alpha 3 deg) and propeller of the rigid-wing tests.
const std::string kRigidBase = R"(flow: {speed: 130.0, alpha: 3.0}
time: {dt: 0.0005, steps: 24}
wing:
  semi_span: 4.56
  root: symmetry
  chord: 1.0
  airfoil: NACA0012
  aero_mesh: {model: vortex_lattice, spanwise: 10, chordwise: 3, spacing: cosine}
)";
const std::string kRigidProp = R"(propellers:
  - span_fraction: 0.5
    pivot_ahead: 0.8
    hub_ahead: 0.4
    blades: 4
    radius: 0.9
    hub_radius: 0.18
    rpm: 2500
    chord: 0.12
    twist: [[0.2, 33.52], [0.3, 25.04], [0.4, 17.71], [0.5, 11.50], [0.6, 6.28], [0.75, 0.0], [0.9, -4.87], [1.0, -7.53]]
    collective: 38.576
    airfoil: NACA0012
    aero_mesh: {radial: 8}
    mass: {blades: 8.8e12, motor: 2.5e13}
    pylon: {pitch_stiffness: 4.0e16, yaw_stiffness: 4.0e16}
trim: {condition: none}
wake: {panel_rows: 1}
)";
// The aero-only case `body` (24 steps) run hybrid or fully coupled with each interaction_paths of
// `runs` ("hybrid" for the hybrid mode), each in scratch(tag + run): the histories by run.
void run_paths(const std::string& tag, const std::string& body, const std::vector<std::string>& runs,
               std::map<std::string, std::vector<std::vector<double>>>& rows,
               std::map<std::string, std::vector<std::string>>& names) {
  for (const std::string& run : runs) {
    const fs::path work = scratch(tag + run);
    const std::string ia = run == "hybrid" ? std::string("interaction: hybrid\n")
                                           : "interaction: fully_coupled\ninteraction_paths: " + run + "\n";
    const Output r = run_case(work, "aero", body + ia);
    INFO(r.err);
    REQUIRE(r.code == 0);
    rows[run] = read_rows(work / "aero" / "history.csv", names[run]);
    REQUIRE(rows[run].size() == 25);
  }
}

// The largest difference of column q between the histories of runs a and b over steps 1.., relative
// to the largest |q| of run a.
double relative_difference(const std::map<std::string, std::vector<std::vector<double>>>& rows,
                           const std::map<std::string, std::vector<std::string>>& names, const std::string& a,
                           const std::string& b, const std::string& q) {
  const int ia = col(names.at(a), q), ib = col(names.at(b), q);
  REQUIRE(ia >= 0);
  REQUIRE(ib >= 0);
  const auto& ra = rows.at(a);
  const auto& rb = rows.at(b);
  REQUIRE(ra.size() == rb.size());
  double worst = 0, scale = 0;
  for (std::size_t i = 1; i < ra.size(); ++i) {
    worst = std::max(worst, std::fabs(ra[i][ia] - rb[i][ib]));
    scale = std::max(scale, std::fabs(ra[i][ia]));
  }
  return worst / scale;
}
}  // namespace

TEST_CASE("a rigid wing with a propeller: the aero-only run equals the coupled run on a nearly rigid structure, "
          "hybrid and fully coupled", "[regression]") {
  // The seed system's wing and propeller on a coarse lattice at alpha 3 deg, without a structure
  // (aero-only: the propeller on its hub at rest, the pivot 0.8 m ahead of the quarter chord)
  // against the same with a beam and pylon hinges 1e12 times stiffer and heavier than light ones
  // (elastic axis at the quarter chord, so the hubs coincide): wing lift, thrust and torque agree.
  const std::string& base = kRigidBase;
  const std::string beam =
      "  structure: {elements: 8, elastic_axis: 0.25, cg: 0.3, mass_per_length: 2.0e13, inertia_per_length: 2.0e12,\n"
      "              EI_flap: 1.0e18, EI_lag: 1.0e19, GJ: 1.0e17}\n";
  const std::string& prop = kRigidProp;
  double particles[2] = {0, 0};
  for (const std::string mode : {"hybrid", "fully_coupled"}) {
    const fs::path work = scratch("rigid_propeller_" + mode);
    const std::string ia = "interaction: " + mode + "\n";
    const Output a = run_case(work, "aero", base + prop + ia);
    INFO(a.err);
    REQUIRE(a.code == 0);
    const Output b = run_case(work, "coupled", base + beam + prop + ia);
    INFO(b.err);
    REQUIRE(b.code == 0);
    std::vector<std::string> na, nb;
    const auto ra = read_rows(work / "aero" / "history.csv", na), rb = read_rows(work / "coupled" / "history.csv", nb);
    REQUIRE(ra.size() == rb.size());
    REQUIRE(ra.size() == 25);
    for (const std::string q : {"lift_N", "thrust_N", "torque_Nm"}) {
      const int ia_ = col(na, q), ib = col(nb, q);
      REQUIRE(ia_ >= 0);
      REQUIRE(ib >= 0);
      double worst = 0, scale = 0;
      for (std::size_t i = 0; i < ra.size(); ++i) {
        worst = std::max(worst, std::fabs(ra[i][ia_] - rb[i][ib]));
        scale = std::max(scale, std::fabs(ra[i][ia_]));
      }
      std::printf("%s, %s: aero-only (rigid wing) vs coupled (rigid structure): largest difference %.2e of %.2f "
                  "(relative %.1e, limit 1e-9)\n", mode.c_str(), q.c_str(), worst, scale, worst / scale);
      CHECK(worst / scale < 1e-9);
    }
    particles[mode == "hybrid" ? 0 : 1] = ra.back()[col(na, "particles")];
  }
  // fully coupled, one wake: the wing's own particles (as in the hybrid run) and, from the second
  // step on (one panel row), blades x (strips + 2) a step from the propeller
  std::printf("particles: fully coupled %.0f, hybrid %.0f, the propeller's shed %d\n", particles[1], particles[0],
              4 * (8 + 2) * 23);
  CHECK(particles[1] - particles[0] == 4.0 * (8 + 2) * 23);
  // trimmed with the wing present: `swirl run` flies the collective `swirl trim` finds
  const fs::path work = scratch("rigid_propeller_trim");
  const std::string text = base + prop + "interaction: fully_coupled\n";
  const fs::path file = work / "trim.yaml";
  std::ofstream(file) << text;
  const std::string sets = " --set trim.condition=windmilling --set time.steps=4 -q";
  const Output t = run_swirl("trim " + quote(file.string()) + sets + " --out " + quote((work / "t").string()), work);
  INFO(t.err);
  REQUIRE(t.code == 0);
  const Output r = run_swirl("run " + quote(file.string()) + sets + " --out " + quote((work / "r").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  std::ifstream tj(work / "t" / "trim.json"), rj(work / "r" / "run.json");
  const auto jt = nlohmann::json::parse(tj), jr = nlohmann::json::parse(rj);
  const double ct = jt["propellers"][0]["collective_deg"], cr = jr["propellers"][0]["collective_deg"];
  std::printf("rigid wing, windmilling with the wing present: swirl trim %.6f deg, swirl run %.6f deg (blade "
              "elements alone %.4f deg), %d revolutions\n", ct, cr,
              jt["propellers"][0]["blade_element_collective_deg"].get<double>(), jt["revolutions"].get<int>());
  CHECK(cr == Approx(ct).epsilon(1e-12));
  // the propellers of an aero-only run stay at rest: a prescribed wing motion with them is bad input
  std::ofstream(work / "moving.yaml") << base + "  motion: {pitch: {amplitude: 2.0, frequency: 5.0, axis: 0.25}}\n" +
                                             prop + "interaction: hybrid\n";
  const Output bad = run_swirl("run " + quote((work / "moving.yaml").string()) + " -q --out " +
                                   quote((work / "bad").string()), work);
  CHECK(bad.code == 2);
  CHECK(bad.err.find("key 'wing.motion'") != std::string::npos);
  CHECK(!fs::exists(work / "bad"));
}

TEST_CASE("interaction_paths: without the wing's flow the propeller flies as alone, without the propellers' "
          "the wing flies as in the hybrid run", "[regression]") {
  // The rigid wing and propeller of the test above, aero-only. interaction_paths: none hides
  // each from the other (each in its own particle wake), so the wing's lift equals the hybrid
  // run's (the same wing, no propeller flow) and propellers_to_wing's propeller equals none's
  // (neither sees the wing); both and propellers_to_wing must differ from those (the paths act).
  const std::string& base = kRigidBase;
  const std::string& prop = kRigidProp;
  std::map<std::string, std::vector<std::vector<double>>> rows;
  std::map<std::string, std::vector<std::string>> names;
  run_paths("paths_", base + prop, {"hybrid", "none", "propellers_to_wing", "both"}, rows, names);
  auto diff = [&](const std::string& a, const std::string& b, const std::string& q) {
    return relative_difference(rows, names, a, b, q);
  };
  const double lift_none = diff("none", "hybrid", "lift_N"), thrust_p = diff("propellers_to_wing", "none", "thrust_N");
  const double lift_p = diff("propellers_to_wing", "hybrid", "lift_N"), thrust_b = diff("both", "none", "thrust_N");
  const double lift_b = diff("both", "propellers_to_wing", "lift_N");
  std::printf("interaction_paths, relative differences: lift none vs hybrid %.1e (limit 1e-10); thrust "
              "propellers_to_wing vs none %.1e (limit 1e-10); the paths acting (each above 1e-4): lift "
              "propellers_to_wing vs hybrid %.2e, thrust both vs none %.2e, lift both vs propellers_to_wing %.2e\n",
              lift_none, thrust_p, lift_p, thrust_b, lift_b);
  CHECK(lift_none < 1e-10);
  CHECK(thrust_p < 1e-10);
  CHECK(lift_p > 1e-4);
  CHECK(thrust_b > 1e-4);
  CHECK(lift_b > 1e-4);
  // with paths other than both each propeller keeps its own particles, and history.csv counts them
  const int pc = col(names["none"], "particles"), pb = col(names["both"], "particles");
  REQUIRE(pc >= 0);
  REQUIRE(pb >= 0);
  CHECK(rows["none"].back()[pc] == rows["both"].back()[pb]);
}

TEST_CASE("interaction_paths propellers_to_wing: with two propellers each still flies as with none", "[regression]") {
  // The rigid wing above with a second, identical propeller at 0.92 of the semi-span (hubs 1.92 m
  // apart, discs 1.8 m wide; its disc reaches 0.54 m past the tip). With propellers_to_wing the wing sees both propellers, and each propeller sees
  // neither the wing nor the other propeller, as with none: so both thrusts equal none's bit for
  // bit, and the two runs differ by the wing's view of the propellers alone. (Until session 28
  // the propellers saw each other with propellers_to_wing: thrusts 6.6e-3 and 9.9e-3 apart here.)
  std::string two = kRigidProp;
  const std::string first = "  - span_fraction: 0.5\n";
  const std::size_t a = two.find(first), b = two.find("trim:");
  REQUIRE(a != std::string::npos);
  REQUIRE(b != std::string::npos);
  std::string second = two.substr(a, b - a);
  second.replace(0, first.size(), "  - span_fraction: 0.92\n");
  two.insert(b, second);
  std::map<std::string, std::vector<std::vector<double>>> rows;
  std::map<std::string, std::vector<std::string>> names;
  run_paths("paths_two_", kRigidBase + two, {"none", "propellers_to_wing", "both"}, rows, names);
  auto diff = [&](const std::string& x, const std::string& y, const std::string& q) {
    return relative_difference(rows, names, x, y, q);
  };
  const double t0 = diff("propellers_to_wing", "none", "thrust_N"), t1 = diff("propellers_to_wing", "none", "thrust1_N");
  const double b1 = diff("both", "none", "thrust1_N"), lift = diff("propellers_to_wing", "none", "lift_N");
  std::printf("two propellers, relative differences: thrust propellers_to_wing vs none %.1e and %.1e (limit 1e-10); "
              "the paths acting (above 1e-4): thrust of the second, both vs none %.2e; lift propellers_to_wing vs "
              "none %.2e\n", t0, t1, b1, lift);
  CHECK(t0 < 1e-10);
  CHECK(t1 < 1e-10);
  CHECK(b1 > 1e-4);
  CHECK(lift > 1e-4);
}

TEST_CASE("strong coupling: every acceleration converges, IQN-ILS needs the fewest iterations", "[regression]") {
  const fs::path work = scratch("coupled_acc");
  const std::string flexible = std::string(kWing) + kLightBeam +
      "excitation: {station: tip, force: 200, duration: 0.05, chord_offset: -0.25}\n" + kWake;
  double mean[3] = {0, 0, 0};
  const char* schemes[3] = {"constant", "aitken", "iqn-ils"};
  for (int k = 0; k < 3; ++k) {
    const Output r = run_case(work, schemes[k], flexible,
                              std::string(" --set coupling.acceleration=") + schemes[k] + " --set coupling.max_iterations=200");
    INFO(schemes[k] << ": " << r.err);
    REQUIRE(r.code == 0);
    std::ifstream in(work / schemes[k] / "run.json");
    const auto j = nlohmann::json::parse(in);
    mean[k] = j["coupling"]["mean_iterations"].get<double>();
    std::vector<std::string> names;
    const auto rows = read_rows(work / schemes[k] / "history.csv", names);
    double tip = 0;
    for (const auto& row : rows) tip = std::max(tip, std::fabs(row[col(names, "tip_heave_m")]));
    std::printf("%-8s: %.2f coupling iterations per step (tolerance 1e-6), largest tip heave %.4f m\n", schemes[k],
                mean[k], tip);
    CHECK(tip > 1e-3);  // the wing really moves
  }
  CHECK(mean[2] <= mean[0]);
  CHECK(mean[2] <= 8.0);
}

TEST_CASE("a step that does not converge stops the run with exit 1 and keeps the good output", "[regression]") {
  const fs::path work = scratch("coupled_fail");
  const std::string flexible = std::string(kWing) + kLightBeam +
      "coupling: {tolerance: 1.0e-12, max_iterations: 1, acceleration: constant}\n" + kWake;
  const Output r = run_case(work, "fail", flexible);
  std::printf("non-converging coupling -> exit %d: %s", r.code, r.err.c_str());
  CHECK(r.code == 1);
  CHECK(r.err.find("did not converge at step 1") != std::string::npos);
  std::ifstream in(work / "fail" / "run.json");
  REQUIRE(in);
  const auto j = nlohmann::json::parse(in);
  CHECK(j["status"] == "stopped: coupling did not converge");
  CHECK(fs::exists(work / "fail" / "history.csv"));
}

TEST_CASE("swirl trim: windmilling and thrusting collectives of the seed propeller at 133 m/s", "[regression]") {
  const fs::path work = scratch("trim");
  const std::string file = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/propeller_whirl.yaml");
  struct Case { std::string sets, name; };
  for (const auto& k : {Case{"", "windmilling"}, Case{" --set trim.condition=thrusting --set trim.thrust=750", "thrusting"}}) {
    const Output r = run_swirl("trim " + file + k.sets + " --out " + quote((work / k.name).string()), work);
    INFO(r.err);
    REQUIRE(r.code == 0);
    std::ifstream in(work / k.name / "trim.json");
    const auto j = nlohmann::json::parse(in)["propellers"][0];
    std::printf("trim %-11s: collective %.3f deg (steady BEM %.3f deg; the seed's DUST windmilling value 38.2 deg), "
                "thrust %.2f N, torque %.4f N m\n", k.name.c_str(), j["collective_deg"].get<double>(),
                j["bem_collective_deg"].get<double>(), j["thrust_N"].get<double>(), j["torque_Nm"].get<double>());
    if (k.name == "windmilling") CHECK(std::fabs(j["torque_Nm"].get<double>()) <= 0.01);
    else CHECK(std::fabs(j["thrust_N"].get<double>() - 750.0) <= 0.05);
    CHECK(std::fabs(j["collective_deg"].get<double>() - j["bem_collective_deg"].get<double>()) < 1.0);
  }
  // a heavy thrust: the search from the middle of the collective range walks down into the turbulent
  // windmill state, where steady BEM has no answer, and must go on upwards (it stopped there)
  {
    const Output r = run_swirl("trim " + file + " --set trim.condition=thrusting --set trim.thrust=6000 --out " +
                                   quote((work / "heavy").string()), work);
    INFO(r.err);
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(std::ifstream(work / "heavy" / "trim.json"))["propellers"][0];
    std::printf("trim thrusting 6000 N: collective %.3f deg (steady BEM %.3f deg), thrust %.2f N\n",
                j["collective_deg"].get<double>(), j["bem_collective_deg"].get<double>(), j["thrust_N"].get<double>());
    CHECK(std::fabs(j["thrust_N"].get<double>() - 6000.0) <= 0.05);
  }
  // at incidence the windmilling trim flies the inclined inflow: the run at the trimmed collective
  // absorbs no mean torque over its last revolution (with the axial trim: 24 N m)
  {
    const std::string sets = " --set flow.alpha=5";
    const Output t = run_swirl("trim " + file + sets + " --out " + quote((work / "alpha").string()), work);
    INFO(t.err);
    REQUIRE(t.code == 0);
    const Output r = run_swirl("run " + file + sets + " --set time.steps=400 -q --out " + quote((work / "alpha_run").string()),
                               work);
    INFO(r.err);
    REQUIRE(r.code == 0);
    const auto trim = nlohmann::json::parse(std::ifstream(work / "alpha" / "trim.json"))["propellers"][0];
    const auto run = nlohmann::json::parse(std::ifstream(work / "alpha_run" / "run.json"));
    const double q = run["mean_last_revolution"]["torque_Nm"].get<double>();
    std::printf("windmilling at alpha 5 deg: collective %.3f deg (axial BEM at U cos alpha %.3f deg), the run's mean "
                "torque over its last revolution %.4f N m (limit 0.05 N m)\n", trim["collective_deg"].get<double>(),
                trim["bem_collective_deg"].get<double>(), q);
    CHECK(std::fabs(q) <= 0.05);
    CHECK(std::fabs(run["collective_deg"].get<double>() - trim["collective_deg"].get<double>()) <= 1e-9);
  }
  // (with interaction: fully_coupled this case trims its lifting lines: the isolated-lines trim test)
  const Output far = run_swirl("trim " + file + " --set trim.condition=thrusting --set trim.thrust=1e6 --out " +
                                   quote((work / "far").string()), work);
  std::printf("unreachable thrust -> exit %d: %s", far.code, far.err.c_str());
  CHECK(far.code == 2);
  CHECK(far.err.find("key 'trim.thrust'") != std::string::npos);
  CHECK(!fs::exists(work / "far" / "trim.json"));
  const Output none = run_swirl("trim " + file + " --set trim.condition=none --set propellers.0.collective=30 --out " +
                                    quote((work / "none").string()), work);
  CHECK(none.code == 2);
  CHECK(none.err.find("key 'trim.condition'") != std::string::npos);
}

TEST_CASE("hybrid: the coupled run trims and flies the propeller by blade elements with Pitt-Peters inflow", "[regression]") {
  const fs::path work = scratch("hybrid");
  const std::string seed = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/wing_propeller.yaml");
  const std::string sets = " --set interaction=hybrid --set wing.aero_mesh.model=vortex_lattice"
                           " --set wing.aero_mesh.spanwise=8 --set wing.aero_mesh.chordwise=4 --set time.dt=0.0005"
                           " --set time.steps=40 --set flow.speed=130";
  const Output r = run_swirl("run " + seed + sets + " -q --out " + quote((work / "run").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const Output t = run_swirl("trim " + seed + " --set interaction=hybrid --set time.dt=0.0005 --set flow.speed=130 --out " +
                                 quote((work / "trim").string()), work);
  REQUIRE(t.code == 0);
  std::ifstream rj(work / "run" / "run.json"), tj(work / "trim" / "trim.json");
  const double run_col = nlohmann::json::parse(rj)["propellers"][0]["collective_deg"];
  const double trim_col = nlohmann::json::parse(tj)["propellers"][0]["collective_deg"];
  std::vector<std::string> names;
  const auto rows = read_rows(work / "run" / "history.csv", names);
  const double q0 = rows.front()[col(names, "torque_Nm")];
  double pylon = 0;
  for (const auto& row : rows) pylon = std::max(pylon, std::fabs(row[col(names, "pylon_pitch_rad")]));
  std::printf("hybrid run: collective %.4f deg (swirl trim %.4f deg), torque at the start %.4f N m, largest pylon "
              "pitch %.2e rad\n", run_col, trim_col, q0, pylon);
  CHECK(run_col == Approx(trim_col).epsilon(1e-9));
  CHECK(std::fabs(q0) < 0.05);
  CHECK(pylon > 0.0);
}

TEST_CASE("fully_coupled: the propeller's particles join the wing's wake and its swirl lifts the wing on the side "
          "of the upgoing blade", "[regression]") {
  // The seed system thrusting (collective 38.576 deg: 750 N at 133 m/s by steady BEM), alpha 0,
  // at 130 m/s on a coarse lattice: hybrid (no
  // interaction) against fully coupled (lifting lines in the wing's wake). The counterclockwise
  // propeller (seen from the front) moves its blades up inboard of the hub, and a thrusting
  // propeller's slipstream turns with its blades: upwash inboard, downwash outboard.
  const fs::path work = scratch("fully_coupled");
  const std::string seed = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/wing_propeller.yaml");
  const int steps = 40;
  const std::string sets = " --set wing.aero_mesh.model=vortex_lattice --set wing.aero_mesh.spanwise=12"
                           " --set wing.aero_mesh.chordwise=4 --set trim.condition=none --set propellers.0.collective=38.576"
                           " --set time.dt=0.0005 --set flow.speed=130 --set time.steps=" + std::to_string(steps) + " -q";
  const Output h = run_swirl("run " + seed + sets + " --set interaction=hybrid --out " + quote((work / "h").string()), work);
  INFO(h.err);
  REQUIRE(h.code == 0);
  const Output f = run_swirl("run " + seed + sets + " --set interaction=fully_coupled --out " + quote((work / "f").string()), work);
  INFO(f.err);
  REQUIRE(f.code == 0);
  // one wake: the wing's own particles (as in the hybrid run) and, from the second step on (one
  // panel row), blades x (strips + 2) particles per step from the propeller; none is deleted
  // (40 steps at 130 m/s travel 2.6 m, the box is 10 m behind the wing)
  std::vector<std::string> nh, nf;
  const auto rh = read_rows(work / "h" / "history.csv", nh), rf = read_rows(work / "f" / "history.csv", nf);
  REQUIRE(rh.size() == rf.size());
  const double ph = rh.back()[col(nh, "particles")], pf = rf.back()[col(nf, "particles")];
  const double shed = 4.0 * (16 + 2) * (steps - 1);
  std::printf("fully coupled: %.0f particles, hybrid %.0f, the propeller's shed particles %.0f\n", pf, ph, shed);
  CHECK(pf - ph == shed);
  std::ifstream fj(work / "f" / "run.json");
  const auto j = nlohmann::json::parse(fj);
  CHECK(j["propellers"][0]["model"].get<std::string>().find("lifting lines") != std::string::npos);
  // the time breakdown: the aerodynamics is the sum of its parts
  const auto& tb = j["time_breakdown_s"];
  const double parts = tb["wake_convection"].get<double>() + tb["wing_solve_and_loads"].get<double>() +
                       tb["propellers"].get<double>();
  std::printf("time breakdown: aerodynamics %.3f s = wake %.3f + wing %.3f + propellers %.3f s; structure %.3f s, "
              "trim %.3f s\n", tb["aerodynamics"].get<double>(), tb["wake_convection"].get<double>(),
              tb["wing_solve_and_loads"].get<double>(), tb["propellers"].get<double>(), tb["structure"].get<double>(),
              tb["trim"].get<double>());
  CHECK(tb["aerodynamics"].get<double>() == Approx(parts).epsilon(1e-9));
  CHECK(tb["propellers"].get<double>() > 0.0);
  CHECK(tb["wake_convection"].get<double>() > 0.0);
  // the lift per span of the strips on either side of the hub (y = 2.28 m), fully coupled minus
  // hybrid, against the 2D strip-theory bound 2 pi (v_theta / V) q c with the mean swirl
  // v_theta = Q / (mdot r) behind the disc (torque Q of the run, mdot = rho pi R^2 V, r = 0.6 R):
  // a finite wing answers an angle change over a slipstream 2R wide with less lift than 2D strips
  std::vector<std::string> lh, lf;
  const auto sh = read_rows(work / "h" / "loads.csv", lh), sf = read_rows(work / "f" / "loads.csv", lf);
  REQUIRE(sh.size() == sf.size());
  const double y_hub = 0.5 * 4.56, R = 0.9, V = 130.0, rho = 1.225;
  double in = 0, out = 0;
  for (std::size_t k = 0; k < sh.size(); ++k) {
    const double y = sh[k][0], d = sf[k][col(lf, "lift_per_span_N_per_m")] - sh[k][col(lh, "lift_per_span_N_per_m")];
    if (y < y_hub && y > y_hub - 0.8 * R) in = std::max(in, d);
    if (y > y_hub && y < y_hub + 0.8 * R) out = std::min(out, d);
  }
  const double Q = rf.back()[col(nf, "torque_Nm")];
  const double v_theta = Q / (rho * std::acos(-1.0) * R * R * V * 0.6 * R);
  const double bound = 2.0 * std::acos(-1.0) * v_theta / V * 0.5 * rho * V * V * 1.0;
  std::printf("swirl on the wing: lift per span %+.1f N/m inboard of the hub, %+.1f N/m outboard; 2D strip bound "
              "%.1f N/m (swirl %.2f m/s from Q = %.1f N m)\n", in, out, bound, v_theta, Q);
  CHECK(in > 0.1 * bound);
  CHECK(in < bound);
  CHECK(-out > 0.1 * bound);
  CHECK(-out < bound);
}

TEST_CASE("the seed system with its propeller turning the other way answers the reversed impulse as its mirror image",
          "[regression]") {
  // A symmetric wing at alpha = 0 without gravity is its own mirror image in z = 0, except that the
  // mirror turns the propeller the other way. So the system with a clockwise propeller, excited
  // downward, must move as the mirror image of the counterclockwise one excited upward: heave,
  // pitch, lift and the pylon's and hub's pitch opposite; drag, yaw, thrust and torque equal.
  // Reference: exact symmetry, 1e-8 of each channel's largest value (history.csv keeps 10 digits),
  // with the surface panels, blade elements and Pitt-Peters inflow (hybrid, trimmed) and lifting lines with the
  // particle wake (fully coupled, direct summation, at the file's collective). This caught the
  // panels' collocation points (session 27, test_panels): before, the hybrid runs were 4e-3 apart.
  const fs::path work = scratch("mirror");
  const std::string seed = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/wing_propeller.yaml");
  const std::map<std::string, double> parity = {
      {"tip_heave_m", -1}, {"tip_pitch_rad", -1}, {"lift_N", -1}, {"drag_N", 1}, {"pylon_pitch_rad", -1},
      {"pylon_yaw_rad", 1}, {"thrust_N", 1}, {"torque_Nm", 1}, {"hub_pitch_rad", -1}, {"hub_yaw_rad", 1}};
  const std::vector<std::pair<std::string, std::string>> modes = {
      {"hybrid", " --set interaction=hybrid --set time.duration=0.05"},
      {"fully_coupled", " --set time.duration=0.04 --set trim.condition=none --set wake.summation=direct"
                        " --set wing.aero_mesh.spanwise=12 --set wing.aero_mesh.chordwise=8"
                        " --set propellers.0.aero_mesh.radial=8"}};
  for (const auto& [mode, sets] : modes) {
    std::vector<std::vector<double>> rows[2];
    std::vector<std::string> names[2];
    const char* sense[2] = {"counterclockwise", "clockwise"};
    for (int k = 0; k < 2; ++k) {
      const fs::path dir = work / (mode + "_" + sense[k]);
      const Output r = run_swirl("run " + seed + sets + " --set propellers.0.rotation=" + sense[k] +
                                     " --set excitation.force=" + (k == 0 ? "1000" : "-1000") + " -q --out " +
                                     quote(dir.string()),
                                 work);
      INFO(r.err);
      REQUIRE(r.code == 0);
      rows[k] = read_rows(dir / "history.csv", names[k]);
    }
    REQUIRE(rows[0].size() == rows[1].size());
    REQUIRE(rows[0].size() > 10);
    double worst = 0.0, heave = 0.0;
    std::string worst_name;
    for (const auto& [name, sign] : parity) {
      const int c0 = col(names[0], name), c1 = col(names[1], name);
      REQUIRE(c0 >= 0);
      REQUIRE(c1 >= 0);
      double big = 0.0, diff = 0.0;
      for (std::size_t i = 0; i < rows[0].size(); ++i) {
        big = std::max({big, std::fabs(rows[0][i][c0]), std::fabs(rows[1][i][c1])});
        diff = std::max(diff, std::fabs(rows[0][i][c0] - sign * rows[1][i][c1]));
      }
      if (name == "tip_heave_m") heave = big;
      if (big > 0.0 && diff / big > worst) {
        worst = diff / big;
        worst_name = name;
      }
    }
    std::printf("%s, clockwise and excited downward against counterclockwise and upward: largest difference "
                "from the mirror image %.2e of the channel's largest value (%s; limit 1e-8), tip heave up to %.3e m "
                "(must exceed 1e-4 m)\n",
                mode.c_str(), worst, worst_name.c_str(), heave);
    CHECK(heave > 1e-4);
    CHECK(worst <= 1e-8);
  }
}

TEST_CASE("swirl trim with interaction fully_coupled trims the lifting lines with the wing present", "[regression]") {
  // The rigid lattice wing at alpha 0 has no lift and no thickness: it hardly changes the
  // propeller's inflow. The isolated lifting lines agree with steady BEM (swirl, Prandtl losses)
  // within about 2 % in thrust in axial flow (test_rotor_wake), so against the steady BEM trim of
  // the isolated propeller the trimmed windmilling collective lies within 0.1 deg (the lifting
  // lines' 0.7 N m torque offset at the BEM collective is a few hundredths of a degree) and the
  // windmilling thrust within A9's 5 %.
  const fs::path work = scratch("fully_coupled_trim");
  const std::string seed = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/wing_propeller.yaml");
  const std::string sets = " --set wing.aero_mesh.model=vortex_lattice --set wing.aero_mesh.spanwise=12"
                           " --set wing.aero_mesh.chordwise=4 --set time.dt=0.001 --set propellers.0.aero_mesh.radial=8"
                           " --set flow.speed=130";
  const Output t = run_swirl("trim " + seed + sets + " --out " + quote((work / "w").string()), work);
  INFO(t.err);
  REQUIRE(t.code == 0);
  std::ifstream in(work / "w" / "trim.json");
  const auto j = nlohmann::json::parse(in);
  const auto& p = j["propellers"][0];
  const double col = p["collective_deg"], bem = p["steady_bem_collective_deg"], Q = p["torque_Nm"];
  const double T = p["thrust_N"], Tb = p["steady_bem_thrust_N"];
  std::printf("fully coupled windmilling trim at 130 m/s: collective %.4f deg (steady BEM %.4f deg, limit 0.1 deg), "
              "thrust %.2f N (steady BEM %.2f N, %+.2f %%, limit 5 %%), torque %.3f N m, %d revolutions\n", col, bem, T,
              Tb, 100.0 * (T / Tb - 1.0), Q, j["revolutions"].get<int>());
  CHECK(std::fabs(col - bem) <= 0.1);
  CHECK(std::fabs(T / Tb - 1.0) <= 0.05);
  CHECK(j["method"].get<std::string>().find("lifting lines") != std::string::npos);
  // an unreachable thrust is bad input (exit 2), as for the blade elements
  const Output bad = run_swirl("trim " + seed + sets + " --set trim.condition=thrusting --set trim.thrust=1e7 --out " +
                                   quote((work / "bad").string()), work);
  CHECK(bad.code == 2);
  CHECK(bad.err.find("trim.thrust") != std::string::npos);
  CHECK(!fs::exists(work / "bad" / "trim.json"));
}

TEST_CASE("swirl trim with interaction fully_coupled trims an isolated propeller's lifting lines in their own wake",
          "[regression]") {
  // The seed propeller alone at 133 m/s (examples/propeller_whirl.yaml, 0.5 ms steps). Reference:
  // steady BEM (swirl, Prandtl losses), which the isolated lifting lines match within about 2 %
  // in thrust in axial flow (A9, test_rotor_wake): the trimmed collective lies within 0.1 deg of
  // BEM's, as with the wing present (the test above); and the trim's own residual is within its
  // tolerance (windmilling |Q| <= 2e-5 rho n^2 D^5 = 0.80 N m, thrusting |T - 750 N| <= 1e-4 rho
  // n^2 D^4 = 2.23 N; a check that trim.json reports the trim's own result). An unreachable thrust
  // and two isolated propellers (no lifting-line trim for them) exit 2, nothing written.
  const fs::path work = scratch("isolated_lines_trim");
  const std::string file = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/propeller_whirl.yaml");
  const double rho = 1.225, n = 2500.0 / 60.0, D = 1.8;
  // and windmilling at 60 m/s, where the blade elements' uniform Pitt-Peters inflow trims 0.37
  // deg above BEM (18.518 against 18.136 deg): the lifting lines' free wake, radially varying as
  // BEM's annuli, must still come within 0.1 deg of BEM (session 29: 18.144 deg)
  for (const std::string cond : {"windmilling", "thrusting", "windmilling at 60 m/s"}) {
    const bool slow = cond == "windmilling at 60 m/s";
    const std::string sets = " --set interaction=fully_coupled --set trim.condition=" +
                             (slow ? std::string("windmilling --set flow.speed=60") : cond) +
                             (cond == "thrusting" ? " --set trim.thrust=750" : "");
    const std::string dir = slow ? "windmilling60" : cond;
    const Output t = run_swirl("trim " + file + sets + " --out " + quote((work / dir).string()), work);
    INFO(t.err);
    REQUIRE(t.code == 0);
    std::ifstream in(work / dir / "trim.json");
    const auto j = nlohmann::json::parse(in);
    const auto& p = j["propellers"][0];
    const double col = p["collective_deg"], bem = p["steady_bem_collective_deg"], be = p["blade_element_collective_deg"];
    const double T = p["thrust_N"], Q = p["torque_Nm"];
    const double res = cond == "thrusting" ? T - 750.0 : Q;
    const double tol = cond == "thrusting" ? 1e-4 * rho * n * n * std::pow(D, 4) : 2e-5 * rho * n * n * std::pow(D, 5);
    std::printf("isolated lifting-line trim, %s%s: collective %.4f deg (steady BEM %.4f deg, limit 0.1 deg; "
                "blade elements %.4f deg), thrust %.2f N, torque %.3f N m, residual %.3f (limit %.3f), %d revolutions\n",
                cond.c_str(), slow ? "" : " at 133 m/s", col, bem, be, T, Q, res, tol, j["revolutions"].get<int>());
    CHECK(std::fabs(col - bem) <= 0.1);
    CHECK(std::fabs(res) <= tol);
    CHECK(j["method"].get<std::string>().find("isolated propeller") != std::string::npos);
  }
  const std::string two = "flow: {speed: 133.0}\ntime: {dt: 0.0005, duration: 0.1}\npropellers:\n"
                          "  - {hub: [0, 0, 0], blades: 2, radius: 0.9, hub_radius: 0.18, rpm: 2500, chord: 0.12, collective: 40}\n"
                          "  - {hub: [0, 3, 0], blades: 2, radius: 0.9, hub_radius: 0.18, rpm: 2500, chord: 0.12, collective: 40}\n"
                          "interaction: fully_coupled\ntrim: {condition: windmilling}\n";
  // an unreachable thrust is bad input (exit 2), as for the blade elements
  const Output far = run_swirl("trim " + file + " --set interaction=fully_coupled --set trim.condition=thrusting"
                               " --set trim.thrust=1e7 --out " + quote((work / "far").string()), work);
  CHECK(far.code == 2);
  CHECK(far.err.find("trim.thrust") != std::string::npos);
  CHECK(!fs::exists(work / "far" / "trim.json"));
  fs::create_directories(work);
  { std::ofstream(work / "two.yaml") << two; }
  const Output bad = run_swirl("trim " + quote((work / "two.yaml").string()) + " --out " + quote((work / "two").string()), work);
  CHECK(bad.code == 2);
  CHECK(bad.err.find("one propeller") != std::string::npos);
  CHECK(!fs::exists(work / "two" / "trim.json"));
}

TEST_CASE("swirl run flies an isolated propeller by blade elements or by lifting lines as the library does",
          "[regression]") {
  const fs::path work = scratch("propeller_run");
  const std::string file = std::string(SWIRL_SOURCE_DIR) + "/examples/propeller_whirl.yaml";
  const std::string sets = " --set time.steps=20 --set wake.summation=direct --set trim.condition=none"
                           " --set propellers.0.collective=36.77";
  const Output h = run_swirl("run " + quote(file) + sets + " -q --out " + quote((work / "bem").string()), work);
  INFO(h.err);
  REQUIRE(h.code == 0);
  // the lifting lines at a given collective (trim: none); with a trim condition they are trimmed
  // first (below)
  const Output l =
      run_swirl("run " + quote(file) + sets + " --set interaction=fully_coupled -q --out " + quote((work / "ll").string()), work);
  INFO(l.err);
  REQUIRE(l.code == 0);
  // the library with the case's settings
  using namespace swirl;
  const auto c = caseio::Case::load(file, {"time.steps=20", "wake.summation=direct", "interaction=fully_coupled",
                                           "trim.condition=none", "propellers.0.collective=36.77"});
  const auto rotor = std::make_shared<const aero::Rotor>(coupling::rotor_from_case(c, 0));
  aero::RotorState bem;
  const double collective = coupling::trimmed_collective(c, 0, *rotor, bem);
  const double omega = c.real("propellers.0.rpm") * 2.0 * std::acos(-1.0) / 60.0;
  aero::RotorInputs in;
  in.freestream_G = aero::Vec3(c.real("flow.speed"), 0.0, 0.0);
  in.omega = omega;
  in.density = c.real("flow.density");
  in.collective = collective;
  aero::RotorState ps;
  aero::RotorLoads pl;
  for (int k = 0; k < 20; ++k) pl = aero::step_rotor(*rotor, ps, in, c.real("time.dt"));
  aero::RotorWakeOptions o;
  o.freestream_G = in.freestream_G;
  o.density = in.density;
  o.dt = c.real("time.dt");
  o.nominal_omega = omega;
  o.box_length = c.real("wake.box_length");
  const aero::LiftingLineRotor m(rotor, o, std::make_shared<aero::DirectEvaluator>());
  aero::RotorPose pose;
  const auto& hub = c.reals("propellers.0.hub");
  pose.hub_G = aero::Vec3(hub[0], hub[1], hub[2]);
  pose.omega = omega;
  pose.collective = collective;
  aero::RotorWakeState s = m.start(pose);
  for (int k = 0; k < 20; ++k) m.advance(s, pose);
  std::vector<std::string> nb, nl;
  const auto rb = read_rows(work / "bem" / "history.csv", nb), rl = read_rows(work / "ll" / "history.csv", nl);
  REQUIRE(rb.size() == 21);
  REQUIRE(rl.size() == 21);
  const double tb = rb.back()[col(nb, "thrust_N")], tl = rl.back()[col(nl, "thrust_N")];
  const double ql = rl.back()[col(nl, "torque_Nm")];
  std::printf("isolated propeller, 20 steps: blade elements thrust %.8g N (library %.8g), lifting lines %.8g N "
              "(library %.8g), torque %.8g N m (library %.8g), %zu particles\n",
              tb, pl.thrust, tl, s.loads.thrust, ql, s.loads.torque, s.particles.size());
  CHECK(std::fabs(tb - pl.thrust) <= 1e-8 * std::fabs(pl.thrust));
  CHECK(std::fabs(tl - s.loads.thrust) <= 1e-8 * std::fabs(s.loads.thrust));
  CHECK(std::fabs(ql - s.loads.torque) <= 1e-8 * std::max(1.0, std::fabs(s.loads.torque)));
  CHECK(rl.back()[col(nl, "particles")] == static_cast<double>(s.particles.size()));
  // The lifting lines with the case's windmilling trim fly at their own trim, the collective of
  // `swirl trim` with the same settings (the same secant iteration from the same start: equal but
  // for the rounding of the two files' conversions to degrees), not at the blade elements' (0.0065
  // deg apart at 133 m/s).
  const Output lt = run_swirl("run " + quote(file) + " --set time.steps=20 --set interaction=fully_coupled -q --out " +
                                  quote((work / "ll_trim").string()), work);
  INFO(lt.err);
  REQUIRE(lt.code == 0);
  const Output tt = run_swirl("trim " + quote(file) + " --set time.steps=20 --set interaction=fully_coupled -q --out " +
                                  quote((work / "trim").string()), work);
  REQUIRE(tt.code == 0);
  std::ifstream rj(work / "ll_trim" / "run.json"), tj(work / "trim" / "trim.json");
  const auto run_json = nlohmann::json::parse(rj), trim_json = nlohmann::json::parse(tj);
  const double run_col = run_json["collective_deg"], trim_col = trim_json["propellers"][0]["collective_deg"];
  const double be_col = trim_json["propellers"][0]["blade_element_collective_deg"];
  std::printf("isolated lifting lines, windmilling: swirl run flies %.6f deg, swirl trim gives %.6f deg, the blade "
              "elements %.6f deg (limit: run and trim within 1e-12, the blade elements at least 1e-3 deg away); %d trim revolutions\n",
              run_col, trim_col, be_col, run_json["lifting_line_trim"]["revolutions"].get<int>());
  CHECK(std::fabs(run_col - trim_col) <= 1e-12 * trim_col);
  CHECK(std::fabs(run_col - be_col) > 1e-3);
  CHECK(run_json["lifting_line_trim"]["revolutions"] == trim_json["revolutions"]);
  CHECK(run_json["lifting_line_trim"]["history"].back()["collective_deg"].get<double>() ==
        Approx(run_col).epsilon(1e-12));
  // the blade elements with the same trim condition fly their own trim, with no lifting-line trim
  const Output ht = run_swirl("run " + quote(file) + " --set time.steps=20 -q --out " + quote((work / "bem_trim").string()),
                              work);
  REQUIRE(ht.code == 0);
  std::ifstream hj(work / "bem_trim" / "run.json");
  const auto bem_json = nlohmann::json::parse(hj);
  std::printf("blade elements, windmilling: swirl run flies %.6f deg (swirl trim's blade elements %.6f deg)\n",
              bem_json["collective_deg"].get<double>(), be_col);
  CHECK(bem_json["collective_deg"].get<double>() == Approx(be_col).epsilon(1e-12));
  CHECK(!bem_json.contains("lifting_line_trim"));
  // an unreachable thrust is bad input before the lifting lines' trim: exit 2, nothing written
  const Output far = run_swirl("run " + quote(file) + " --set interaction=fully_coupled --set trim.condition=thrusting"
                               " --set trim.thrust=1e7 -q --out " + quote((work / "far").string()), work);
  CHECK(far.code == 2);
  CHECK(far.err.find("trim.thrust") != std::string::npos);
  CHECK(!fs::exists(work / "far"));
  // without propeller aerodynamics an isolated propeller cannot fly: exit 2, nothing written
  const Output two = run_swirl("run " + quote(file) + " --set interaction=none -q --out " + quote((work / "none").string()),
                               work);
  CHECK(two.code == 2);
  CHECK(two.err.find("interaction") != std::string::npos);
  CHECK(!fs::exists(work / "none"));
}

TEST_CASE("the blended impulse gives the structure F0 T / 2 whatever the time step, also one longer than the impulse",
          "[regression]") {
  // session 34, from an independent bug hunt: the excitation entered each step as the mean of its
  // two end samples, so a 2 ms impulse gave 0.75 of itself at 1.5 ms steps (examples/goland.yaml)
  // and nothing at 3 ms. In near vacuum the tip's response a quarter of the first bending period
  // later (about 31 ms) scales with the impulse, which is over long before.
  const fs::path work = scratch("impulse-dt");
  const std::string base = R"(case: impulse
flow: {speed: 150.0, density: 1.0e-6}
time: {dt: 0.001, duration: 0.03}
wing:
  semi_span: 6.096
  chord: 1.8288
  airfoil: flat
  aero_mesh: {model: vortex_lattice, spanwise: 4, chordwise: 2}
  structure: {elements: 10, elastic_axis: 0.33, cg: 0.43, mass_per_length: 35.71, inertia_per_length: 8.64,
              EI_flap: 9.77e6, EI_lag: 9.77e8, GJ: 0.99e6}
excitation: {station: tip, force: 1000, duration: 0.002, chord_offset: -0.25}
)";
  std::ofstream(work / "impulse.yaml") << base;
  double ref = 0;
  for (const double dt : {0.001, 0.0015, 0.003}) {
    const std::string out = (work / fmt::format("dt{}", dt)).string();
    const Output r = run_swirl("run " + quote((work / "impulse.yaml").string()) + fmt::format(" --set time.dt={}", dt) +
                                   " -q --out " + quote(out), work);
    INFO(r.err);
    REQUIRE(r.code == 0);
    std::vector<std::string> names;
    const auto rows = read_rows(fs::path(out) / "history.csv", names);
    const std::size_t col = static_cast<std::size_t>(std::find(names.begin(), names.end(), "tip_heave_m") - names.begin());
    REQUIRE(col < names.size());
    const double heave = rows.back()[col];
    if (dt == 0.001) ref = heave;
    std::printf("impulse 1000 N over 2 ms, dt = %.4f s: tip heave %.6e m at %.3f s (%.4f of the 1 ms run)\n", dt, heave,
                rows.back()[0], heave / ref);
    CHECK(heave > 0);
    CHECK(heave == Approx(ref).epsilon(0.02));
  }
}
