#pragma once
// The small cases and history readers shared by the coupled tests (test_coupled.cpp) and the
// flutter-sweep tests (test_sweep.cpp).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace swirl_test {

// A small flat wing: 6 x 3 vortex lattice, 24 steps.
inline const char* kWing = R"(flow: {speed: 20.0, alpha: 5.0}
time: {dt: 0.0166666666666667, steps: 24}
wing:
  semi_span: 4.0
  chord: 1.0
  airfoil: flat
  aero_mesh: {model: vortex_lattice, spanwise: 6, chordwise: 3, spacing: cosine, chordwise_spacing: uniform}
)";
inline const char* kWake = "wake: {panel_rows: 2}\n";
// a light flexible beam under kWing: tip heave of centimetres to decimetres
inline const char* kLightBeam =
    "  structure: {elements: 8, elastic_axis: 0.35, cg: 0.42, mass_per_length: 8.0, inertia_per_length: 0.8,\n"
    "              EI_flap: 2.0e4, EI_lag: 2.0e6, GJ: 1.0e4}\n";

inline std::vector<std::vector<double>> read_rows(const std::filesystem::path& f, std::vector<std::string>& names) {
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);
  names.clear();
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> r;
    for (std::string c; std::getline(ss, c, ',');) r.push_back(std::stod(c));
    rows.push_back(r);
  }
  return rows;
}

// The light wing of the sweep tests, excited at the tip, with a sweep over `speeds` (a YAML list's
// items) from t_start; written to work/light.yaml.
inline std::filesystem::path write_light_sweep(const std::filesystem::path& work, const std::string& speeds,
                                               const std::string& t_start) {
  const std::string text = std::string(kWing) + kLightBeam +
      "excitation: {station: tip, force: 200, duration: 0.05, chord_offset: -0.25}\n"
      "sweep: {speeds: [" + speeds + "], monitor: [tip_heave, tip_pitch], t_start: " + t_start + "}\n" + kWake;
  const std::filesystem::path file = work / "light.yaml";
  std::ofstream(file) << text;
  return file;
}

inline int col(const std::vector<std::string>& names, const std::string& n) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return static_cast<int>(i);
  return -1;
}

}  // namespace swirl_test
