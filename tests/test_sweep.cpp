// Time-domain flutter sweeps through the swirl program: parallel runs and skipping, the critical
// mode, static divergence, and the validation sweeps (F2, the seed system).
#include "cli_util.hpp"
#include "coupled_cases.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace swirl_test;

TEST_CASE("swirl sweep: one run per speed in parallel, finished speeds skipped, flutter.json", "[regression]") {
  const fs::path work = scratch("sweep");
  const fs::path file = write_light_sweep(work, "10, 15, 20", "0.05");
  const std::string cmd = "sweep " + quote(file.string()) + " -j 2 --set time.steps=48 --out " + quote((work / "out").string());
  const Output r = run_swirl(cmd, work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* v : {"10", "15", "20"}) CHECK(fs::exists(work / "out" / (std::string("speed_") + v) / "history.csv"));
  std::ifstream in(work / "out" / "flutter.json");
  const auto j = nlohmann::json::parse(in);
  CHECK(j.contains("flutter_speed_mps"));
  CHECK(j["critical"].size() == 3);
  std::vector<std::string> names;
  const auto rows = read_rows(work / "out" / "sweep.csv", names);
  int critical = 0;
  for (const auto& row : rows) critical += row[col(names, "critical")] == 1.0;
  std::printf("sweep of the light wing: %zu modes in sweep.csv, %d critical; flutter %s\n", rows.size(), critical,
              j["flutter_speed_mps"].dump().c_str());
  CHECK(critical == 3);
  const Output again = run_swirl(cmd, work);
  CHECK(again.code == 0);
  CHECK(again.err.find("already done") != std::string::npos);
  CHECK(again.err.find("running it again") == std::string::npos);
  // the sweep section is not the runs': another window re-analyses the finished runs
  const Output window = run_swirl(cmd + " --set sweep.t_start=0.06", work);
  CHECK(window.code == 0);
  CHECK(window.err.find("running it again") == std::string::npos);
  CHECK(window.err.find("20 m/s already done") != std::string::npos);
  // a changed case runs every speed again: the finished runs are of another case
  const Output changed = run_swirl(cmd + " --set excitation.force=2000", work);
  INFO(changed.err);
  CHECK(changed.code == 0);
  CHECK(changed.err.find("already done") == std::string::npos);
  CHECK(changed.err.find("'excitation.force' differs); running it again") != std::string::npos);
  const auto j2 = nlohmann::json::parse(std::ifstream(work / "out" / "speed_15" / "run.json"));
  std::printf("after --set excitation.force=2000: speed_15's run.json has force %s N\n",
              j2["case"]["excitation"]["force"].dump().c_str());
  CHECK(j2["case"]["excitation"]["force"].get<double>() == 2000.0);
  // a speed finished by another build runs again (an upgrade may change its numbers); the others stay
  {
    const fs::path json = work / "out" / "speed_15" / "run.json";
    auto old = nlohmann::json::parse(std::ifstream(json));
    old["git_commit"] = "0123456789ab";
    old["build"] = std::string(old["swirl_version"]) + " (commit 0123456789ab)";
    std::ofstream(json) << old.dump(2);
  }
  const Output upgraded = run_swirl(cmd + " --set excitation.force=2000", work);
  INFO(upgraded.err);
  CHECK(upgraded.code == 0);
  CHECK(upgraded.err.find("15 m/s in") != std::string::npos);
  CHECK(upgraded.err.find("(commit 0123456789ab), this is swirl") != std::string::npos);
  CHECK(upgraded.err.find("10 m/s already done") != std::string::npos);
  CHECK(upgraded.err.find("20 m/s already done") != std::string::npos);
  const auto j3 = nlohmann::json::parse(std::ifstream(work / "out" / "speed_15" / "run.json"));
  std::printf("speed_15 of commit 0123456789ab ran again: its run.json now has commit %s\n",
              j3["git_commit"].dump().c_str());
  CHECK(j3["git_commit"] != "0123456789ab");
  // a sweep needs an excitation
  std::ofstream(work / "noexc.yaml") << std::string(kWing) + kLightBeam +
      "sweep: {speeds: [10, 15]}\n";
  const Output bad = run_swirl("sweep " + quote((work / "noexc.yaml").string()) + " --out " + quote((work / "bad").string()), work);
  CHECK(bad.code == 2);
  CHECK(bad.err.find("key 'excitation'") != std::string::npos);
}

TEST_CASE("swirl sweep: beyond the crossing the critical mode is the least damped near the flutter frequency",
          "[regression]") {
  // Finished runs written by hand (the sweep skips them and only reads them): at 10 / 20 / 30 m/s
  // a mode of 10 / 9.9 / 9.6 Hz with damping ratio +2 / -1 / -3 % on heave and pitch, and at 30 m/s
  // also a fragment of 3 % of its amplitude at 9.85 Hz and +0.6 %, nearer the flutter frequency
  // (as the seed system's 165 m/s run had). Exact references: flutter where the damping is zero,
  // 10 + 10 * 2/3 = 16.67 m/s (within 0.01 m/s), and the critical modes of the three speeds that
  // mode, not the fragment (frequency within 0.005 Hz, the damped one being 0.05 % lower at 3 %;
  // damping ratio within 1e-4).
  const fs::path work = scratch("sweep_critical");
  const fs::path file = write_light_sweep(work, "10, 20, 30", "0.0");
  const double pi = std::numbers::pi, dt = 0.002;
  const std::map<int, double> zeta = {{10, 0.02}, {20, -0.01}, {30, -0.03}};
  const std::map<int, double> freq = {{10, 10.0}, {20, 9.9}, {30, 9.6}};
  for (const auto& [v, z] : zeta) {
    const fs::path dir = work / "out" / ("speed_" + std::to_string(v));
    fs::create_directories(dir);
    std::ofstream(dir / "run.json") << R"({"status": "completed"})";
    std::ofstream h(dir / "history.csv");
    h.precision(17);
    h << "time_s,tip_heave_m,tip_pitch_rad\n";
    const double w = 2 * pi * freq.at(v), wf = 2 * pi * 9.85;
    for (int i = 0; i <= 400; ++i) {
      const double t = i * dt, wd = w * std::sqrt(1 - z * z);
      const double a = std::exp(-z * w * t), af = v == 30 ? 0.03 * std::exp(-0.006 * wf * t) : 0.0;
      h << t << "," << 1e-3 * a * std::sin(wd * t) + 1e-3 * af * std::sin(wf * t + 1.0) << ","
        << 2e-3 * a * std::cos(wd * t) + 2e-3 * af * std::cos(wf * t + 0.3) << "\n";
    }
  }
  const Output r = run_swirl("sweep " + quote(file.string()) + " -q --out " + quote((work / "out").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  std::ifstream in(work / "out" / "flutter.json");
  const auto j = nlohmann::json::parse(in);
  REQUIRE(j["flutter_speed_mps"].is_number());
  const double vf = j["flutter_speed_mps"];
  std::printf("synthetic sweep: flutter %.4f m/s (reference 16.6667); critical modes", vf);
  REQUIRE(j["critical"].size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    const double f = j["critical"][k]["frequency_hz"], z = j["critical"][k]["damping_ratio"];
    std::printf(" %.4f Hz %.4f %%", f, 100 * z);
    CHECK(f == Approx(std::next(freq.begin(), static_cast<long>(k))->second).margin(5e-3));
    CHECK(z == Approx(std::next(zeta.begin(), static_cast<long>(k))->second).margin(1e-4));
  }
  std::printf(" (references 10 / 9.9 / 9.6 Hz at +2 / -1 / -3 %%, within 0.005 Hz and 0.01 points; flutter "
              "within 0.01 m/s)\n");
  CHECK(vf == Approx(10.0 + 10.0 * 2.0 / 3.0).margin(1e-2));
}

TEST_CASE("swirl sweep finds static divergence: a growing real pole, bracket and speed, no flutter from diverging runs",
          "[regression]") {
  // The light wing with its centre of gravity ahead of the elastic axis (no flutter) and the axis
  // at 40 % chord: strip p-k puts divergence at 51.6 m/s (2 pi), 57.7 m/s with the finite-span
  // slope. The lattice's 3D flow unloads the tip, so its divergence lies above strip theory's.
  // Above divergence the twist grows without oscillating: the sweep must report divergence there,
  // not fit those runs for flutter. A coarse sweep (5 m/s, 1 s runs), a fine one (1 m/s, 3 s) and
  // the coarse one at 1 deg incidence must agree on the divergence speed within 1.5 %.
  const fs::path work = scratch("sweep_divergence");
  std::string text = std::string(kWing) +
      "  structure: {elements: 8, elastic_axis: 0.40, cg: 0.30, mass_per_length: 8.0, inertia_per_length: 0.8,\n"
      "              EI_flap: 2.0e4, EI_lag: 2.0e6, GJ: 1.0e4}\n"
      "excitation: {station: tip, force: 200, duration: 0.05, chord_offset: -0.25}\n"
      "sweep: {speeds: [55, 60, 65, 70, 75, 80], monitor: [tip_heave, tip_pitch], t_start: 0.05}\n" + kWake;
  text.replace(text.find("alpha: 5.0"), 10, "alpha: 0.0");
  const fs::path file = work / "div.yaml";
  std::ofstream(file) << text;
  const Output pk = run_swirl("pk " + quote(file.string()) + " --speeds 10:120:2 --out " + quote((work / "pk").string()), work);
  INFO(pk.err);
  REQUIRE(pk.code == 0);
  std::ifstream pin(work / "pk" / "pk.json");
  const auto pj = nlohmann::json::parse(pin);
  REQUIRE(pj["divergence_speed_mps"].is_number());
  REQUIRE(pj["flutter_speed_mps"].is_null());
  const double v_strip = pj["divergence_speed_mps"];

  const auto sweep = [&](const std::string& name, const std::string& sets) {
    const Output r = run_swirl("sweep " + quote(file.string()) + " -j 2 " + sets + " --out " + quote((work / name).string()), work);
    INFO(r.err);
    REQUIRE(r.code == 0);
    std::ifstream in(work / name / "flutter.json");
    return nlohmann::json::parse(in);
  };
  const auto coarse = sweep("coarse", "--set time.steps=60");
  const auto fine = sweep("fine", "--set time.steps=180 --set \"sweep.speeds=[64, 65, 66, 67, 68, 70]\"");
  REQUIRE(coarse["divergence_speed_mps"].is_number());
  REQUIRE(fine["divergence_speed_mps"].is_number());
  const double vc = coarse["divergence_speed_mps"], vf = fine["divergence_speed_mps"];
  const auto& br = coarse["divergence"]["bracket"];
  std::printf("static divergence of the light wing: time domain %.2f m/s (5 m/s steps, bracket %s) and %.2f m/s "
              "(1 m/s steps), %+.2f %% (limit 1.5 %%); strip p-k %.2f m/s (below)\n",
              vc, br.dump().c_str(), vf, 100.0 * (vc / vf - 1.0), v_strip);
  CHECK(std::fabs(vc / vf - 1.0) <= 0.015);
  CHECK(vc > v_strip);
  // at 1 deg incidence the histories carry a static offset beside the divergence: the same speed
  const auto tilted = sweep("alpha1", "--set time.steps=60 --set flow.alpha=1.0");
  REQUIRE(tilted["divergence_speed_mps"].is_number());
  const double va = tilted["divergence_speed_mps"];
  std::printf("the same at 1 deg incidence (an offset in the histories): %.2f m/s, %+.2f %% from the fine sweep (limit 1.5 %%)\n",
              va, 100.0 * (va / vf - 1.0));
  CHECK(std::fabs(va / vf - 1.0) <= 0.015);
  CHECK(br[0].get<double>() <= vc);
  CHECK(vc <= br[1].get<double>());
  CHECK(coarse["flutter_speed_mps"].is_null());
  int diverging = 0;
  for (const auto& k : coarse["critical"]) diverging += k["diverging"].get<bool>();
  CHECK(diverging >= 1);
  // every speed above the bracket diverges and is flagged in sweep.csv as a growing real pole
  std::vector<std::string> names;
  const auto rows = read_rows(work / "coarse" / "sweep.csv", names);
  int growing = 0;
  for (const auto& row : rows)
    growing += row[col(names, "frequency_hz")] == 0.0 && row[col(names, "critical")] == 1.0 && row[col(names, "rate_per_s")] > 0.0;
  CHECK(growing == diverging);
}

TEST_CASE("F2: the Goland wing's time-marching flutter (lattice, particle wake, beam) near 166 m/s, not dependent on dt",
          "[validation][slow]") {
  // VALIDATION.md F2: SHARPy's 3D unsteady lattice (16 x 32 panels) near 166 m/s, within 6 % and
  // above strip theory's 147 m/s at rho = 1.02 (derived; the p-k below recomputes it), at 70 rad/s
  // within 5 %. examples/goland.yaml: 16 x 8 lattice, dt 1.5 ms, 0.6 s per speed, 150..180 m/s.
  // The same sweep at dt 1 ms must agree to 1 %: the lattice's shedding once made F2 drift
  // 158 / 165 / 169 m/s at 1.5 / 1 / 0.75 ms.
  const fs::path work = scratch("f2");
  const std::string goland = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/goland.yaml");
  auto flutter = [&](const std::string& sets, const std::string& out) {
    const Output r = run_swirl("sweep " + goland + " -j 2 -q" + sets + " --out " + quote((work / out).string()), work);
    INFO(r.err);
    REQUIRE(r.code == 0);
    std::ifstream in(work / out / "flutter.json");
    const auto j = nlohmann::json::parse(in);
    REQUIRE(j["flutter_speed_mps"].is_number());
    return std::pair<double, double>{j["flutter_speed_mps"].get<double>(),
                                     2.0 * std::numbers::pi * j["flutter_frequency_hz"].get<double>()};
  };
  const auto [U, w] = flutter("", "dt1.5ms");
  const auto [U1, w1] = flutter(" --set time.dt=0.001", "dt1ms");
  const Output pk = run_swirl("pk " + goland + " --speeds 100:200:5 -q --out " + quote((work / "pk").string()), work);
  INFO(pk.err);
  REQUIRE(pk.code == 0);
  std::ifstream in(work / "pk" / "pk.json");
  const auto jpk = nlohmann::json::parse(in);
  REQUIRE(jpk["flutter_speed_mps"].is_number());
  const double Us = jpk["flutter_speed_mps"].get<double>();
  std::printf("F2 Goland, rho 1.02, time marching: flutter %.2f m/s at %.2f rad/s (dt 1.5 ms), %.2f m/s at %.2f "
              "rad/s (dt 1 ms); reference 166 m/s (6 %%), 70 rad/s (5 %%), above strip theory's %.2f m/s\n",
              U, w, U1, w1, Us);
  CHECK(U == Approx(166.0).epsilon(0.06));
  CHECK(w == Approx(70.0).epsilon(0.05));
  CHECK(U > Us);
  CHECK(U1 == Approx(U).epsilon(0.01));
  CHECK(w1 == Approx(w).epsilon(0.01));
}

TEST_CASE("the seed system flutters in a wing bending-torsion mode near 10 Hz with backward whirl before divergence",
          "[validation][slow]") {
  // The seed (VALIDATION.md): flutter of a wing bending-torsion mode at 9.9-10.1 Hz with the
  // propeller whirling backward (elliptically), the propeller raising the standalone wing's
  // flutter speed (93-95 m/s) to about 133 m/s. examples/wing_propeller.yaml (its header gives the
  // reconstruction's deviations), hybrid windmilling, the example's 24 x 12 lattice and 1 ms steps,
  // 1 s per speed. Limits: a flutter speed (found only below any divergence bracket); the
  // frequency within 10 % of 10 Hz; backward whirl (circularity below -0.1) at both speeds of the
  // bracket; the flutter speed above the wing alone's (p-k with the finite-span lift slope).
  const fs::path work = scratch("seed_flutter");
  const std::string seed = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/wing_propeller.yaml");
  const Output r = run_swirl("sweep " + seed + " -j 2 -q --set interaction=hybrid --set wing.aero_mesh.model=vortex_lattice"
                             " --set \"sweep.speeds=[155, 160, 165, 170]\" --out " + quote((work / "hyb").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  std::ifstream in(work / "hyb" / "flutter.json");
  const auto j = nlohmann::json::parse(in);
  REQUIRE(j["flutter_speed_mps"].is_number());
  const double U = j["flutter_speed_mps"], f = j["flutter_frequency_hz"];
  const double lo = j["bracket"][0], hi = j["bracket"][1];
  double cmax = -std::numeric_limits<double>::infinity();
  int at_bracket = 0;
  for (const auto& k : j["critical"]) {
    const double v = k["speed_mps"];
    std::printf("  %.0f m/s: critical %.4f Hz, damping %.5f, whirl %s (%+.3f)\n", v, k["frequency_hz"].get<double>(),
                k["damping_ratio"].get<double>(), k["whirl"].is_string() ? k["whirl"].get<std::string>().c_str() : "-",
                k["whirl_circularity"].is_number() ? k["whirl_circularity"].get<double>() : 0.0);
    if (v == lo || v == hi) {
      REQUIRE(k["whirl_circularity"].is_number());
      cmax = std::max(cmax, k["whirl_circularity"].get<double>());
      ++at_bracket;
    }
  }
  const Output pk = run_swirl("pk " + seed + " --wing-alone --finite-span --speeds 40:160:1 -q --out " +
                                  quote((work / "pk").string()), work);
  REQUIRE(pk.code == 0);
  std::ifstream pin(work / "pk" / "pk.json");
  const double Uw = nlohmann::json::parse(pin)["flutter_speed_mps"].get<double>();
  std::printf("seed system, hybrid, lattice: flutter %.2f m/s at %.3f Hz (seed: 9.9-10.1 Hz, limit 10 %% of 10 Hz), "
              "bracket %.0f / %.0f m/s, whirl circularity at most %+.3f there (backward below -0.1); divergence %s; "
              "the wing alone (p-k, finite span) %.2f m/s\n", U, f, lo, hi, cmax,
              j["divergence_speed_mps"].is_number() ? std::to_string(j["divergence_speed_mps"].get<double>()).c_str()
                                                    : "none in the sweep", Uw);
  // a flutter speed at all is the check that flutter comes before divergence: the sweep seeks
  // flutter only below a divergence bracket
  CHECK(f == Approx(10.0).epsilon(0.10));
  CHECK(at_bracket == 2);
  CHECK(cmax < -0.1);
  CHECK(U > Uw);
}

TEST_CASE("whirl flutter of the propeller alone on its pylon: the time-domain sweep against p-k with the same rotor",
          "[validation][slow]") {
  // examples/propeller_whirl_sweep.yaml: the seed propeller on its pylon springs (188 000 N m/rad),
  // blade elements with Pitt-Peters inflow, excited at the hub. References:
  // - without aerodynamics (density 1e-6) the two whirl modes of S4's formula, undamped: the
  //   frequencies within 0.5 %, |zeta| < 1e-4 (the structure's integration and the coupling);
  // - with them, `swirl pk --derivatives identified` (derivatives identified by forced motion of
  //   the same rotor model, revolution-averaged, at k = 0.1, 0.5, 1; p-k at 150 and 160 m/s and
  //   bisection): the flutter speed within 5 %, the flutter frequency within 1 %, backward whirl
  //   in both. (The two differ in the blades' sampling, four at their own azimuths against the
  //   revolution's mean, and in p-k's derivatives interpolated in k: measured -2.5 %.)
  const fs::path work = scratch("pylon_whirl");
  const std::string file = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/propeller_whirl_sweep.yaml");
  {
    const Output r = run_swirl("sweep " + file + " -j 2 -q --set flow.density=1e-6 --set 'sweep.speeds=[145]' --out " +
                                   quote((work / "vacuum").string()), work);
    INFO(r.err);
    REQUIRE(r.code == 0);
    std::vector<std::string> names;
    const auto rows = read_rows(work / "vacuum" / "sweep.csv", names);
    const double K = 188000, Ip = 4.99, Ix = 2.35, W = 2500 * 2 * std::numbers::pi / 60;
    const double g = Ix * W / (2 * Ip), root = std::sqrt(g * g + K / Ip);
    const double fb = (root - g) / (2 * std::numbers::pi), ff = (root + g) / (2 * std::numbers::pi);
    REQUIRE(rows.size() >= 2);
    for (const auto& row : rows) {
      const double f = row[col(names, "frequency_hz")], z = row[col(names, "damping_ratio")];
      const double ref = std::abs(f - fb) < std::abs(f - ff) ? fb : ff;
      std::printf("pylon whirl without aerodynamics: %.4f Hz (S4's formula %.4f Hz, %+.3f %%), damping ratio %.2e "
                  "(limit 1e-4)\n", f, ref, 100 * (f / ref - 1), z);
      CHECK(std::abs(f / ref - 1) < 0.005);
      CHECK(std::abs(z) < 1e-4);
    }
  }
  const Output r = run_swirl("sweep " + file + " -j 2 -q --out " + quote((work / "td").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  std::ifstream in(work / "td" / "flutter.json");
  const auto j = nlohmann::json::parse(in);
  REQUIRE(j["flutter_speed_mps"].is_number());
  const Output p = run_swirl("pk " + file + " --speeds 150:160:10 --derivatives identified -q --out " +
                                 quote((work / "pk").string()), work);
  INFO(p.err);
  REQUIRE(p.code == 0);
  std::ifstream pin(work / "pk" / "pk.json");
  const auto pj = nlohmann::json::parse(pin);
  REQUIRE(pj["flutter_speed_mps"].is_number());
  const double v = j["flutter_speed_mps"], vp = pj["flutter_speed_mps"];
  const double f = j["flutter_frequency_hz"], fp = pj["flutter_frequency_hz"];
  std::string whirl;
  for (const auto& k : j["critical"])
    if (k["speed_mps"] == 155.0) whirl = k["whirl"];
  std::printf("propeller whirl flutter: time domain %.2f m/s at %.3f Hz (%s whirl at 155 m/s), p-k identified %.2f m/s "
              "at %.3f Hz: %+.2f %% (limit 5 %%), %+.2f %% (limit 1 %%)\n", v, f, whirl.c_str(), vp, fp,
              100 * (v / vp - 1), 100 * (f / fp - 1));
  CHECK(std::abs(v / vp - 1) < 0.05);
  CHECK(std::abs(f / fp - 1) < 0.01);
  CHECK(whirl == "backward");
  CHECK(pj["flutter_mode_at_flutter"]["whirl"] == "backward");
}

TEST_CASE("swirl sweep stopped by a signal stops the runs in progress with it", "[regression]") {
  // session 35, from a bug hunt: SIGTERM to the sweep (a scheduler's time limit) left its
  // `swirl run` children running on into the output folder as orphans
  const fs::path work = scratch("sweep_signal");
  const fs::path out = work / "out";
  const std::string cmd = "timeout --foreground -s TERM 3 '" + std::string(SWIRL_EXE) + "' sweep " +
                          quote(std::string(SWIRL_SOURCE_DIR) + "/examples/propeller_whirl_sweep.yaml") +
                          " -j 2 --set time.duration=20 --set 'sweep.speeds=[150, 160]' --out " + quote(out.string()) +
                          " > " + quote((work / "err.txt").string()) + " 2>&1";
  const int status = std::system(cmd.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  // (--foreground: timeout signals the sweep alone, not its process group, as a user's kill does;
  // the old sweep then left both runs behind.) Any run still going on this folder? timeout's own
  // exit code is 124 when it had to stop the command.
  // ([s]: the pattern does not match the probe's own shell, whose command line holds it)
  const std::string probe = "pgrep -f '[s]wirl run .*sweep_signal/out' > /dev/null";
  const bool orphans = std::system(probe.c_str()) == 0;
  const std::string err = slurp(work / "err.txt");
  std::printf("sweep stopped by SIGTERM after 3 s: exit %d, runs left running: %s; %s", code, orphans ? "yes" : "none",
              err.substr(err.rfind("swirl:") == std::string::npos ? 0 : err.rfind("swirl:")).c_str());
  CHECK(code == 124);
  CHECK(!orphans);
  CHECK(err.find("sweep: stopped by signal 15") != std::string::npos);
}
