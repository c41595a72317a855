#include "bench.hpp"

#include "swirl/coupling/case.hpp"
#include "swirl/coupling/matrix_pencil.hpp"
#include "swirl/coupling/structure_from_case.hpp"
#include "swirl/multibody/structure.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <numbers>

namespace swirl::app {
namespace {

struct Timer {
  std::clock_t c0 = std::clock();
  std::chrono::steady_clock::time_point w0 = std::chrono::steady_clock::now();
  double cpu() const { return double(std::clock() - c0) / CLOCKS_PER_SEC; }
  double wall() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  }
};

// Structure alone: the seed wing with its propeller stepped under constant loads.
nlohmann::json bench_structure(const std::string& seed_case) {
  const auto c = caseio::Case::load(seed_case);
  const auto model = coupling::build_structure(c);
  multibody::Structure st(*model);
  std::vector<multibody::MarkerLoad> loads(model->markers().size());
  loads[model->marker("node" + std::to_string(c.integer("wing.structure.elements")))].F_G = {0, 0, 1000.0};
  loads[model->marker("hub0")].F_G = {-500.0, 0, 50.0};
  st.set_loads(loads);
  const double dt = c.real("time.dt"), T = 0.5;
  const int steps = static_cast<int>(std::lround(T / dt));
  const Timer t;
  for (int k = 0; k < steps; ++k) st.step(dt);
  const double cpu = t.cpu(), wall = t.wall();
  nlohmann::json j;
  j["case"] = seed_case;
  j["free_dofs"] = model->free_dofs();
  j["coupling_step_s"] = dt;
  j["substeps_per_step"] = model->substeps(dt);
  j["simulated_s"] = T;
  j["cpu_s_per_simulated_s"] = cpu / T;
  j["wall_s_per_simulated_s"] = wall / T;
  return j;
}

// Matrix pencil on a two-channel, 2000-sample record.
nlohmann::json bench_pencil() {
  const int n = 2000;
  const double dt = 5e-4, pi = std::numbers::pi;
  Eigen::MatrixXd y(n, 2);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    y(k, 0) = std::exp(-0.5 * t) * std::cos(2 * pi * 9.0 * t) + 0.2 * std::exp(-t) * std::cos(2 * pi * 14.0 * t);
    y(k, 1) = 0.1 * std::exp(-0.5 * t) * std::sin(2 * pi * 9.0 * t);
  }
  const Timer t;
  const auto r = stability::matrix_pencil(y, dt);
  nlohmann::json j;
  j["samples"] = n;
  j["channels"] = 2;
  j["modes_found"] = r.modes.size();
  j["wall_s"] = t.wall();
  return j;
}

}  // namespace

int run_bench(bool json, const std::string& seed_case) {
  nlohmann::json out;
  out["threads"] = omp_get_max_threads();
  out["structure_stepping"] = bench_structure(seed_case);
  out["matrix_pencil"] = bench_pencil();
  out["not_available"] = {"direct induced-velocity kernel and fast summation (fast-summation issue)",
                          "examples/wing_ar8.yaml end to end (aerodynamics core)"};
  if (json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  const auto& s = out["structure_stepping"];
  fmt::print("structure stepping ({}: {} free coordinates, {} sub-steps per {} s step):\n"
             "  {:.3f} CPU s and {:.3f} wall s per simulated s\n",
             s["case"].get<std::string>(), s["free_dofs"].get<int>(), s["substeps_per_step"].get<int>(),
             s["coupling_step_s"].get<double>(), s["cpu_s_per_simulated_s"].get<double>(),
             s["wall_s_per_simulated_s"].get<double>());
  const auto& p = out["matrix_pencil"];
  fmt::print("matrix pencil ({} samples x {} channels): {:.3f} s wall, {} modes\n", p["samples"].get<int>(),
             p["channels"].get<int>(), p["wall_s"].get<double>(), p["modes_found"].get<std::size_t>());
  for (const auto& na : out["not_available"]) fmt::print("not available yet: {}\n", na.get<std::string>());
  return 0;
}

}  // namespace swirl::app
