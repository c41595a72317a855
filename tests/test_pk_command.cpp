// `swirl pk` from case files to flutter speeds: the multibody beam, strip theory and p-k together.
#include "cli_util.hpp"

#include "swirl/coupling/pk.hpp"
#include "swirl/coupling/propeller_derivatives.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>
#include <vector>
#include <fstream>
#include <numbers>
#include <sstream>

namespace fs = std::filesystem;
using namespace swirl_test;

namespace {
const std::string kExamples = std::string(SWIRL_SOURCE_DIR) + "/examples/";

nlohmann::json pk_json(const std::string& args, const std::string& name) {
  const fs::path work = scratch(name);
  const Output r = run_swirl("pk " + args + " --out " + quote((work / "out").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  std::ifstream in(work / "out" / "pk.json");
  return nlohmann::json::parse(in);
}
}  // namespace

TEST_CASE("F1 through the beam model: Goland wing, strip theory p-k at rho = 1.225", "[validation]") {
  const auto j = pk_json(quote(kExamples + "goland.yaml") + " --speeds 100:300:5 --set flow.density=1.225", "f1");
  const double U = j["flutter_speed_mps"], w = 2 * std::numbers::pi * j["flutter_frequency_hz"].get<double>();
  const double Ud = j["divergence_speed_mps"];
  std::printf("F1 (beam model): flutter %.2f m/s (reference 137.2-138.1, 2 %%), %.2f rad/s (reference "
              "70.0-70.7, 2 %%), divergence %.1f m/s (reference 253, 2 %%)\n", U, w, Ud);
  CHECK(U > 137.2 * 0.98);
  CHECK(U < 138.1 * 1.02);
  CHECK(w > 70.0 * 0.98);
  CHECK(w < 70.7 * 1.02);
  CHECK(Ud == Approx(253.0).epsilon(0.02));
  CHECK(j["unconverged_roots"] == 0);
}

TEST_CASE("Goland wing at rho = 1.02: strip theory near 147 m/s (VALIDATION.md F2, derived)", "[validation]") {
  const auto j = pk_json(quote(kExamples + "goland.yaml") + " --speeds 100:200:5", "f2strip");
  const double U = j["flutter_speed_mps"];
  std::printf("Goland, rho 1.02, strip theory: flutter %.2f m/s (reference 147, derived; 2 %%)\n", U);
  CHECK(U == Approx(147.0).epsilon(0.02));
}

TEST_CASE("VALIDATION.md's reconstructed seed wing alone: strip p-k near 97 m/s at 8.5 Hz", "[validation]") {
  // VALIDATION.md's derived figure is taken without structural damping; with the example's
  // 1 % stiffness-proportional damping the flutter speed is printed beside it. The wing is
  // VALIDATION.md's (c.g. at 34 % chord, I_EA 1.7896 kg m): the example moves its c.g. to 40 %
  // (its header says why), and these overrides give VALIDATION.md's values back.
  const std::string seed = quote(kExamples + "wing_propeller.yaml") +
                           " --set wing.structure.cg=0.34 --set wing.structure.inertia_per_length=1.7896"
                           " --set wing.structure.EI_flap=1.4276e6 --set wing.structure.EI_lag=5.991e6";
  const auto j = pk_json(seed + " --wing-alone --speeds 20:160:5 --set wing.structure.damping.stiffness_proportional=0",
                         "seedwing");
  const auto jd = pk_json(seed + " --wing-alone --speeds 20:160:5", "seedwing_damped");
  const double U = j["flutter_speed_mps"], f = j["flutter_frequency_hz"];
  std::printf("seed wing alone: flutter %.2f m/s at %.3f Hz (reference ~97 m/s at ~8.5 Hz, 3 %%); with the "
              "example's structural damping %.2f m/s at %.3f Hz\n", U, f,
              jd["flutter_speed_mps"].get<double>(), jd["flutter_frequency_hz"].get<double>());
  CHECK(U == Approx(97.0).epsilon(0.03));
  CHECK(f == Approx(8.5).epsilon(0.03));
  CHECK(jd["flutter_speed_mps"].get<double>() > U);  // damping delays flutter
}

TEST_CASE("swirl pk on the seed system: the flutter speed does not depend on the first speed of the sweep, and "
          "the flutter root is the seed's bending-torsion mode with backward whirl", "[regression]") {
  // Until session 25 the p-k sweep jumped from the wind-off roots straight to its first speed;
  // from 120 m/s two modes landed on one root and the flutter (153.0 m/s with the finite-span
  // slope) went unseen. Each mode is now carried from U = 0 in steps of at most 5 m/s.
  const std::string seed = quote(kExamples + "wing_propeller.yaml") + " --finite-span";
  const auto lo = pk_json(seed + " --speeds 60:200:10", "start60");
  const auto hi = pk_json(seed + " --speeds 120:200:10", "start120");
  REQUIRE(!lo["flutter_speed_mps"].is_null());
  REQUIRE(!hi["flutter_speed_mps"].is_null());
  const double a = lo["flutter_speed_mps"], b = hi["flutter_speed_mps"];
  const auto& mk = hi["flutter_mode_at_flutter"];
  const double flap = mk["strain_energy_share"]["flap_bending"], tors = mk["strain_energy_share"]["torsion"];
  std::printf("seed system p-k (finite-span slope): flutter %.4f m/s from 60 m/s, %.4f m/s from 120 m/s (equal "
              "within 1e-7); at flutter: %s, flap %.3f and torsion %.3f of the strain energy (the seed: wing "
              "bending-torsion, backward whirl; each share >= 0.2)\n",
              a, b, mk["description"].get<std::string>().c_str(), flap, tors);
  CHECK(b == Approx(a).epsilon(1e-7));  // the bisection stops at 1e-9 of the speed
  CHECK(hi["shared_roots"].get<int>() == 0);
  CHECK(mk["whirl"] == "backward");
  CHECK(flap >= 0.2);
  CHECK(tors >= 0.2);
}

namespace {
// The seed propeller on a pylon by hand, with the same blade-element derivatives: hub 0.4 m ahead
// of the pivot, q = [theta_y, theta_z], hub motion x = T q, I th'' + s J W th_z' + K th + ... at
// 133 m/s and windmilling; the roots of the two-degree-of-freedom equations.
std::vector<swirl::flutter::PkRoot> seed_pylon_roots(double K_pitch, double K_yaw) {
  using namespace swirl::flutter;
  const double pi = std::numbers::pi, rho = 1.225, U = 133.0, W = 2500 * 2 * pi / 60;
  const double I = 4.99, J = 2.35, h = 0.4;
  PropellerGeometry g;
  g.blades = 4;
  g.radius = 0.9;
  g.hub_radius = 0.18;
  const double xs[] = {0.2, 0.3, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0};
  const double tw[] = {33.52, 25.04, 17.71, 11.50, 6.28, 0.0, -4.87, -7.53};
  for (int i = 0; i < 8; ++i) {
    g.r_over_R.push_back(xs[i]);
    g.chord.push_back(0.12);
    g.pitch_rad.push_back(tw[i] * pi / 180);
  }
  g.rotation_sign = -1;  // counterclockwise seen from the front
  auto with = [&](double col) {
    PropellerGeometry q = g;
    for (double& b : q.pitch_rad) b += col;
    return propeller_derivatives(q, rho, U, W);
  };
  double lo = 0.3, hi = 1.0;  // windmilling: zero torque
  for (int it = 0; it < 80; ++it) (with(0.5 * (lo + hi)).torque > 0 ? hi : lo) = 0.5 * (lo + hi);
  const PropellerDerivatives d = with(0.5 * (lo + hi));
  Eigen::Matrix<double, 4, 2> T;
  T << 0, -h, h, 0, 1, 0, 0, 1;
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(2, 2) * I, C(2, 2), Kq(2, 2);
  Kq << K_pitch, 0, 0, K_yaw;
  C << 0, -J * W, J * W, 0;
  C -= T.transpose() * d.C * T;
  Kq -= T.transpose() * d.K * T;
  const PkSolver pk(M, C, Kq, [](double, double) { return Eigen::MatrixXcd::Zero(2, 2); });
  return pk.structural_roots();
}
}  // namespace

TEST_CASE("swirl pk: static divergence is sought in the range of the sweep, and a range past it says so",
          "[regression]") {
  // Until session 34 a range that began past a divergence reported a speed below it (one bisection
  // from the structure at rest to the first speed)
  const std::string seed = quote(kExamples + "wing_propeller.yaml");
  const auto full = pk_json(seed + " --speeds 60:200:10", "div-full");
  const auto past = pk_json(seed + " --speeds 190:200:10", "div-past");
  const auto one = pk_json(seed + " --speeds 150:150:10", "div-one");
  REQUIRE(!full["divergence_speed_mps"].is_null());
  const double Ud = full["divergence_speed_mps"];
  std::printf("seed system p-k: divergence %.2f m/s over 60-200 m/s; over 190-200 m/s: %s; at 150 m/s alone: %s\n",
              Ud, past["divergence_reason"].get<std::string>().c_str(),
              one["divergence_reason"].get<std::string>().c_str());
  CHECK(Ud > 60.0);
  CHECK(Ud < 190.0);
  CHECK(past["divergence_speed_mps"].is_null());
  CHECK(past["divergence_reason"].get<std::string>().find("already past a static divergence at the lowest speed, 190") !=
        std::string::npos);
  // one speed: its roots, and neither flutter nor divergence between it and itself
  CHECK(one["divergence_speed_mps"].is_null());
  CHECK(one["divergence_reason"] == "no static divergence between 150 and 150 m/s");
  CHECK(one["flutter_speed_mps"].is_null());
  {
    std::ifstream in(fs::path(SWIRL_BINARY_DIR) / "test-scratch" / "div-one" / "out" / "pk.csv");
    std::string line;
    std::getline(in, line);
    int rows = 0;
    while (std::getline(in, line)) {
      ++rows;
      CHECK(line.rfind("150,", 0) == 0);
    }
    std::printf("pk --speeds 150:150:10: %d rows, all at 150 m/s (one per mode kept, 12)\n", rows);
    CHECK(rows == one["structural_modes_kept"].get<int>());
  }
  // the same flutter speed whether the sweep's range reaches divergence or not
  const auto below = pk_json(seed + " --speeds 60:170:10", "div-below");
  REQUIRE(!below["flutter_speed_mps"].is_null());
  CHECK(below["flutter_speed_mps"].get<double>() == Approx(full["flutter_speed_mps"].get<double>()).epsilon(1e-7));
  CHECK(below["divergence_speed_mps"].is_null());
}

TEST_CASE("propeller on a pylon: the beam-model chain equals the two-degree-of-freedom equations", "[regression]") {
  const auto roots = seed_pylon_roots(188000, 188000);

  const fs::path work = scratch("whirl2dof");
  const Output r = run_swirl("pk " + quote(kExamples + "propeller_whirl.yaml") + " --speeds 33:133:100 --out " +
                             quote((work / "out").string()), work);
  REQUIRE(r.code == 0);
  std::ifstream in(work / "out" / "pk.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::pair<double, double>> at133;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (std::stod(cells[0]) == 133.0) at133.emplace_back(std::stod(cells[2]), std::stod(cells[3]));
  }
  REQUIRE(at133.size() == 2);
  REQUIRE(roots.size() == 2);
  for (int m = 0; m < 2; ++m) {
    std::printf("whirl mode %d at 133 m/s: chain %.6f Hz zeta %.6f; 2-DOF equations %.6f Hz zeta %.6f "
                "(seed, DUST: 22.6 / 42.2 Hz, zeta 0.02 %% / 3 %%)\n", m + 1, at133[m].first, at133[m].second,
                roots[m].frequency_hz, roots[m].damping_ratio);
    CHECK(at133[m].first == Approx(roots[m].frequency_hz).epsilon(1e-5));
    CHECK(at133[m].second == Approx(roots[m].damping_ratio).epsilon(1e-4));
  }
}

TEST_CASE("swirl pk --whirl-map: the propeller alone on a rigid mount, neutrally stable at the map's stiffness",
          "[regression]") {
  // The map is of the propeller standing alone (the seed's Fig. 5): the case's wing, when it has
  // one, is clamped. So the seed wing-propeller case (at the standalone case's speed and pylon
  // inertia) gives the standalone case's map, and at the isotropic stiffness found the
  // two-degree-of-freedom equations assembled by hand have a root of zero damping.
  auto map = [](const std::string& args, const std::string& name) {
    const fs::path work = scratch(name);
    const Output r = run_swirl("pk " + args + " --whirl-map --ratios 0.5:1:0.5 --out " + quote((work / "out").string()), work);
    INFO(r.err);
    REQUIRE(r.code == 0);
    std::ifstream in(work / "out" / "whirl_map.csv");
    std::string line;
    std::getline(in, line);
    std::vector<double> kp;
    while (std::getline(in, line)) kp.push_back(std::stod(line.substr(line.find(',') + 1)));
    return kp;
  };
  const auto alone = map(quote(kExamples + "propeller_whirl.yaml"), "wmap_alone");
  const auto wing = map(quote(kExamples + "wing_propeller.yaml") +
                            " --set flow.speed=133 --set propellers.0.mass.pylon_inertia=4.99", "wmap_wing");
  REQUIRE(alone.size() == 2);
  REQUIRE(wing.size() == 2);
  const auto roots = seed_pylon_roots(alone[1], alone[1]);
  double zmin = 1e300;
  for (const auto& m : roots) zmin = std::min(zmin, m.damping_ratio);
  std::printf("whirl map at 133 m/s: isotropic %.1f N m/rad (seed, DUST-identified derivatives: 188 000), "
              "yaw/pitch 0.5: %.1f; with the seed wing clamped: %.1f / %.1f; least damping of the "
              "2-DOF equations at the isotropic value %.2e (0)\n", alone[1], alone[0], wing[1], wing[0], zmin);
  for (int i = 0; i < 2; ++i) CHECK(wing[i] == Approx(alone[i]).epsilon(1e-7));
  CHECK(std::fabs(zmin) < 1e-6);
  // session 35: a map into the folder of an earlier --speeds run leaves no pk.csv of that run
  // beside its own run.json, and the other way round
  const fs::path work = scratch("wmap_stale");
  const std::string base = "pk " + quote(kExamples + "propeller_whirl.yaml") + " --out " + quote((work / "out").string());
  REQUIRE(run_swirl(base + " --speeds 100:110:10", work).code == 0);
  CHECK(fs::exists(work / "out" / "pk.csv"));
  {
    // a propeller alone: the reduced frequency on its tip radius, 0.9 m (it was 0: no chord)
    // speed_mps,mode,frequency_hz,damping_ratio,reduced_frequency,converged,description
    std::ifstream in(work / "out" / "pk.csv");
    std::string header, line;
    std::getline(in, header);
    REQUIRE(header.rfind("speed_mps,mode,frequency_hz,damping_ratio,reduced_frequency,", 0) == 0);
    REQUIRE(std::getline(in, line));
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string cell; v.size() < 5 && std::getline(ls, cell, ',');) v.push_back(std::stod(cell));
    REQUIRE(v.size() == 5);
    const double k = v[4], f = v[2];
    const double ref = 2 * std::numbers::pi * f * 0.9 / v[0];
    std::printf("propeller alone, pk.csv row 1: reduced_frequency %.6g, omega R / U %.6g\n", k, ref);
    CHECK(k == Approx(ref).epsilon(1e-5));
    const auto pj = nlohmann::json::parse(std::ifstream(work / "out" / "pk.json"));
    CHECK(pj["reduced_frequency_length_m"].get<double>() == 0.9);
  }
  REQUIRE(run_swirl(base + " --whirl-map --ratios 1:1:1", work).code == 0);
  std::printf("pk --speeds, then --whirl-map into the same folder: pk.csv %s, pk.json %s, whirl_map.csv %s\n",
              fs::exists(work / "out" / "pk.csv") ? "left" : "removed", fs::exists(work / "out" / "pk.json") ? "left" : "removed",
              fs::exists(work / "out" / "whirl_map.csv") ? "written" : "missing");
  CHECK(!fs::exists(work / "out" / "pk.csv"));
  CHECK(!fs::exists(work / "out" / "pk.json"));
  CHECK(fs::exists(work / "out" / "whirl_map.csv"));
  REQUIRE(run_swirl(base + " --speeds 100:110:10", work).code == 0);
  CHECK(!fs::exists(work / "out" / "whirl_map.csv"));
}

TEST_CASE("swirl pk: bad input exits 2 naming the option or key", "[regression]") {
  const fs::path work = scratch("pkbad");
  const std::string goland = quote(kExamples + "goland.yaml");
  const std::string out = " --out " + quote((work / "out").string());
  const fs::path rigid = work / "rigid.yaml";  // a rigid wing and no propeller: no modes at all
  std::ofstream(rigid) << "flow: {speed: 50.0}\ntime: {dt: 0.001, steps: 10}\nwing: {semi_span: 4.0, chord: 1.0}\n";
  struct Bad { std::string args, message; };
  const std::vector<Bad> bad = {
      {"pk " + quote(rigid.string()) + " --speeds 10:50:10", "nothing to analyse"},
      {"pk " + goland + " --speeds 150:100:5", "--speeds 150:100:5: needs 0 <= A <= B"},
      {"pk " + goland + " --speeds 100:150:5 --ratios 0.5:1:0.5", "--ratios is for --whirl-map"},
      {"pk " + goland + " --speeds 100:150", "--speeds 100:150: expected A:B:STEP"},
      {"pk " + goland + " --speeds 100:150:0", "STEP > 0"},
      {"pk " + goland, "give --speeds"},
      {"pk " + goland + " --whirl-map", "key 'propellers': --whirl-map needs a propeller"},
      {"pk " + goland + " --speeds 100:150:5 --set wing.structure.GJ=-1", "key 'wing.structure.GJ'"},
      {"pk " + quote(kExamples + "propeller_whirl.yaml") + " --whirl-map --set interaction=none",
       "key 'interaction'"},
      {"pk " + quote(kExamples + "propeller_whirl.yaml") + " --whirl-map --derivatives bem",
       "--derivatives bem is for --speeds"},
      {"pk " + goland + " --speeds 100:150:5 --derivatives bem", "key 'propellers': --derivatives bem needs a propeller"},
      // session 34: a windmilling trim at 0 m/s returned a bound of the bisection (-25 deg, -12.7 kN)
      {"pk " + quote(kExamples + "propeller_whirl.yaml") + " --speeds 0:20:10", "starts at 0 m/s, where the windmilling"},
      // and a tiny reduced frequency forced a period of 42 000 s, a run without end
      {"derivatives " + quote(kExamples + "propeller_whirl.yaml") + " --k 1e-6:2e-6:1e-6", "forces a period of"},
      {"pk " + quote(kExamples + "propeller_whirl.yaml") + " --speeds 0:20:10 --derivatives identified --set trim.condition=none "
       "--set propellers.0.collective=30", "--derivatives identified needs speeds above 0 m/s"},
  };
  for (const auto& b : bad) {
    const Output r = run_swirl(b.args + out, work);
    std::printf("  swirl %s -> exit %d: %s", b.args.c_str(), r.code, r.err.c_str());
    INFO(r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find(b.message) != std::string::npos);
    CHECK(!fs::exists(work / "out" / "pk.json"));
  }
}

namespace {
// `swirl derivatives` of the seed propeller at k = 0.05 (extra --set options), and the comparison of
// the identified derivatives with one of its quasi-steady sets (columns 7-8: the strip formulas,
// 9-10: blade-element momentum): the same sign and within `band`; the other set is printed.
struct DerivativeRow {
  std::string motion, load;
  double k, c, qk, qc, bk, bc;
};
std::vector<DerivativeRow> seed_derivatives(const std::string& sets, const std::string& name) {
  const fs::path work = scratch(name);
  const Output r = run_swirl("derivatives " + quote(kExamples + "propeller_whirl.yaml") + " --k 0.05:0.05:1 " + sets +
                                 " --out " + quote((work / "out").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  std::ifstream in(work / "out" / "derivatives.csv");
  std::string line;
  std::getline(in, line);
  REQUIRE(line.find("bem_stiffness,bem_damping") != std::string::npos);
  std::vector<DerivativeRow> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    REQUIRE(f.size() == 12);  // the last: the damping columns' unit, the stiffness unit times s
    CHECK(f[11] == f[6].substr(0, f[6].rfind('/')) + " s" + f[6].substr(f[6].rfind('/')));
    rows.push_back({f[2], f[3], std::stod(f[4]), std::stod(f[5]), std::stod(f[7]), std::stod(f[8]), std::stod(f[9]),
                    std::stod(f[10])});
  }
  REQUIRE(rows.size() == 16);
  return rows;
}
void compare_derivatives(const std::vector<DerivativeRow>& rows, bool against_bem, double band) {
  double kmax = 0, cmax = 0;
  for (const auto& w : rows) {
    kmax = std::max(kmax, std::fabs(w.qk));
    cmax = std::max(cmax, std::fabs(w.qc));
  }
  int compared = 0;
  for (const auto& w : rows)
    for (int part = 0; part < 2; ++part) {
      const double id = part ? w.c : w.k, qs = part ? w.qc : w.qk, bem = part ? w.bc : w.bk, big = part ? cmax : kmax;
      if (std::fabs(qs) < 0.01 * big) continue;  // zero by symmetry in the quasi-steady model
      ++compared;
      const double ref = against_bem ? bem : qs;
      std::printf("  %s from %-5s (%s): identified %11.4f, strip formulas %11.4f (%+.1f %%), blade-element momentum "
                  "%11.4f (%+.1f %%)\n", w.load.c_str(), w.motion.c_str(), part ? "damping" : "stiffness", id, qs,
                  100 * (id / qs - 1), bem, 100 * (id / bem - 1));
      CHECK(id * ref > 0);
      CHECK(std::fabs(id / ref - 1) <= band);
    }
  std::printf("%d derivatives compared at k = 0.05 against the %s (limit: same sign, %.0f %%)\n", compared,
              against_bem ? "blade-element-momentum set" : "strip formulas", 100 * band);
  CHECK(compared >= 12);
}
}  // namespace

TEST_CASE("identified propeller derivatives agree in sign and within 25 % with the quasi-steady ones at low k, "
          "blade elements under the quasi-steady formulas' assumptions (no tip loss, no swirl)", "[validation]") {
  // The strip formulas (propeller_derivatives.hpp) have no tip loss, no swirl and no induced flow.
  // The blade-element rotor identified here is given the same assumptions (its uniform Pitt-Peters
  // inflow is the only difference left), so the comparison tests the identification.
  compare_derivatives(seed_derivatives("--set propellers.0.blade_elements.tip_loss=false "
                                       "--set propellers.0.blade_elements.swirl=false", "derivatives"),
                      false, 0.25);
}

TEST_CASE("identified propeller derivatives with the default losses and swirl agree in sign and within 25 % with "
          "the quasi-steady blade-element-momentum ones at low k", "[validation]") {
  // With the hybrid mode's defaults (Prandtl tip and hub loss, swirl) the identified derivatives
  // are 34-37 % below the strip formulas, which have no induced flow. The quasi-steady
  // blade-element-momentum set (local momentum per element and azimuth with the same losses: the
  // actuator disc's quasi-steady limit, which the Pitt-Peters rotor approximates; built
  // independently of it) is the reference.
  compare_derivatives(seed_derivatives("", "derivatives_losses"), true, 0.25);
}

TEST_CASE("derivatives identified from the lifting-line rotor and its particle wake: the four-blade rotor's "
          "axisymmetry, and the quasi-steady signs", "[validation][slow]") {
  // interaction: fully_coupled identifies with the lifting-line rotor (coarse here: 8 strips,
  // dt 1 ms, k = 1). A four-blade rotor in axial flow maps onto itself by a quarter turn, which
  // takes y to z and pitch to yaw: dF_z/dz = dF_y/dy, dF_z/dtheta_y = -dF_y/dtheta_z, dM_z/dtheta_z
  // = dM_y/dtheta_y, ... exactly when the forced runs are rotated copies of each other (limit 1e-3
  // of the largest entry: the wake's particles are summed by the fast multipole method, whose
  // tree is not rotation invariant). The principal derivatives keep the quasi-steady signs.
  const fs::path work = scratch("derivatives_lines");
  const Output r = run_swirl("derivatives " + quote(kExamples + "propeller_whirl.yaml") +
                                 " --k 1:1:1 --set interaction=fully_coupled --set time.dt=0.001"
                                 " --set propellers.0.aero_mesh.radial=8 --out " + quote((work / "out").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  std::ifstream in(work / "out" / "derivatives.csv");
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::array<double, 4>> d;  // "load/motion" -> stiffness, damping, qs stiffness, qs damping
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    d[f[3] + "/" + f[2]] = {std::stod(f[4]), std::stod(f[5]), std::stod(f[7]), std::stod(f[8])};
  }
  REQUIRE(d.size() == 16);
  double kmax = 0, cmax = 0;
  for (const auto& [key, v] : d) {
    kmax = std::max(kmax, std::fabs(v[0]));
    cmax = std::max(cmax, std::fabs(v[1]));
  }
  // (a, b, sign): a = sign * b under the quarter turn
  const std::vector<std::tuple<std::string, std::string, double>> pairs = {
      {"F_z/z_hub", "F_y/y_hub", 1}, {"F_z/y_hub", "F_y/z_hub", -1}, {"F_z/theta_y", "F_y/theta_z", -1},
      {"F_z/theta_z", "F_y/theta_y", 1},   {"M_z/z_hub", "M_y/y_hub", 1}, {"M_z/y_hub", "M_y/z_hub", -1},
      {"M_z/theta_y", "M_y/theta_z", -1},  {"M_z/theta_z", "M_y/theta_y", 1}};
  double worst = 0;
  for (const auto& [a, b, sg] : pairs) {
    worst = std::max(worst, std::fabs(d[a][0] - sg * d[b][0]) / kmax);
    worst = std::max(worst, std::fabs(d[a][1] - sg * d[b][1]) / cmax);
  }
  std::printf("lifting-line derivatives at k = 1: quarter-turn symmetry holds to %.1e of the largest entry (limit 1e-3)\n",
              worst);
  CHECK(worst <= 1e-3);
  for (const std::string key : {"F_z/theta_y", "M_y/theta_z"}) {
    std::printf("  %-9s stiffness %10.2f, quasi-steady %10.2f\n", key.c_str(), d[key][0], d[key][2]);
    CHECK(d[key][0] * d[key][2] > 0);
  }
  for (const std::string key : {"F_y/y_hub", "M_y/theta_y"}) {
    std::printf("  %-9s damping   %10.3f, quasi-steady %10.3f\n", key.c_str(), d[key][1], d[key][3]);
    CHECK(d[key][1] * d[key][3] > 0);
  }
  const auto j = nlohmann::json::parse(slurp(work / "out" / "run.json"));
  CHECK(j["derivatives"]["rotor_model"].get<std::string>().find("lifting lines") != std::string::npos);
  // identified at the lifting lines' own windmilling trim (since session 29; they had flown at the
  // blade elements' collective): the trim's last revolution within its torque tolerance, 2e-5 rho
  // n^2 D^5 = 0.80 N m, and that collective reported
  const auto& last = j["lifting_line_trim"]["history"].back();
  const double n = 2500.0 / 60.0, tol = 2e-5 * 1.225 * n * n * std::pow(1.8, 5);
  std::printf("  lifting-line trim: %d revolutions, collective %.4f deg (blade elements %.4f deg), last torque %.3f N m "
              "(limit %.3f)\n", j["lifting_line_trim"]["revolutions"].get<int>(), j["derivatives"]["collective_deg"].get<double>(),
              j["derivatives"]["blade_element_collective_deg"].get<double>(), last["torque_Nm"].get<double>(), tol);
  CHECK(std::fabs(last["torque_Nm"].get<double>()) <= tol);
  CHECK(j["derivatives"]["collective_deg"].get<double>() == Approx(last["collective_deg"].get<double>()).epsilon(1e-12));
  // and it is swirl trim's trim of the same lifting lines (the same rules, wake box and step; the
  // hub elsewhere, so the fast multipole tree differs: limit 1e-4 deg)
  const Output t = run_swirl("trim " + quote(kExamples + "propeller_whirl.yaml") +
                                 " --set interaction=fully_coupled --set time.dt=0.001 --set propellers.0.aero_mesh.radial=8 -q"
                                 " --out " + quote((work / "trim").string()), work);
  REQUIRE(t.code == 0);
  const auto tj = nlohmann::json::parse(slurp(work / "trim" / "trim.json"));
  const double trim_col = tj["propellers"][0]["collective_deg"];
  std::printf("  swirl trim: %.6f deg, swirl derivatives: %.6f deg (limit 1e-4 deg)\n", trim_col,
              j["derivatives"]["collective_deg"].get<double>());
  CHECK(std::fabs(j["derivatives"]["collective_deg"].get<double>() - trim_col) <= 1e-4);
}

TEST_CASE("swirl pk --derivatives identified: the standalone propeller's whirl flutter with the "
          "identified derivatives, beside the quasi-steady and the blade-element-momentum ones", "[validation][slow]") {
  // The identified derivatives of this rotor (blade elements with the default losses and swirl)
  // are 34-37 % smaller than the quasi-steady strip formulas (12-18 % without losses and swirl,
  // test above; induced inflow, tip loss and drag weaken them), so the aerodynamic
  // destabilisation of the backward whirl mode is weaker and its flutter speed higher: the ratio
  // must exceed 1, and stay within 10 % (the whirl speed is set mostly by the stiffness).
  const std::string args = quote(kExamples + "propeller_whirl.yaml") + " --speeds 130:160:30 -q";
  const auto qs = pk_json(args, "pk_qs");
  const auto id = pk_json(args + " --derivatives identified", "pk_id");
  CHECK(qs["propeller_derivatives"]["kind"] == "quasi-steady");
  CHECK(id["propeller_derivatives"]["kind"] == "identified");
  REQUIRE(qs["flutter_speed_mps"].is_number());
  REQUIRE(id["flutter_speed_mps"].is_number());
  const double vq = qs["flutter_speed_mps"].get<double>(), vi = id["flutter_speed_mps"].get<double>();
  std::printf("standalone propeller whirl flutter: %.2f m/s (identified derivatives) against %.2f m/s "
              "(quasi-steady): ratio %.4f (expected 1 .. 1.10)\n", vi, vq, vi / vq);
  CHECK(vi / vq > 1.0);
  CHECK(vi / vq < 1.10);
  CHECK(id["flutter_mode"] == qs["flutter_mode"]);
  // the quasi-steady blade-element-momentum set is the identified derivatives' quasi-steady
  // counterpart (measured -4.5 .. +1.7 % from them at k = 0.05; the tests above ask 25 %); the whirl
  // mode flutters near k = w R / U = 0.8, where the identified ones also carry the inflow's lag:
  // the two flutter speeds within 5 %
  const auto bm = pk_json(args + " --derivatives bem", "pk_bem");
  CHECK(bm["propeller_derivatives"]["kind"] == "bem");
  REQUIRE(bm["flutter_speed_mps"].is_number());
  const double vb = bm["flutter_speed_mps"].get<double>();
  std::printf("standalone propeller whirl flutter: %.2f m/s (quasi-steady blade-element momentum) against %.2f m/s "
              "(identified): ratio %.4f (limit 0.95 .. 1.05)\n", vb, vi, vb / vi);
  CHECK(std::fabs(vb / vi - 1) < 0.05);
  CHECK(bm["flutter_mode"] == id["flutter_mode"]);
}
