// The swirl program as users meet it: exit codes, error messages naming file, line and key, and
// no output written on bad input.
#include "cli_util.hpp"
#include "coupled_cases.hpp"

#include "swirl/aero/panels.hpp"
#include "swirl/aero/polar.hpp"
#include "swirl/aero/uvlm.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;
using namespace swirl_test;

TEST_CASE("every malformed case file exits 2, names line and key, and writes nothing", "[regression]") {
  const fs::path dir = fs::path(SWIRL_SOURCE_DIR) / "tests" / "cases" / "bad";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::printf("%zu malformed case files (the issue asks for at least 15)\n", files.size());
  REQUIRE(files.size() >= 15);
  for (const auto& f : files) {
    const fs::path work = scratch("bad-" + f.stem().string());
    const fs::path out = work / "out";
    const Output r = run_swirl("run " + quote(f.string()) + " --out " + quote(out.string()), work);
    INFO(f.filename().string() << " -> exit " << r.code << ": " << r.err);
    std::printf("  %-28s exit %d  %s", f.filename().string().c_str(), r.code, r.err.c_str());
    CHECK(r.code == 2);
    CHECK(r.err.rfind("swirl: error: ", 0) == 0);
    CHECK(r.err.find(f.string()) != std::string::npos);  // names the file
    CHECK(!fs::exists(out));                             // nothing written
    // and `swirl check` rejects it as well: a case that passes the check is one that runs
    const Output k = run_swirl("check " + quote(f.string()), work);
    INFO("swirl check -> exit " << k.code << ": " << k.err);
    CHECK(k.code == 2);
    // every "# expect: TEXT" line of the file must appear in the message
    std::ifstream in(f, std::ios::binary);
    std::string line;
    int expects = 0;
    while (std::getline(in, line))
      if (line.rfind("# expect: ", 0) == 0) {
        ++expects;
        const std::string want = line.substr(10);
        INFO("expected: " << want);
        CHECK(r.err.find(want) != std::string::npos);
      }
    CHECK(expects >= 1);
  }
}

TEST_CASE("overrides by --set are checked like the file and named in errors", "[regression]") {
  const std::string good = quote(std::string(SWIRL_SOURCE_DIR) + "/tests/cases/good.yaml");
  const fs::path work = scratch("set");
  Output r = run_swirl("check " + good + " --set propellers.0.collective=40 --set flow.speed=133", work);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["propellers"][0]["collective"].get<double>() == 40.0);
  CHECK(j["flow"]["speed"].get<double>() == 133.0);
  CHECK(j["flow"]["density"].get<double>() == 1.225);  // untouched values keep theirs

  r = run_swirl("check " + good + " --set flow.speed=-3", work);
  std::printf("--set flow.speed=-3 -> exit %d: %s", r.code, r.err.c_str());
  CHECK(r.code == 2);
  CHECK(r.err.find("--set flow.speed=-3: key 'flow.speed': must be >= 0") != std::string::npos);

  r = run_swirl("check " + good + " --set flow.sped=3", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("did you mean 'speed'") != std::string::npos);

  r = run_swirl("check " + good + " --set propellers.3.rpm=100", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("not an index") != std::string::npos);

  r = run_swirl("check " + good + " --set flow.speed", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("expected key.path=value") != std::string::npos);

  // an item of a list the case does not have, and a key with a space, are the --set's fault
  r = run_swirl("check " + good + " --set wing.sections.0.chord=1", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("--set wing.sections.0.chord=1: key 'wing.sections.0.chord': the case has no 'wing.sections', "
                   "so it has no item 0") != std::string::npos);
  r = run_swirl("check " + good + " --set ' flow.speed=150'", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key ' flow.speed': a key has no spaces") != std::string::npos);
  // session 35: reals are decimal, as whole numbers are (0x10 ran at 16 m/s)
  r = run_swirl("check " + good + " --set flow.speed=0x10", work);
  std::printf("--set flow.speed=0x10 -> exit %d: %s", r.code, r.err.c_str());
  CHECK(r.code == 2);
  CHECK(r.err.find("--set flow.speed=0x10: key 'flow.speed': must be a number, got '0x10'") != std::string::npos);
}

TEST_CASE("command line: --help and --version exit 0, unknown options exit 2", "[regression]") {
  const fs::path work = scratch("cli");
  CHECK(run_swirl("--version", work).code == 0);
  CHECK(run_swirl("--help", work).code == 0);
  CHECK(run_swirl("mpe --help", work).code == 0);
  Output r = run_swirl("", work);
  CHECK(r.code == 2);
  r = run_swirl("run --no-such-option x.yaml", work);
  CHECK(r.code == 2);
  CHECK(r.err.rfind("swirl: error: ", 0) == 0);
  r = run_swirl("run /no/such/file.yaml", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("/no/such/file.yaml") != std::string::npos);
  // found by a fuzzing review (session 30): each was accepted or exited 1 before
  r = run_swirl("frobnicate x.yaml", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("unknown command 'frobnicate'; expected one of: run,") != std::string::npos);
  const std::string good = quote(std::string(SWIRL_SOURCE_DIR) + "/tests/cases/good.yaml");
  r = run_swirl("check " + quote(work.string()), work);  // a folder as the case file
  CHECK(r.code == 2);
  CHECK(r.err.find("is a folder, not a case file") != std::string::npos);
  r = run_swirl("modes " + good + " --out ''", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("--out: has no value") != std::string::npos);
  std::ofstream(work / "a_file") << "x\n";
  for (const std::string sub : {"a_file", "a_file/sub"}) {
    r = run_swirl("modes " + good + " --out " + quote((work / sub).string()), work);
    INFO(r.err);
    CHECK(r.code == 2);  // before the run, not exit 1 when the results are written
    CHECK(r.err.find("key 'output.dir'") != std::string::npos);
    CHECK(r.err.find("is a file") != std::string::npos);
  }
  // the sweep's window and band against the histories it will get (goland: dt 1.5 ms)
  const std::string goland = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/goland.yaml");
  r = run_swirl("sweep " + goland + " --set 'sweep.band=[1000, 2000]' --out " + quote((work / "band").string()), work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'sweep.band': fmin = 1000 Hz is not below the histories' Nyquist frequency") != std::string::npos);
  CHECK(!fs::exists(work / "band"));
  r = run_swirl("sweep " + goland + " --set time.steps=7 --set sweep.t_start=0.001 --out " +
                    quote((work / "window").string()), work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'sweep.t_start': leaves 7 samples of each run") != std::string::npos);
  CHECK(!fs::exists(work / "window"));
  // swirl check --for sweep asks the same of the sweep, so that a case that passes the check starts
  r = run_swirl("check --for sweep " + goland + " --set 'sweep.band=[1000, 2000]'", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'sweep.band'") != std::string::npos);
  r = run_swirl("check --for sweep " + goland + " --set time.steps=7 --set sweep.t_start=0.001", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'sweep.t_start': leaves 7 samples of each run") != std::string::npos);
  // ... while swirl run does not read the sweep section, so its check (the default) passes
  r = run_swirl("check " + goland + " --set time.steps=7 --set sweep.t_start=0.001", work);
  CHECK(r.code == 0);
  // session 31: a flag given a value was read as true or false; a structure too short for
  // doubles reached the eigen solver as an "internal error"; a failing eigen solve was a "bug"
  r = run_swirl("run " + good + " --check-fast=3 --out " + quote((work / "flag").string()), work);
  CHECK(r.code == 2);
  CHECK(r.err.find("--check-fast is a flag and takes no value") != std::string::npos);
  CHECK(!fs::exists(work / "flag"));
  r = run_swirl("modes " + goland + " --set wing.semi_span=1e-100 --out " + quote((work / "short").string()), work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'wing.semi_span': the beam's segments") != std::string::npos);
  CHECK(r.err.find("the elements are too short") != std::string::npos);
  r = run_swirl("--version=1", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("--version is a flag and takes no value") != std::string::npos);
  r = run_swirl("modes " + goland + " --set wing.semi_span=1e80 --out " + quote((work / "long").string()), work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'wing.semi_span'") != std::string::npos);
  CHECK(r.err.find("the elements are too long") != std::string::npos);
  r = run_swirl("check " + goland + " --set wing.structure.mass_per_length=1e-300 --set wing.structure.inertia_per_length=1e-301"
                " --set wing.structure.cg=0.33", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'wing.structure.mass_per_length'") != std::string::npos);
  r = run_swirl("check " + goland + " --set 'time.dt=\"true\"'", work);  // quoted, and not a number either
  CHECK(r.code == 2);
  CHECK(r.err.find("must be a number, got 'true'") != std::string::npos);
  CHECK(r.err.find("without quotes") == std::string::npos);
  r = run_swirl("modes " + goland + " --set wing.structure.GJ=1e308 --out " + quote((work / "eig").string()), work);
  std::printf("GJ = 1e308 -> exit %d: %s", r.code, r.err.c_str());
  CHECK(r.code == 1);
  CHECK(r.err.find("swirl: error: modes: the eigenvalue solver did not converge") != std::string::npos);
  CHECK(r.err.find("internal error") == std::string::npos);
}

TEST_CASE("swirl schema lists every key with type, unit, default and meaning", "[regression]") {
  const fs::path work = scratch("schema");
  const Output r = run_swirl("schema", work);
  REQUIRE(r.code == 0);
  for (const char* key : {"flow.speed", "wing.structure.EI_flap", "propellers[].pylon.yaw_stiffness",
                          "coupling.acceleration", "sweep.speeds", "excitation.chord_offset"}) {
    INFO(key);
    CHECK(r.out.find(std::string("\n") + key + "\n") != std::string::npos);
  }
  CHECK(r.out.find("unit: m/s") != std::string::npos);
  CHECK(r.out.find("default: 1.225") != std::string::npos);
}

namespace {
// the POINTS of a legacy ASCII VTK file
std::vector<std::array<double, 3>> vtk_points(const fs::path& file) {
  std::istringstream in(slurp(file));
  std::string w;
  while (in >> w && w != "POINTS") {}
  std::size_t n = 0;
  in >> n >> w;
  std::vector<std::array<double, 3>> p(n);
  for (auto& q : p) in >> q[0] >> q[1] >> q[2];
  return p;
}
std::string fmt_double(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.12g", x);
  return b;
}
// A two-mode decaying signal written as CSV, the way a run's history.csv looks.
void write_signal(const fs::path& file, int n, double dt, bool uniform = true, bool nan = false) {
  std::ofstream out(file);
  out << "time_s,tip_heave_m,tip_pitch_rad,flat\n";
  for (int k = 0; k < n; ++k) {
    double t = k * dt;
    if (!uniform && k > n / 2) t += 0.5 * dt;
    // natural frequencies 2 and 5 Hz, damping ratios 0.02 and 0.05
    const double w1 = 2 * M_PI * 2, w2 = 2 * M_PI * 5;
    const double h = std::exp(-0.02 * w1 * t) * std::cos(w1 * std::sqrt(1 - 0.02 * 0.02) * t);
    const double p = 0.1 * std::exp(-0.05 * w2 * t) * std::sin(w2 * std::sqrt(1 - 0.05 * 0.05) * t + 0.3);
    out << fmt_double(t) << "," << ((nan && k == 7) ? std::string("nan") : fmt_double(h)) << ","
        << fmt_double(p) << ",1.0\n";
  }
}
}  // namespace

TEST_CASE("swirl mpe: table and JSON on a CSV history, bad data exits 2", "[regression]") {
  const fs::path work = scratch("mpe");
  const fs::path csv = work / "history.csv";
  write_signal(csv, 400, 0.01);
  Output r = run_swirl("mpe " + quote(csv.string()) + " --column tip_heave_m --column tip_pitch_rad --json", work);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["modes"].size() >= 2);
  CHECK(j["modes"][0]["frequency_hz"].get<double>() == Approx(2.0).epsilon(1e-6));
  CHECK(j["modes"][1]["frequency_hz"].get<double>() == Approx(5.0).epsilon(1e-6));
  CHECK(j["modes"][0]["damping_ratio"].get<double>() == Approx(0.02).epsilon(1e-5));
  CHECK(j["fit_residual"].get<double>() < 1e-8);
  r = run_swirl("mpe " + quote(csv.string()) + " --column tip_heave_m --t0 0.5 --band 1:3", work);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("2.000000") != std::string::npos);
  {
    // a header with quoted names (some tools quote every field) reads as the names
    std::ifstream in(csv);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(0, text.find('\n'), "\"time_s\",\"tip_heave_m\",\"tip_pitch_rad\",\"flat\"");
    std::ofstream(work / "quoted.csv") << text;
    const Output q = run_swirl("mpe " + quote((work / "quoted.csv").string()) + " --column tip_heave_m --json", work);
    INFO(q.err);
    REQUIRE(q.code == 0);
    CHECK(nlohmann::json::parse(q.out)["modes"][0]["frequency_hz"].get<double>() == Approx(2.0).epsilon(1e-6));
  }

  struct Bad { std::string args, message; };
  write_signal(work / "nonuniform.csv", 400, 0.01, false);
  write_signal(work / "nan.csv", 400, 0.01, true, true);
  write_signal(work / "short.csv", 20, 0.01);
  const std::vector<Bad> bad = {
      {"mpe " + quote((work / "nonuniform.csv").string()) + " --column tip_heave_m", "not uniformly sampled"},
      {"mpe " + quote((work / "nan.csv").string()) + " --column tip_heave_m", "nan.csv:9: column 'tip_heave_m': non-finite"},
      {"mpe " + quote(csv.string()) + " --column heave", "no column 'heave'"},
      {"mpe " + quote(csv.string()) + " --column flat", "column 'flat' is constant"},
      {"mpe " + quote((work / "short.csv").string()) + " --column tip_heave_m --modes 3", "too few"},
      {"mpe " + quote(csv.string()) + " --column tip_heave_m --band 5:1", "FMIN < FMAX"},
      {"mpe /no/such.csv --column x", "cannot open"},
      // session 34: a window edge of nan was ignored (the whole record analysed, exit 0)
      {"mpe " + quote(csv.string()) + " --column tip_heave_m --t0 nan", "--t0 nan: needs a finite time"},
      {"mpe " + quote(csv.string()) + " --column tip_heave_m --t0 2 --t1 1", "needs t0 < t1"},
      // session 35: a folder was "empty", a column named twice took the first
      {"mpe " + quote(work.string()) + " --column x", "is a folder, not a CSV file"},
      {"mpe " + quote((work / "twice.csv").string()) + " --column y", "twice.csv:1: the header names column 'y' twice"},
  };
  std::ofstream(work / "twice.csv") << "time_s,y,y\n0,1,2\n";
  for (const auto& b : bad) {
    r = run_swirl(b.args, work);
    std::printf("  swirl %s -> exit %d: %s", b.args.c_str(), r.code, r.err.c_str());
    INFO(b.args << " -> " << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find(b.message) != std::string::npos);
  }
}

TEST_CASE("every example validates, and swirl bench prints its figures", "[regression]") {
  const fs::path work = scratch("examples");
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(SWIRL_SOURCE_DIR) / "examples")) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    const Output r = run_swirl("check " + quote(e.path().string()), work);
    INFO(e.path().filename().string() << ": " << r.err);
    CHECK(r.code == 0);
    // an example with a sweep section is ready for swirl sweep too
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("\nsweep:") != std::string::npos) {
      const Output w = run_swirl("check --for sweep " + quote(e.path().string()), work);
      INFO("--for sweep: " << w.err);
      CHECK(w.code == 0);
    }
  }
  std::printf("%d examples validate\n", n);
  CHECK(n >= 4);
  // the smallest fast-summation case only, no end-to-end run (the figures are not asserted: a
  // benchmark is not a test; the error of the fast summation is, as A7 does)
  const Output b = run_swirl("bench --json --max-particles 10000 --no-end-to-end", work);
  INFO(b.err);
  REQUIRE(b.code == 0);
  const auto j = nlohmann::json::parse(b.out);
  CHECK(j["structure_stepping"]["cpu_s_per_simulated_s"].get<double>() > 0);
  CHECK(j["matrix_pencil"]["modes_found"].get<int>() == 2);
  CHECK(j["direct_kernel"]["with_gradient"]["flops_per_interaction"].get<int>() == 70);
  CHECK(j["direct_kernel"]["peak_gflop_per_s"].get<double>() > 0);
  REQUIRE(j["fast_summation"]["rows"].size() == 2);
  for (const auto& r : j["fast_summation"]["rows"]) CHECK(r["rms_relative_error"].get<double>() <= 1e-4);
  // the panels' influence matrices against their twin, as their unit test (limit 1e-14 of a row)
  CHECK(j["panel_influence"]["panels"].get<int>() == 588);
  CHECK(j["panel_influence"]["largest_difference_doublet"].get<double>() <= 1e-14);
  CHECK(j["panel_influence"]["largest_difference_source"].get<double>() <= 1e-14);
  CHECK(!j.contains("wing_ar8"));
}

TEST_CASE("output.vtk_every writes surface, wake and particle snapshots that match the run",
          "[regression]") {
  const fs::path work = scratch("vtk");
  const Output r = run_swirl("run " + quote(std::string(SWIRL_SOURCE_DIR) + "/examples/wing_ar8.yaml") +
                                 " --set time.steps=15 --set output.vtk_every=5 -q --out " + quote(work.string()),
                             work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  // the particle count of step 10 from history.csv (column 'particles')
  std::ifstream h(work / "history.csv");
  std::string line, last;
  std::getline(h, line);
  while (std::getline(h, line))
    if (!line.empty()) last = line;
  std::stringstream row(last);
  std::string cell;
  for (int k = 0; k < 14; ++k) std::getline(row, cell, ',');
  const long particles = std::stol(cell);
  for (const char* step : {"000000", "000005", "000010", "000015"})
    for (const char* part : {"surface", "wake", "particles"})
      CHECK(fs::exists(work / "vtk" / (std::string(part) + "_" + step + ".vtk")));
  CHECK(!fs::exists(work / "vtk" / "surface_000004.vtk"));
  const std::string surf = slurp(work / "vtk" / "surface_000015.vtk");
  // surface panels: 16 strips x 30 panels around the section on a 17 x 31 grid of nodes
  CHECK(surf.find("POINTS 527 double") != std::string::npos);
  CHECK(surf.find("POLYGONS 480 2400") != std::string::npos);
  CHECK(surf.find("SCALARS delta_p_Pa") != std::string::npos);
  CHECK(surf.find("SCALARS cp double 1") != std::string::npos);
  const std::string parts = slurp(work / "vtk" / "particles_000015.vtk");
  std::printf("step 15: %ld particles in history.csv\n", particles);
  CHECK(particles > 0);  // the panel rows have begun to turn into particles
  CHECK(parts.find("POINTS " + std::to_string(particles) + " double") != std::string::npos);
  // a later run into the same folder leaves its own snapshots only (session 34: the earlier run's
  // steps 5 and 15 stayed and joined ParaView's series); a file of the user's own stays
  std::ofstream(work / "vtk" / "notes.txt") << "mine\n";
  std::ofstream(work / "vtk" / "mesh_000001.vtk") << "mine\n";  // named like a snapshot, not one of ours
  const Output again = run_swirl("run " + quote(std::string(SWIRL_SOURCE_DIR) + "/examples/wing_ar8.yaml") +
                                     " --set time.steps=10 --set output.vtk_every=10 -q --out " + quote(work.string()),
                                 work);
  REQUIRE(again.code == 0);
  int snapshots = 0;
  for (const auto& e : fs::directory_iterator(work / "vtk")) snapshots += e.path().extension() == ".vtk";
  std::printf("a second run (10 steps, every 10) into the same folder: %d .vtk files (expected 7: 6 snapshots "
              "and a file of the user's)\n", snapshots);
  CHECK(snapshots == 7);  // surface, wake, particles at steps 0 and 10, and the user's mesh
  CHECK(!fs::exists(work / "vtk" / "surface_000005.vtk"));
  CHECK(!fs::exists(work / "vtk" / "surface_000015.vtk"));
  CHECK(fs::exists(work / "vtk" / "surface_000010.vtk"));
  CHECK(fs::exists(work / "vtk" / "notes.txt"));
  CHECK(fs::exists(work / "vtk" / "mesh_000001.vtk"));
}

TEST_CASE("output.vtk_every on an isolated propeller: lifting lines write blades, wake panels and particles, "
          "blade elements their blades where the lifting lines are",
          "[regression]") {
  const fs::path work = scratch("vtk_propeller");
  const std::string file = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/propeller_whirl.yaml");
  // untwisted, so that every strip is a flat rectangle c x dr (a twisted strip is not planar)
  const std::string sets = " --set time.steps=10 --set trim.condition=none --set propellers.0.collective=30"
                           " --set 'propellers.0.twist=[[0.2, 0], [1, 0]]' --set output.vtk_every=5 -q";
  const Output r = run_swirl("run " + file + sets + " --set interaction=fully_coupled --out " +
                                 quote((work / "ll").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* step : {"000000", "000005", "000010"})
    for (const char* part : {"blades", "wake", "particles"})
      CHECK(fs::exists(work / "ll" / "vtk" / (std::string(part) + "_" + step + ".vtk")));
  CHECK(!fs::exists(work / "ll" / "vtk" / "blades_000004.vtk"));
  // the example's rotor: 4 blades, 16 strips (aero_mesh.radial), r from 0.18 to 0.9 m, chord 0.12 m
  const int nb = 4, ns = 16;
  const std::string blades = slurp(work / "ll" / "vtk" / "blades_000010.vtk");
  CHECK(blades.find(fmt::format("POINTS {} double", nb * 2 * (ns + 1))) != std::string::npos);
  CHECK(blades.find(fmt::format("POLYGONS {} {}", nb * ns, 5 * nb * ns)) != std::string::npos);
  CHECK(blades.find("SCALARS dT_dr_N_per_m") != std::string::npos);
  // the blades' area from the written quads (planar: two triangles each) against N c (R - r_hub)
  std::istringstream in(blades);
  std::string w;
  while (in >> w && w != "POINTS") {}
  std::size_t np = 0;
  in >> np >> w;
  std::vector<std::array<double, 3>> pts(np);
  for (auto& q : pts) in >> q[0] >> q[1] >> q[2];
  in >> w;  // POLYGONS
  std::size_t nq = 0, nint = 0;
  in >> nq >> nint;
  double area = 0.0;
  for (std::size_t k = 0; k < nq; ++k) {
    int four = 0, a = 0, b = 0, c = 0, d = 0;
    in >> four >> a >> b >> c >> d;
    auto tri = [&](int i, int j, int l) {
      const auto &P = pts[static_cast<std::size_t>(i)], &Q = pts[static_cast<std::size_t>(j)],
                 &S = pts[static_cast<std::size_t>(l)];
      const double u[3] = {Q[0] - P[0], Q[1] - P[1], Q[2] - P[2]}, v[3] = {S[0] - P[0], S[1] - P[1], S[2] - P[2]};
      const double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2], z = u[0] * v[1] - u[1] * v[0];
      return 0.5 * std::sqrt(x * x + y * y + z * z);
    };
    area += tri(a, b, c) + tri(a, c, d);
  }
  const double expected = nb * 0.12 * (0.9 - 0.18);
  std::printf("propeller blades in VTK: area %.12f m^2, N c (R - r_hub) = %.12f m^2\n", area, expected);
  CHECK(std::abs(area - expected) <= 1e-9 * expected);
  // one wake panel row per blade (the lifting lines' rows), and the particles of history.csv
  const std::string wake = slurp(work / "ll" / "vtk" / "wake_000010.vtk");
  CHECK(wake.find(fmt::format("POLYGONS {} {}", nb * ns, 5 * nb * ns)) != std::string::npos);
  std::vector<std::string> names;
  const auto rows = read_rows(work / "ll" / "history.csv", names);
  REQUIRE(rows.size() == 11);
  const long particles = std::lround(rows.back()[col(names, "particles")]);
  std::printf("step 10: %ld particles in history.csv\n", particles);
  CHECK(particles > 0);
  CHECK(slurp(work / "ll" / "vtk" / "particles_000010.vtk").find("POINTS " + std::to_string(particles) + " double") !=
        std::string::npos);
  const auto j = nlohmann::json::parse(slurp(work / "ll" / "run.json"));
  CHECK(j["vtk"].get<std::string>().find("every 5 steps") != std::string::npos);

  // beside a wing (the coupled good case on a coarse lattice, 4 steps): the propeller's blades and
  // wake panels, its particles only while it keeps its own (interaction_paths: none)
  const std::string good = quote(std::string(SWIRL_SOURCE_DIR) + "/tests/cases/good.yaml");
  const std::string wing_sets = " --set time.steps=4 --set output.vtk_every=2 --set trim.condition=none"
                                " --set wing.aero_mesh.model=vortex_lattice --set wing.aero_mesh.chordwise=4"
                                " --set wing.aero_mesh.spanwise=12 -q";
  for (const std::string paths : {"both", "none"}) {
    const fs::path o = work / ("wing_" + paths);
    const Output w = run_swirl("run " + good + wing_sets + " --set interaction_paths=" + paths + " --out " +
                                   quote(o.string()), work);
    INFO(paths << ": " << w.err);
    REQUIRE(w.code == 0);
    for (const char* part : {"surface", "wake", "particles", "propeller0_blades", "propeller0_wake"})
      CHECK(fs::exists(o / "vtk" / (std::string(part) + "_000004.vtk")));
    CHECK(fs::exists(o / "vtk" / "propeller0_particles_000004.vtk") == (paths == "none"));
    // the four blades' nodes centre on the hub, at y = span_fraction semi_span = 3.048 m at rest
    std::istringstream bin(slurp(o / "vtk" / "propeller0_blades_000004.vtk"));
    std::string word;
    while (bin >> word && word != "POINTS") {}
    std::size_t n = 0;
    bin >> n >> word;
    double ysum = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      double x = 0, y = 0, z = 0;
      bin >> x >> y >> z;
      ysum += y;
    }
    std::printf("interaction_paths %s: %zu blade nodes, their mean y %.10f m (hub 3.048 m)\n", paths.c_str(), n,
                ysum / double(n));
    CHECK(n == std::size_t(4 * 2 * 17));
    CHECK(std::abs(ysum / double(n) - 3.048) <= 1e-5);  // the elastic wing has moved the hub by ~1e-7 m
  }
  {
    // the structure: 21 beam nodes (20 elements), then the pylon's pivot and hub; the tip node's
    // vertical displacement is history.csv's tip_heave_m, and the pylon is hub_ahead = 0.4 m long
    const fs::path o = work / "wing_both";
    auto read_structure = [&](const char* step) {
      std::istringstream sin(slurp(o / "vtk" / (std::string("structure_") + step + ".vtk")));
      std::string word;
      while (sin >> word && word != "POINTS") {}
      std::size_t n = 0;
      sin >> n >> word;
      std::vector<std::array<double, 3>> p(n), d(n);
      for (auto& q : p) sin >> q[0] >> q[1] >> q[2];
      while (sin >> word && word != "displacement_m") {}
      sin >> word;  // double
      for (auto& q : d) sin >> q[0] >> q[1] >> q[2];
      return std::make_pair(p, d);
    };
    const auto [p4, d4] = read_structure("000004");
    const auto [p0, d0] = read_structure("000000");
    REQUIRE(p4.size() == 23);
    REQUIRE(p0.size() == 23);
    std::vector<std::string> names;
    const auto rows = read_rows(o / "history.csv", names);
    const double heave = rows.back()[col(names, "tip_heave_m")];
    const double len = std::hypot(p0[21][0] - p0[22][0], p0[21][1] - p0[22][1], p0[21][2] - p0[22][2]);
    std::printf("structure VTK: tip displacement z %.10g m against tip_heave_m %.10g m; pylon %.12f m at rest\n",
                d4[20][2], heave, len);
    CHECK(std::abs(d4[20][2] - heave) <= 1e-12 + 1e-8 * std::abs(heave));
    CHECK(std::abs(p4[20][2] - p0[20][2] - heave) <= 1e-9);
    CHECK(std::abs(len - 0.4) <= 1e-9);
    for (const auto& q : d0) CHECK(std::abs(q[0]) + std::abs(q[1]) + std::abs(q[2]) == 0.0);
  }

  {
    // the propeller on its pylon hinges (examples/propeller_whirl_sweep.yaml, excited at the hub),
    // blade elements: the pylon from pivot to hub (hub_ahead 0.4 m), and the blades at the hub
    const fs::path o = work / "pylon";
    const std::string sweep = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/propeller_whirl_sweep.yaml");
    const Output p = run_swirl("run " + sweep + " --set time.steps=40 --set output.vtk_every=20 -q --out " +
                                   quote(o.string()), work);
    INFO(p.err);
    REQUIRE(p.code == 0);
    for (const char* step : {"000000", "000020", "000040"}) CHECK(fs::exists(o / "vtk" / (std::string("structure_") + step + ".vtk")));
    CHECK(fs::exists(o / "vtk" / "blades_000040.vtk"));
    std::istringstream sin(slurp(o / "vtk" / "structure_000040.vtk"));
    std::string word;
    while (sin >> word && word != "POINTS") {}
    std::size_t n = 0;
    sin >> n >> word;
    REQUIRE(n == 2);
    double q[2][3];
    for (auto& v : q) sin >> v[0] >> v[1] >> v[2];
    const double len = std::hypot(q[0][0] - q[1][0], q[0][1] - q[1][1], q[0][2] - q[1][2]);
    std::printf("pylon run: pivot (%.6f, %.6f, %.6f) m, hub (%.9f, %.9f, %.9f) m, length %.12f m\n", q[0][0], q[0][1],
                q[0][2], q[1][0], q[1][1], q[1][2], len);
    CHECK(std::abs(len - 0.4) <= 1e-9);  // a rigid pylon turning about its pivot
    CHECK(std::hypot(q[1][1], q[1][2]) > 1e-6);  // the impulse has moved the hub off the axis
    // every blade's quarter-chord line (a quarter of the way from leading to trailing edge) is a
    // radius of the moved hub's disc: at its tip r = R from the hub centre, normal to the hub's axis
    const auto bp = vtk_points(o / "vtk" / "blades_000040.vtk");
    const std::size_t nn = bp.size() / 8;  // 4 blades, two rows each
    REQUIRE(bp.size() == 8 * nn);
    const double axis[3] = {q[0][0] - q[1][0], q[0][1] - q[1][1], q[0][2] - q[1][2]};  // hub -> pivot
    double worst_r = 0.0, worst_axial = 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      const auto &le = bp[2 * k * nn + nn - 1], &te = bp[(2 * k + 1) * nn + nn - 1];
      double d[3], dot = 0.0;
      for (int a = 0; a < 3; ++a) {
        d[a] = 0.75 * le[a] + 0.25 * te[a] - q[1][a];
        dot += d[a] * axis[a] / 0.4;
      }
      worst_r = std::max(worst_r, std::abs(std::hypot(d[0], d[1], d[2]) - 0.9));
      worst_axial = std::max(worst_axial, std::abs(dot));
    }
    std::printf("pylon run: blade tips' quarter chord %.3e m from R = 0.9 m, %.3e m off the disc plane\n", worst_r,
                worst_axial);
    CHECK(worst_r <= 1e-8);
    CHECK(worst_axial <= 1e-8);
    const auto jp = nlohmann::json::parse(slurp(o / "run.json"));
    CHECK(jp["vtk"].get<std::string>().find("the pylon (structure_*.vtk)") != std::string::npos);
  }

  // blade elements: their blades at the same azimuth, pitch and chord as the lifting lines' (the
  // same rotor, speed, collective and step), and no wake
  const Output b = run_swirl("run " + file + sets + " --set interaction=hybrid --out " + quote((work / "be").string()), work);
  INFO(b.err);
  REQUIRE(b.code == 0);
  CHECK(!fs::exists(work / "be" / "vtk" / "wake_000010.vtk"));
  for (const char* step : {"000000", "000010"}) {
    const auto pl = vtk_points(work / "ll" / "vtk" / (std::string("blades_") + step + ".vtk"));
    const auto pb = vtk_points(work / "be" / "vtk" / (std::string("blades_") + step + ".vtk"));
    REQUIRE(pb.size() == pl.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < pl.size(); ++k)
      worst = std::max(worst, std::hypot(pb[k][0] - pl[k][0], pb[k][1] - pl[k][1], pb[k][2] - pl[k][2]));
    std::printf("step %s: blade elements' outline %.3e m from the lifting lines' (%zu points)\n", step, worst, pl.size());
    CHECK(worst <= 1e-8);
  }
  const std::string be_blades = slurp(work / "be" / "vtk" / "blades_000010.vtk");
  for (const char* field : {"SCALARS dT_dr_N_per_m", "SCALARS dF_dr_N_per_m", "SCALARS alpha_deg"})
    CHECK(be_blades.find(field) != std::string::npos);
  const auto jb = nlohmann::json::parse(slurp(work / "be" / "run.json"));
  CHECK(jb["vtk"].get<std::string>().find("blade elements") != std::string::npos);
}

TEST_CASE("swirl run with lifting lines equals the library's lifting-line wing, and a flat airfoil is bad input",
          "[regression]") {
  const fs::path work = scratch("lines_run");
  const std::string yaml = R"(case: lines
flow: {speed: 10.0, density: 1.225, alpha: 5.0}
time: {dt: 0.05, steps: 30}
wing:
  semi_span: 4.0
  root: symmetry
  chord: 1.0
  airfoil: NACA0012
  aero_mesh: {model: lifting_line, spanwise: 12, chordwise: 8, spacing: cosine}
wake: {particles: true, panel_rows: 1, box_length: 38.0, summation: direct}
output: {dir: out/lines}
)";
  const fs::path file = work / "lines.yaml";
  std::ofstream(file) << yaml;
  const Output r = run_swirl("run " + quote(file.string()) + " -q --out " + quote((work / "out").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(work / "out" / "run.json"));
  CHECK(j["schemes"]["model"].get<std::string>().find("lifting lines") != std::string::npos);
  using namespace swirl::aero;
  WingSpec w;
  w.semi_span = 4.0;
  w.chord = 1.0;
  w.airfoil = Airfoil::parse("NACA0012");
  w.spanwise = 12;
  w.chordwise = 1;  // lifting lines: one ring per strip whatever chordwise says
  UvlmOptions o;
  const double a = 5.0 * std::acos(-1.0) / 180.0;
  o.freestream_G = 10.0 * Vec3(std::cos(a), 0.0, std::sin(a));
  o.dt = 0.05;
  o.box_length = 38.0;
  o.particle_capacity = 10000;
  o.polar = std::make_shared<const Polar>(Polar::read_csv(shipped_naca0012_polar_path()));
  const UvlmModel m(build_surface(w), o);
  UvlmState s = m.start(FrameMotion{});
  for (int k = 0; k < 30; ++k) m.advance(s, FrameMotion{});
  const double cl_lib = s.loads.force.dot(Vec3(-std::sin(a), 0.0, std::cos(a))) / (0.5 * 1.225 * 100.0 * m.reference_area());
  const double cl_run = j["CL"].get<double>();
  std::printf("swirl run (lifting lines, 30 steps): CL %.10f, the library %.10f, %.1e relative (limit 1e-8)\n", cl_run,
              cl_lib, std::fabs(cl_run / cl_lib - 1.0));
  CHECK(std::fabs(cl_run / cl_lib - 1.0) <= 1e-8);
  const std::string loads = slurp(work / "out" / "loads.csv");
  CHECK(std::count(loads.begin(), loads.end(), '\n') == 13);  // header and 12 strips
  // beyond stall (18 deg) this wing's lifting lines with 48 strips have no converging Newton
  // iteration at step 8: exit 1, the step named, the last good step's output kept (the reporting
  // path; a more robust solver would need another way to fail here). With 12 strips it failed at
  // the ninth step until the wing kept a chord of wake panels before the particles (2026-12-14);
  // now it converges.
  const Output stall = run_swirl("run " + quote(file.string()) +
                                     " --set flow.alpha=18 --set wing.aero_mesh.spanwise=48 -q --out " +
                                     quote((work / "stall").string()),
                                 work);
  std::printf("lifting lines at 18 deg: exit %d: %s", stall.code, stall.err.c_str());
  CHECK(stall.code == 1);
  CHECK(stall.err.find("did not converge") != std::string::npos);
  CHECK(stall.err.find("at step") != std::string::npos);
  CHECK(stall.err.find("internal error") == std::string::npos);
  CHECK(fs::exists(work / "stall" / "history.csv"));
  const Output bad = run_swirl("run " + quote(file.string()) + " --set wing.airfoil=flat -q --out " +
                                   quote((work / "bad").string()), work);
  CHECK(bad.code == 2);
  CHECK(bad.err.find("wing.airfoil") != std::string::npos);
  CHECK(!fs::exists(work / "bad"));
  // the blow-up check's path from the case key to the exit code: with a limit just above 1 the
  // first particle that stretches at all stops the run as blown up; run.json says so and keeps
  // the last good step; a completed run reports its largest stretch
  const double stretch = j["particle_stretch_max"].get<double>();
  std::printf("completed run: largest particle stretch %.6f (limit %g)\n", stretch, j["case"]["wake"]["max_stretch"].get<double>());
  CHECK(stretch > 1.0);
  CHECK(stretch < 100.0);
  const Output blown = run_swirl("run " + quote(file.string()) + " --set wake.max_stretch=1.000001 -q --out " +
                                     quote((work / "blown").string()), work);
  std::printf("wake.max_stretch=1.000001: exit %d: %s", blown.code, blown.err.c_str());
  CHECK(blown.code == 1);
  CHECK(blown.err.find("particle blow-up at step") != std::string::npos);
  CHECK(blown.err.find("wake.max_stretch") != std::string::npos);
  const nlohmann::json jb = nlohmann::json::parse(slurp(work / "blown" / "run.json"));
  CHECK(jb["status"].get<std::string>() == "stopped: particle blow-up");
  CHECK(jb["steps"].get<long>() < 30);
  CHECK(fs::exists(work / "blown" / "history.csv"));
}

TEST_CASE("swirl run with surface panels equals the panel library, and a flat airfoil is bad input",
          "[regression]") {
  const fs::path work = scratch("panels_run");
  const std::string yaml = R"(case: thick
flow: {speed: 10.0, density: 1.225, alpha: 5.0}
time: {dt: 0.02, steps: 20}
wing:
  semi_span: 4.0
  root: symmetry
  chord: 1.0
  airfoil: NACA0012
  aero_mesh: {model: panel, spanwise: 6, chordwise: 6, spacing: cosine, chordwise_spacing: cosine}
wake: {particles: true, panel_rows: 1, box_length: 38.0, summation: direct}
output: {dir: out/thick}
)";
  const fs::path file = work / "thick.yaml";
  std::ofstream(file) << yaml;
  const Output r = run_swirl("run " + quote(file.string()) + " -q --out " + quote((work / "out").string()), work);
  INFO(r.err);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(work / "out" / "run.json"));
  CHECK(j["schemes"]["model"].get<std::string>().find("surface panels") != std::string::npos);
  // the library with the same settings
  using namespace swirl::aero;
  WingSpec w;
  w.semi_span = 4.0;
  w.chord = 1.0;
  w.airfoil = Airfoil::parse("NACA0012");
  w.spanwise = 6;
  w.chordwise = 6;
  w.chord_spacing = Spacing::cosine;
  PanelOptions o;
  const double a = 5.0 * std::acos(-1.0) / 180.0;
  o.freestream_G = 10.0 * Vec3(std::cos(a), 0.0, std::sin(a));
  o.dt = 0.02;
  o.box_length = 38.0;
  o.particle_capacity = 10000;
  const PanelModel m(build_thick_surface(w), o);
  UvlmState s = m.start(FrameMotion{});
  for (int k = 0; k < 20; ++k) m.advance(s, FrameMotion{});
  const double cl_lib = s.loads.force.dot(Vec3(-std::sin(a), 0.0, std::cos(a))) / (0.5 * 1.225 * 100.0 * m.reference_area());
  const std::string csv = slurp(work / "out" / "history.csv");
  const auto end = csv.find_last_not_of('\n');
  std::stringstream row(csv.substr(csv.rfind('\n', end) + 1, std::string::npos));
  std::string cell;
  for (int k = 0; k <= 10; ++k) std::getline(row, cell, ',');
  const double cl_run = std::stod(cell);
  std::printf("swirl run (panels, 20 steps): CL %.10f, the library %.10f, %.1e relative (limit 1e-8); %zu particles, "
              "%d panel rows\n", cl_run, cl_lib, std::fabs(cl_run / cl_lib - 1.0), s.particles.size(),
              j["wake_panel_rows"].get<int>());
  CHECK(std::fabs(cl_run / cl_lib - 1.0) <= 1e-8);
  CHECK(j["wake_panel_rows"].get<int>() == m.wake_panel_rows());
  CHECK(fs::exists(work / "out" / "loads.csv"));

  const Output bad = run_swirl("run " + quote(file.string()) + " --set wing.airfoil=flat -q --out " +
                                   quote((work / "bad").string()),
                               work);
  CHECK(bad.code == 2);
  CHECK(bad.err.find("wing.airfoil") != std::string::npos);
  CHECK(!fs::exists(work / "bad"));
  // no thick body: one panel a side (a singular system, or no lift at one strip) and the elliptic
  // planform's zero tip chord (a non-finite pressure at step 0) are bad input, for swirl check too
  for (const auto& [set, key] : {std::pair{"wing.aero_mesh.chordwise=1", "key 'wing.aero_mesh.chordwise'"},
                                 std::pair{"wing.planform=elliptic", "key 'wing.planform'"}}) {
    for (const char* cmd : {"run", "check"}) {
      const Output e = run_swirl(std::string(cmd) + " " + quote(file.string()) + " --set " + set + " -q --out " +
                                     quote((work / "thin").string()),
                                 work);
      std::printf("swirl %s --set %s: exit %d, %s", cmd, set, e.code, e.err.c_str());
      CHECK(e.code == 2);
      CHECK(e.err.find(key) != std::string::npos);
      CHECK(!fs::exists(work / "thin"));
    }
  }
}

TEST_CASE("swirl check asks what the command asks before it starts: run by default, sweep, trim", "[regression]") {
  // session 34, from an independent bug hunt: these cases passed the check and stopped the run
  // with exit 2, or (the last) failed the check on the sweep's window that swirl run never reads
  const fs::path work = scratch("check-for");
  const std::string ex = std::string(SWIRL_SOURCE_DIR) + "/examples/";
  const std::string whirl = quote(ex + "propeller_whirl.yaml") + " --set time.steps=10";
  const std::string seed = quote(ex + "wing_propeller.yaml") + " --set time.steps=10";
  const std::string ar8 = quote(ex + "wing_ar8.yaml") + " --set time.steps=3";
  struct Bad {
    std::string args, key;
  };
  std::vector<Bad> bad = {
      {whirl + " --set interaction=none", "key 'interaction': is none: an isolated propeller is flown by"},
      {whirl + " --set propellers.0.rpm=0", "key 'propellers.0.rpm': must be > 0"},
      {whirl + " --set propellers.0.airfoil=NACA2412", "key 'propellers.0.airfoil': no polar table ships"},
      {seed + " --set interaction=none", "key 'trim.condition': is windmilling, but interaction: none"},
      {seed + " --set interaction=hybrid --set propellers.0.rpm=0", "key 'propellers.0.rpm': must be > 0"},
      {ar8 + " --set wing.aero_mesh.model=lifting_line --set wing.airfoil=NACA2412",
       "key 'wing.airfoil': no polar table ships"},
      // session 35, from a third bug hunt: a thrust beyond the steady blade elements' largest, a
      // rotor disc in the wing's chord (the default pivot_ahead = hub_ahead = 0), a dynamic pressure
      // that underflows (exit 0 with NaN coefficients before), a mesh whose dense matrices cannot
      // fit any machine (an internal error, bad_alloc, before), a duration of 2.5 steps (2 ran, no
      // word), a --set path with a trailing dot (taken as flow.speed)
      {whirl + " --set trim.condition=thrusting --set trim.thrust=1e7", "key 'trim.thrust': 10000000 N is out of reach"},
      {seed + " --set propellers.0.pivot_ahead=0 --set propellers.0.hub_ahead=0",
       "key 'propellers.0.hub_ahead': the rotor disc (plane x = 0.3 m"},
      {ar8 + " --set flow.speed=1e-300", "key 'flow.speed': 1e-300 m/s gives a dynamic pressure"},
      {ar8 + " --set wing.aero_mesh.spanwise=1000 --set wing.aero_mesh.chordwise=500",
       "key 'wing.aero_mesh.spanwise': 1000000 panels and their dense influence matrices need at least"},
      {quote(ex + "wing_ar8.yaml") + " --set time.duration=0.025",
       "key 'time.duration': 0.025 s is 2.5 steps of time.dt = 0.01 s"},
      {ar8 + " --set flow.speed.=3", "key 'flow.speed.': empty key component"},
      // a step's travel past the particle box (1e300 s: a singular panel system, an "internal error")
      {ar8 + " --set time.dt=1e300", "key 'time.dt': 1e+300 s at 10 m/s is 1e+301 m of free-stream travel a step"},
  };
  {
    // (review, session 35) a flexible wing given by sections reached the disc check's read of
    // wing.chord, an internal error, before the beam's own rule (a constant chord) could say so
    std::ifstream in(ex + "wing_propeller.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string chord = "  chord: 1.0\n  airfoil: NACA0012\n";
    REQUIRE(text.find(chord) != std::string::npos);
    text.replace(text.find(chord), chord.size(),
                 "  sections: [{y: 0.0, chord: 1.0}, {y: 4.56, chord: 1.0}]\n  airfoil: NACA0012\n");
    const std::string x_le = "  x_le: 0.0\n";  // per section with sections
    REQUIRE(text.find(x_le) != std::string::npos);
    text.erase(text.find(x_le), x_le.size());
    std::ofstream(work / "sections.yaml") << text;
  }
  bad.push_back({quote((work / "sections.yaml").string()) + " --set time.steps=10",
                 "key 'wing.structure': the beam model needs a rectangular planform with a constant chord"});
  for (const auto& b : bad) {
    const Output k = run_swirl("check " + b.args, work);
    const fs::path out = work / "out";
    const Output r = run_swirl("run " + b.args + " -q --out " + quote(out.string()), work);
    std::printf("  %s\n    check -> exit %d, run -> exit %d: %s", b.args.c_str(), k.code, r.code, r.err.c_str());
    CHECK(k.code == 2);
    CHECK(r.code == 2);
    CHECK(k.err.find(b.key) != std::string::npos);
    CHECK(r.err.find(b.key) != std::string::npos);
    CHECK(!fs::exists(out));
  }
  // the same case is fine for the commands that fly no propeller aerodynamics of their own
  CHECK(run_swirl("check --for modes " + seed + " --set interaction=none", work).code == 0);
  Output r0;
  // (review) propellers as masses only may sit anywhere on the wing; without particles the box
  // deletes nothing, so a step may travel past it
  r0 = run_swirl("check " + seed + " --set interaction=none --set trim.condition=none --set propellers.0.collective=40"
                 " --set propellers.0.pivot_ahead=0 --set propellers.0.hub_ahead=0", work);
  INFO(r0.err);
  CHECK(r0.code == 0);
  r0 = run_swirl("check " + ar8 + " --set wake.particles=false --set wake.box_length=2 --set time.dt=0.25", work);
  INFO(r0.err);
  CHECK(r0.code == 0);
  // a sweep asks for its section, and trim for a condition
  Output r = run_swirl("check --for sweep " + whirl, work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'sweep'") != std::string::npos);
  r = run_swirl("check --for trim " + whirl + " --set trim.condition=none --set propellers.0.collective=30", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'trim.condition': is none") != std::string::npos);
  r = run_swirl("check --for sweep " + quote(ex + "propeller_whirl_sweep.yaml"), work);
  CHECK(r.code == 0);
  r = run_swirl("check --for trim " + whirl + " --set trim.condition=thrusting --set trim.thrust=1e7", work);
  CHECK(r.code == 2);
  CHECK(r.err.find("key 'trim.thrust': 10000000 N is out of reach at 133 m/s") != std::string::npos);
  r = run_swirl("check --for nothing " + whirl, work);
  CHECK(r.code == 2);
  // the structure benchmark on a case without a structure is bad input, not an internal error
  r = run_swirl("bench --case " + quote(ex + "wing_ar8.yaml") + " --no-end-to-end --max-particles 10000", work);
  std::printf("  bench --case wing_ar8.yaml -> exit %d: %s", r.code, r.err.c_str());
  CHECK(r.code == 2);
  CHECK(r.err.find("the structure benchmark needs a case with a structure") != std::string::npos);
}

TEST_CASE("a command that fails leaves no earlier run's results beside it, and modes without --rpm no earlier Campbell data",
          "[regression]") {
  // session 35, from a bug hunt: a trim at 5 m/s that failed (exit 1) left the earlier trim.json
  // of another speed and angle, with its run.json saying nothing of the failure; so did a failing
  // pk its pk.csv, and swirl modes without --rpm an earlier campbell.csv
  const fs::path work = scratch("failed-leaves-none");
  const std::string whirl = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/propeller_whirl.yaml");
  const std::string out = " -q --out " + quote((work / "out").string());
  REQUIRE(run_swirl("trim " + whirl + out + " --set flow.alpha=10", work).code == 0);
  REQUIRE(fs::exists(work / "out" / "trim.json"));
  const Output failed = run_swirl("trim " + whirl + out + " --set flow.speed=5", work);
  std::printf("trim at 5 m/s into the folder of a good trim: exit %d, trim.json %s\n", failed.code,
              fs::exists(work / "out" / "trim.json") ? "left" : "removed");
  CHECK(failed.code == 1);
  CHECK(!fs::exists(work / "out" / "trim.json"));
  const auto j = nlohmann::json::parse(std::ifstream(work / "out" / "run.json"));
  CHECK(j["status"] == "failed before its first output");
  CHECK(j["removed_earlier_results"] == nlohmann::json::array({"trim.json"}));
  CHECK(j["case"]["flow"]["speed"] == 5.0);

  REQUIRE(run_swirl("pk " + whirl + out + " --speeds 130:140:10", work).code == 0);
  REQUIRE(fs::exists(work / "out" / "pk.csv"));
  const Output pk = run_swirl("pk " + whirl + out + " --speeds 5:10:5 --derivatives bem", work);
  std::printf("pk --derivatives bem at 5 m/s into the folder of a good pk: exit %d, pk.csv %s\n", pk.code,
              fs::exists(work / "out" / "pk.csv") ? "left" : "removed");
  CHECK(pk.code == 1);
  CHECK(!fs::exists(work / "out" / "pk.csv"));
  CHECK(!fs::exists(work / "out" / "pk.json"));

  REQUIRE(run_swirl("modes " + whirl + out + " --rpm 0:2000:1000", work).code == 0);
  REQUIRE(fs::exists(work / "out" / "campbell.csv"));
  REQUIRE(run_swirl("modes " + whirl + out, work).code == 0);
  CHECK(fs::exists(work / "out" / "modes.csv"));
  CHECK(!fs::exists(work / "out" / "campbell.csv"));
  // an empty --rpm is no value, not "no --rpm"
  const Output empty = run_swirl("modes " + whirl + out + " --rpm ''", work);
  CHECK(empty.code == 2);
  CHECK(empty.err.find("--rpm: has no value") != std::string::npos);
}
