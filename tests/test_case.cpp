// Case files: defaults resolved from the schema, typed access, cross-key rules.
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/ranges.hpp"
#include "swirl/coupling/schema.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

using swirl::InputError;
using swirl::caseio::Case;

namespace {
const char* kWing = R"(flow: {speed: 30.0, alpha: 5.0}
time: {dt: 0.01, steps: 100}
wing:
  semi_span: 4.0
  chord: 1.0
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    Case::parse(text, "t.yaml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("defaults are filled from the schema and angles convert to radians", "[unit]") {
  const Case c = Case::parse(kWing, "wing_ar8.yaml");
  CHECK(c.name() == "wing_ar8");                       // from the file name
  CHECK(c.text("output.dir") == "out/wing_ar8");
  CHECK(c.real("flow.density") == 1.225);
  CHECK(c.radians("flow.alpha") == Approx(5.0 * std::numbers::pi / 180.0).epsilon(1e-15));
  CHECK(c.text("wing.root") == "symmetry");
  CHECK(c.integer("wing.aero_mesh.spanwise") == 24);
  CHECK(c.text("coupling.acceleration") == "iqn-ils");
  CHECK(c.boolean("wake.particles"));
  CHECK_FALSE(c.has("wing.structure"));              // absent optional section: rigid wing
  CHECK(c.count("propellers") == 0);
  CHECK(c.given("wing.chord"));
  CHECK_FALSE(c.given("wing.twist"));
  const auto j = c.to_json();
  CHECK(j["wing"]["aero_mesh"]["model"] == "panel");
  CHECK(j["time"]["steps"] == 100);
}

TEST_CASE("every declared option has a meaning, and defaults pass their own checks", "[unit]") {
  for (const auto& o : swirl::caseio::options()) {
    INFO(o.path);
    CHECK(!o.meaning.empty());
    CHECK(!(o.required && !o.default_value.empty()));
    if (o.kind == swirl::caseio::Kind::Real || o.kind == swirl::caseio::Kind::Integer)
      CHECK(!o.unit.empty());
  }
}

TEST_CASE("a constant profile reads as a two-row table, and tables keep their rows", "[unit]") {
  const std::string text = std::string(kWing) +
      "  structure: {elastic_axis: 0.3, cg: 0.35, mass_per_length: 20, inertia_per_length: 2,\n"
      "              EI_flap: [[0, 2e6], [1, 1e6]], EI_lag: 1e7, GJ: 1e5}\n";
  const Case c = Case::parse(text, "t.yaml");
  const auto m = c.table("wing.structure.mass_per_length");
  REQUIRE(m.size() == 2);
  CHECK(m[0] == swirl::caseio::Row{0.0, 20.0});
  CHECK(m[1] == swirl::caseio::Row{1.0, 20.0});
  const auto ei = c.table("wing.structure.EI_flap");
  CHECK(ei[1][1] == 1e6);
  CHECK(c.real("wing.structure.damping.stiffness_proportional") == 0.0);
  CHECK(c.where("wing.structure.EI_lag") == "t.yaml:7");
}

TEST_CASE("rules across keys are enforced with the key named", "[unit]") {
  CHECK(error_of(std::string(kWing) + "  sections: [{y: 0, chord: 1}, {y: 4, chord: 0.5}]\n")
            .find("key 'wing.chord': not allowed together with 'wing.sections'") != std::string::npos);
  const std::string no_chord = "flow: {speed: 30.0}\ntime: {dt: 0.01, steps: 10}\nwing:\n  semi_span: 4.0\n";
  CHECK(error_of(no_chord).find("'wing.chord' (required unless 'wing.sections'") != std::string::npos);
  CHECK(error_of(no_chord + "  sections: [{y: 0, chord: 1}, {y: 3, chord: 0.5}]\n")
            .find("the last section must be the tip") != std::string::npos);
  CHECK(error_of(no_chord + "  sections: [{y: 0, chord: 1}, {y: 0, chord: 0.5}, {y: 4, chord: 0.5}]\n")
            .find("strictly increasing") != std::string::npos);
  CHECK_NOTHROW(Case::parse(no_chord + "  sections: [{y: 0, chord: 1}, {y: 4, chord: 0.5, twist: -2}]\n", "t.yaml"));
  CHECK(error_of(std::string(kWing) + "interaction: hybrid\n").find("needs at least one propeller") != std::string::npos);
  CHECK(error_of(std::string(kWing) + "trim: {condition: windmilling}\n").find("no propeller to trim") != std::string::npos);
  CHECK(error_of(std::string(kWing) + "interaction_paths: none\n")
            .find("key 'interaction_paths': only used with interaction: fully_coupled") != std::string::npos);
  CHECK(error_of("flow: {speed: 30.0}\ntime: {dt: 0.01, steps: 10}\npropellers:\n  - {hub: [0, 0, 0], blades: 2, radius: 1, "
                 "hub_radius: 0.2, rpm: 100, chord: 0.1, collective: 10}\ninteraction: fully_coupled\ninteraction_paths: none\n")
            .find("key 'interaction_paths': needs a wing") != std::string::npos);
  CHECK(error_of(std::string(kWing) + "excitation: {station: tip, force: 1, duration: 0.01}\n")
            .find("needs a flexible wing") != std::string::npos);
  CHECK(error_of(std::string(kWing) + "propellers:\n  - {hub: [0, 0, 0], blades: 2, radius: 1, hub_radius: 0.2, rpm: 100, chord: 0.1, collective: 10}\n")
            .find("key 'propellers.0.hub': a propeller on a wing is placed by span_fraction") != std::string::npos);
  CHECK(error_of(kWing, {"case=a b"}).find("must be letters") != std::string::npos);
  CHECK(error_of(kWing, {"wing.motion.pitch.amplitude=2"}).find("key 'wing.motion.pitch.frequency': missing") != std::string::npos);
}

TEST_CASE("did-you-mean uses the edit distance", "[unit]") {
  CHECK(swirl::caseio::edit_distance("sped", "speed") == 1);
  CHECK(swirl::caseio::edit_distance("", "abc") == 3);
  CHECK(swirl::caseio::edit_distance("kitten", "sitting") == 3);
}

#include "swirl/coupling/output.hpp"
#include "swirl/coupling/version.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>

TEST_CASE("run.json holds the resolved case, version, commit, command line, threads and wall time", "[unit]") {
  const Case c = Case::parse(kWing, "wing.yaml", {"flow.speed=12.5"});
  swirl::output::RunInfo info;
  info.command_line = "swirl run wing.yaml --set flow.speed=12.5";
  info.threads = 2;
  info.wall_time_s = 1.25;
  const auto dir = std::filesystem::path(SWIRL_BINARY_DIR) / "test-scratch" / "runjson";
  std::filesystem::remove_all(dir);
  swirl::output::write_run_json(dir, c, info);
  std::ifstream in(dir / "run.json");
  const auto j = nlohmann::json::parse(in);
  CHECK(j["case"]["flow"]["speed"] == 12.5);
  CHECK(j["case"]["flow"]["density"] == 1.225);  // defaults are written out
  CHECK(j["swirl_version"] == swirl::version());
  CHECK(j["git_commit"] == swirl::git_commit());
  CHECK(!j["simbody_version"].get<std::string>().empty());
  CHECK(j["command_line"] == info.command_line);
  CHECK(j["threads"] == 2);
  CHECK(j["wall_time_s"] == 1.25);
  // written whole: no temporary file is left beside it
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  CHECK(files == 1);
}

TEST_CASE("a run that fails before its first output replaces an earlier run's run.json, never its own", "[unit]") {
  const Case c = Case::parse(kWing, "wing.yaml", {"flow.speed=12.5"});
  const auto dir = std::filesystem::path(SWIRL_BINARY_DIR) / "test-scratch" / "stale";
  std::filesystem::remove_all(dir);
  swirl::output::write_run_json(dir, c, {});
  const auto json = dir / "run.json";
  // an earlier run's, written an hour ago, as the run finds it when it starts
  std::filesystem::last_write_time(json, std::filesystem::file_time_type::clock::now() - std::chrono::hours(1));
  const auto earlier = swirl::output::earlier_run_json(dir);
  REQUIRE(earlier.has_value());
  CHECK(swirl::output::replace_stale_run_json(dir, c.to_json(), earlier));
  const auto j = nlohmann::json::parse(std::ifstream(json));
  std::printf("stale run.json replaced: status '%s'\n", j["status"].get<std::string>().c_str());
  CHECK(j["status"] == "failed before its first output");
  CHECK(j["case"]["flow"]["speed"] == 12.5);
  // this run's own (written since it started) stays as it is, and a folder without one gets none
  std::filesystem::last_write_time(json, std::filesystem::file_time_type::clock::now() - std::chrono::hours(1));
  const auto earlier2 = swirl::output::earlier_run_json(dir);
  swirl::output::write_run_json(dir, c, {});
  CHECK(!swirl::output::replace_stale_run_json(dir, c.to_json(), earlier2));
  CHECK(!nlohmann::json::parse(std::ifstream(json)).contains("status"));
  CHECK(!swirl::output::earlier_run_json(dir / "none").has_value());
  CHECK(!swirl::output::replace_stale_run_json(dir / "none", c.to_json(), swirl::output::earlier_run_json(dir / "none")));
  CHECK(!std::filesystem::exists(dir / "none"));
}

TEST_CASE("a failed command removes the earlier run's results it finds unchanged, never what it wrote itself", "[unit]") {
  const auto dir = std::filesystem::path(SWIRL_BINARY_DIR) / "test-scratch" / "earlier_results";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  swirl::output::write_file_atomic(dir / "pk.csv", "an earlier run's\n");
  swirl::output::write_file_atomic(dir / "pk.json", "an earlier run's\n");
  swirl::output::write_file_atomic(dir / "mine.csv", "a user's file\n");
  const auto found = swirl::output::earlier_results(dir, {"pk.csv", "pk.json", "whirl_map.csv"});
  CHECK(found.size() == 2);  // whirl_map.csv is not there
  // the failing command rewrites pk.json before it fails (a new file, as every output is written)
  swirl::output::write_file_atomic(dir / "pk.json", "this run's\n");
  const auto removed = swirl::output::remove_earlier_results(dir, found);
  std::printf("removed %zu: %s; pk.json (rewritten) %s, mine.csv %s\n", removed.size(),
              removed.empty() ? "-" : removed.front().c_str(), std::filesystem::exists(dir / "pk.json") ? "kept" : "removed",
              std::filesystem::exists(dir / "mine.csv") ? "kept" : "removed");
  CHECK(removed == std::vector<std::string>{"pk.csv"});
  CHECK(!std::filesystem::exists(dir / "pk.csv"));
  CHECK(std::filesystem::exists(dir / "pk.json"));
  CHECK(std::filesystem::exists(dir / "mine.csv"));
}

TEST_CASE("command-line ranges A:B:STEP start at A and end at B, also when STEP does not divide B - A", "[unit]") {
  using swirl::coupling::parse_range;
  const auto exact = parse_range("100:150:10", "--speeds", "m/s", false);
  REQUIRE(exact.size() == 6);
  CHECK(exact.front() == 100.0);
  CHECK(exact.back() == 150.0);
  // 0.1 steps accumulate rounding: the end is reached once, not twice
  const auto fine = parse_range("0:1:0.1", "--k", "", true);
  REQUIRE(fine.size() == 11);
  CHECK(std::abs(fine.back() - 1.0) < 1e-12);
  const auto ragged = parse_range("100:155:10", "--speeds", "m/s", false);
  std::printf("100:155:10 -> %zu speeds, last %.1f m/s (expected 7, 155)\n", ragged.size(), ragged.back());
  REQUIRE(ragged.size() == 7);
  CHECK(ragged[5] == 150.0);
  CHECK(ragged.back() == 155.0);
  const auto single = parse_range("1200:1200:100", "--rpm", "rev/min", true);
  REQUIRE(single.size() == 1);
  CHECK(single[0] == 1200.0);
  CHECK_THROWS_AS(parse_range("150:100:10", "--speeds", "m/s", false), InputError);
  CHECK_THROWS_AS(parse_range("100:100:10", "--speeds", "m/s", false), InputError);
  CHECK_THROWS_AS(parse_range("100:150", "--speeds", "m/s", false), InputError);
}
