// The case-file side of the structure: examples/wing_propeller.yaml to the model, its wind-off
// modes, `swirl modes` output and exit codes, and the stepping cost.
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/structure_from_case.hpp"
#include "swirl/multibody/structure.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace {

const std::string kSeed = std::string(SWIRL_SOURCE_DIR) + "/examples/wing_propeller.yaml";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `swirl ARGS`, returns the exit status; stderr into `err`.
int run_swirl(const std::string& args, std::string& err) {
  const std::string errfile = std::string(SWIRL_BINARY_DIR) + "/test_structure_case.err";
  const std::string cmd = std::string("\"") + SWIRL_EXE + "\" " + args + " > /dev/null 2> \"" + errfile + "\"";
  const int rc = std::system(cmd.c_str());
  err = slurp(errfile);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE("Seed wing alone, wind off: 6.75 Hz bending and 10.96 Hz torsion", "[validation]") {
  const auto c = swirl::caseio::Case::load(kSeed);
  swirl::coupling::StructureOptions opt;
  opt.propellers = false;
  const auto model = swirl::coupling::build_structure(c, opt);
  const auto r = swirl::multibody::modes(*model, model->initial_state());
  double fb = 0, ft = 0, fl = 0;
  for (const auto& m : r.modes) {
    if (fb == 0 && m.description.rfind("flap bending 1", 0) == 0) fb = m.frequency_hz;
    if (ft == 0 && m.description.rfind("torsion 1", 0) == 0) ft = m.frequency_hz;
    if (fl == 0 && m.description.rfind("in-plane bending 1", 0) == 0) fl = m.frequency_hz;
  }
  std::printf("seed wing: bending %.4f Hz (ref 6.75, %+.3f %%), torsion %.4f Hz (ref 10.96, %+.3f %%), "
              "in-plane %.4f Hz (paper 13.79, %+.3f %%)\n",
              fb, 100 * (fb / 6.75 - 1), ft, 100 * (ft / 10.96 - 1), fl, 100 * (fl / 13.79 - 1));
  CHECK(std::abs(fb / 6.75 - 1) < 0.01);
  CHECK(std::abs(ft / 10.96 - 1) < 0.01);
  CHECK(std::abs(fl / 13.79 - 1) < 0.01);
}

TEST_CASE("swirl modes writes modes.csv, campbell.csv and run.json for the seed case", "[regression]") {
  const std::string out = std::string(SWIRL_BINARY_DIR) + "/test_out/modes_seed";
  std::filesystem::remove_all(out);
  std::string err;
  const int rc = run_swirl("modes \"" + kSeed + "\" -q --out \"" + out + "\" --rpm 0:2500:1250", err);
  std::printf("swirl modes exit %d%s%s\n", rc, err.empty() ? "" : ": ", err.c_str());
  REQUIRE(rc == 0);
  const std::string modes = slurp(out + "/modes.csv");
  const std::string camp = slurp(out + "/campbell.csv");
  CHECK(modes.rfind("mode,frequency_hz,damping_ratio,description\n", 0) == 0);
  CHECK(camp.rfind("rpm,mode,frequency_hz,damping_ratio,description\n", 0) == 0);
  CHECK(camp.find("\n1250,1,") != std::string::npos);
  CHECK(camp.find("\n2500,12,") != std::string::npos);
  CHECK(modes.find("backward whirl") != std::string::npos);
  CHECK(std::filesystem::exists(out + "/run.json"));
}

TEST_CASE("Bad structural input exits 2 naming the key", "[regression]") {
  const std::string out = std::string(SWIRL_BINARY_DIR) + "/test_out/modes_bad";
  struct Bad { const char* set; const char* key; };
  const Bad bad[] = {
      {"wing.structure.cg=1.2", "wing.structure.cg"},                               // CG outside the chord
      {"wing.structure.inertia_per_length=0.02", "wing.structure.inertia_per_length"},  // < m d^2
      {"propellers.0.span_fraction=1.5", "propellers.0.span_fraction"},              // outside the span
      {"wing.structure.elements=0", "wing.structure.elements"},
      {"wing.structure.EI_flap=-1.0", "wing.structure.EI_flap"},
      {"wing.structure.mass_per_length=0", "wing.structure.mass_per_length"},
      {"propellers.0.mass.pylon_inertia=1.0", "propellers.0.mass.pylon_inertia"},    // < rotor's own share
  };
  for (const Bad& b : bad) {
    std::string err;
    const int rc = run_swirl("modes \"" + kSeed + "\" -q --out \"" + out + "\" --set " + b.set, err);
    std::printf("--set %s: exit %d, %s", b.set, rc, err.c_str());
    CHECK(rc == 2);
    CHECK(err.find(std::string("'") + b.key + "'") != std::string::npos);
  }
  CHECK(!std::filesystem::exists(out + "/modes.csv"));
}
