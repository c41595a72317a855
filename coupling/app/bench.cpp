#include "bench.hpp"

#include "swirl/aero/fmm.hpp"
#include "swirl/aero/induced.hpp"
#include "swirl/aero/kernels.hpp"
#include "swirl/aero/panels.hpp"
#include "swirl/aero/wing.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "swirl/aero/source_tree.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/matrix_pencil.hpp"
#include "swirl/coupling/structure_from_case.hpp"
#include "swirl/multibody/structure.hpp"

#include "panel_detail.hpp"  // aero/src: the surface panels' influence matrices and their twin

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <utility>
#include <unistd.h>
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
  // the cases whose run builds a structure: a wing with wing.structure, or a propeller on its
  // pylon hinges excited at the hub (as `swirl check` builds them)
  const bool wing = c.has("wing.structure"), pylon = !c.has("wing") && c.has("excitation");
  if (!wing && !pylon)
    throw swirl::InputError(fmt::format("swirl bench --case {}: the structure benchmark needs a case with a structure "
                                 "(wing.structure, or one propeller on its pylon hinges with an excitation)",
                                 seed_case));
  const auto model = coupling::build_structure(c);
  multibody::Structure st(*model);
  std::vector<multibody::MarkerLoad> loads(model->markers().size());
  if (wing) loads[model->marker("node" + std::to_string(c.integer("wing.structure.elements")))].F_G = {0, 0, 1000.0};
  if (c.count("propellers") > 0) loads[model->marker("hub0")].F_G = {-500.0, 0, 50.0};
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

// Random particles: uniform in the unit cube, or a wavy sheet 4 x 1 m (a wake); strengths of
// order h^2, cores 1.5 h (h: the mean spacing).
struct Cloud {
  std::vector<double> x, y, z, ax, ay, az, s;
  Cloud(std::size_t n, bool sheet, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(0.0, 1.0), A(-1.0, 1.0);
    const double h = sheet ? 2.0 / std::sqrt(double(n)) : 1.0 / std::cbrt(double(n));
    x.resize(n); y.resize(n); z.resize(n); ax.resize(n); ay.resize(n); az.resize(n); s.assign(n, 1.5 * h);
    for (std::size_t i = 0; i < n; ++i) {
      if (sheet) {
        x[i] = 4.0 * U(rng);
        y[i] = U(rng);
        z[i] = 0.05 * std::sin(1.5 * x[i]) + 1e-3 * A(rng);
      } else {
        x[i] = U(rng);
        y[i] = U(rng);
        z[i] = U(rng);
      }
      ax[i] = h * h * A(rng);
      ay[i] = h * h * A(rng);
      az[i] = h * h * A(rng);
    }
  }
  aero::ParticleSpan span() const { return aero::ParticleSpan{x, y, z, ax, ay, az, s}; }
};

// (1) The direct kernel beside the machine's multiply-add peak, both on all threads.
nlohmann::json bench_direct() {
  nlohmann::json j;
  const std::size_t n = 16384;
  const Cloud c(n, false, 1u);
  aero::SourceSpan S;
  S.particles = c.span();
  std::vector<double> u(n), v(n), w(n), g(9 * n);
  const aero::DirectEvaluator d;
  d.evaluate(S, aero::TargetSpan{c.x, c.y, c.z, u, v, w, g});  // warm-up
  const double inter = double(n) * double(n);
  // the best of seven evaluations at every particle, with or without the gradient (each takes
  // 0.07-0.15 s; a best of three once came out at 40 % of the others', the machine busy for
  // that half second)
  constexpr int kReps = 7;
  auto best_of = [&](const aero::SourceSpan& src, bool grad) {
    double b = 1e300;
    for (int rep = 0; rep < kReps; ++rep) {
      const Timer t;
      d.evaluate(src, aero::TargetSpan{c.x, c.y, c.z, u, v, w, grad ? std::span<double>(g) : std::span<double>()});
      b = std::min(b, t.wall());
    }
    return b;
  };
  for (bool grad : {false, true}) {
    const double best = best_of(S, grad);
    const int flops = grad ? aero::kernels::particle_flops_gradient : aero::kernels::particle_flops_velocity;
    j[grad ? "with_gradient" : "velocity"] = {
        {"interactions", inter}, {"wall_s", best}, {"interactions_per_s", inter / best},
        {"flops_per_interaction", flops}, {"gflop_per_s", inter * flops / best / 1e9}};
  }
  // the peak: independent multiply-add chains on every thread
  const long it = 20000000;
  double best = 1e300, sink = 0.0;
  for (int rep = 0; rep < kReps; ++rep) {
    const Timer t;
    double r = 0.0;
#pragma omp parallel reduction(+ : r)
    r += aero::kernels::fma_peak_loop(it, 1.0 + omp_get_thread_num());
    best = std::min(best, t.wall());
    sink += r;
  }
  const double peak = 2.0 * aero::kernels::fma_peak_lanes * double(it) * omp_get_max_threads() / best / 1e9;
  j["peak_gflop_per_s"] = peak;
  j["peak_loop"] = fmt::format("{} independent fused multiply-adds per iteration per thread (checksum {:.3g})",
                               aero::kernels::fma_peak_lanes, sink);
  j["with_gradient"]["fraction_of_peak"] = j["with_gradient"]["gflop_per_s"].get<double>() / peak;
  j["velocity"]["fraction_of_peak"] = j["velocity"]["gflop_per_s"].get<double>() / peak;
  j["particles"] = n;
  // the segment kernel (the particles' kernel integrated along each segment, induced.hpp): 2048
  // segments 0.05 m long in the same cube, core 0.02 m, at the 16384 particles as targets
  {
    const std::size_t ns = 2048;
    std::mt19937_64 rng(7u);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::vector<double> sax(ns), say(ns), saz(ns), sbx(ns), sby(ns), sbz(ns), sg(ns);
    for (std::size_t k = 0; k < ns; ++k) {
      sax[k] = U(rng); say[k] = U(rng); saz[k] = U(rng);
      sbx[k] = sax[k] + 0.05; sby[k] = say[k] + 0.01; sbz[k] = saz[k];
      sg[k] = U(rng) - 0.5;
    }
    aero::SourceSpan G;
    G.segments = aero::SegmentSpan{sax, say, saz, sbx, sby, sbz, sg, 0.02};
    const double si = double(ns) * double(n);
    nlohmann::json sj;
    for (bool grad : {false, true}) {
      const double b = best_of(G, grad);
      sj[grad ? "with_gradient" : "velocity"] = {{"interactions", si}, {"wall_s", b}, {"interactions_per_s", si / b}};
    }
    sj["segments"] = ns;
    sj["targets"] = n;
    j["segments"] = sj;
  }
  return j;
}

// (2) The fast multipole method: velocity and gradient at every particle; the error against
// direct summation at 1000 sampled particles.
nlohmann::json bench_fmm(std::size_t max_n) {
  nlohmann::json rows = nlohmann::json::array();
  const aero::FmmOptions o;
  for (std::size_t n : {std::size_t(10000), std::size_t(30000), std::size_t(100000), std::size_t(300000),
                        std::size_t(1000000)}) {
    if (n > max_n) break;
    for (bool sheet : {false, true}) {
      const Cloud c(n, sheet, 42u + static_cast<unsigned>(n));
      aero::SourceSpan S;
      S.particles = c.span();
      std::vector<double> u(n), v(n), w(n), g(9 * n);
      // the best of three fresh evaluators up to 1e5 particles (a single 40 ms evaluation moves by
      // tens of per cent with the machine's state), one above
      double wall = 1e300;
      aero::FmmStats st;
      for (int rep = 0; rep < (n <= 100000 ? 3 : 1); ++rep) {
        const aero::FmmEvaluator f(o);
        const Timer t;
        f.evaluate(S, aero::TargetSpan{c.x, c.y, c.z, u, v, w, g});
        const double tw = t.wall();
        if (tw < wall) {
          wall = tw;
          st = f.stats();
        }
      }
      const std::size_t k = 1000;
      std::vector<double> x(k), y(k), z(k), ud(k), vd(k), wd(k);
      std::vector<std::size_t> idx(k);
      for (std::size_t q = 0; q < k; ++q) {
        idx[q] = q * n / k;
        x[q] = c.x[idx[q]]; y[q] = c.y[idx[q]]; z[q] = c.z[idx[q]];
      }
      aero::DirectEvaluator().evaluate(S, aero::TargetSpan{x, y, z, ud, vd, wd, {}});
      double e2 = 0.0, r2 = 0.0;
      for (std::size_t q = 0; q < k; ++q) {
        const std::size_t i = idx[q];
        e2 += std::pow(u[i] - ud[q], 2) + std::pow(v[i] - vd[q], 2) + std::pow(w[i] - wd[q], 2);
        r2 += ud[q] * ud[q] + vd[q] * vd[q] + wd[q] * wd[q];
      }
      rows.push_back({{"particles", n}, {"distribution", sheet ? "sheet" : "cube"}, {"wall_s", wall},
                      {"s_per_particle", wall / double(n)}, {"rms_relative_error", std::sqrt(e2 / r2)},
                      {"memory_bytes_per_particle", double(st.bytes) / double(n)},
                      {"m2l", st.m2l}, {"direct_chosen", st.direct}, {"tree_build_s", st.build_s},
                      {"upward_s", st.upward_s}, {"downward_s", st.downward_s}, {"leaves_s", st.leaves_s},
                      {"p2p_interactions_per_target", st.p2p_interactions / double(n)}});
    }
  }
  nlohmann::json j;
  j["order"] = o.order;
  j["theta"] = o.theta;
  j["leaf_size"] = o.leaf_size;
  j["rows"] = rows;
  return j;
}

// (2b) A body's point sources (the surface panels' far field at wake points): the treecode
// against direct summation, both with the mirror image, at 16384 targets between the body and
// 10 m behind it; the sources on both sides of a thin wing of chord 1 m and span 4.56 m (nc
// chordwise, cosine spaced, times ns spanwise), strengths of random sign.
nlohmann::json bench_sources() {
  nlohmann::json rows = nlohmann::json::array();
  const std::size_t m = 16384;
  std::mt19937_64 rng(3u);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> tx(m), ty(m), tz(m);
  for (std::size_t i = 0; i < m; ++i) {
    tx[i] = -1.0 + 5.5 * (1.0 + U(rng));
    ty[i] = 2.5 + 2.5 * U(rng);
    tz[i] = 0.5 * U(rng);
  }
  for (const auto& [nc, ns] : {std::pair{24, 24}, std::pair{48, 64}, std::pair{96, 128}}) {
    std::vector<double> x, y, z, q;
    for (int i = 0; i < nc; ++i)
      for (int j = 0; j < ns; ++j) {
        const int h = nc / 2;
        const double c = 0.5 * (1.0 - std::cos(std::numbers::pi * ((i % h) + 0.5) / h));
        x.push_back(c);
        y.push_back(4.56 * (j + 0.5) / ns);
        z.push_back((i < h ? 0.06 : -0.06) * std::sqrt(c) * (1.0 - c));
        q.push_back(0.01 * U(rng));
      }
    const std::size_t n = x.size();
    std::vector<double> ud(12 * m), ut(12 * m);  // per target: velocity, then gradient
    auto timed = [&](auto&& add_one, std::vector<double>& out) {
      double best = 1e300;
      for (int rep = 0; rep < 3; ++rep) {
        const Timer t;
        const long ml = static_cast<long>(m);
#pragma omp parallel for schedule(static)
        for (long i = 0; i < ml; ++i) {
          const double P[3] = {tx[i], ty[i], tz[i]};
          double u[3] = {0, 0, 0}, g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
          add_one(P, u, g);
          for (int a = 0; a < 3; ++a) out[12 * i + a] = u[a];
          for (int a = 0; a < 9; ++a) out[12 * i + 3 + a] = g[a];
        }
        best = std::min(best, t.wall());
      }
      return best;
    };
    const double td = timed(
        [&](const double* P, double* u, double* g) {
          aero::kernels::point_sources(x.data(), y.data(), z.data(), q.data(), n, false, P, u, g);
          aero::kernels::point_sources(x.data(), y.data(), z.data(), q.data(), n, true, P, u, g);
        },
        ud);
    const aero::PointSourceTree tree(x.data(), y.data(), z.data(), q.data(), n, {}, aero::PointSourceTree::kTheta);
    const double tt = timed(
        [&](const double* P, double* u, double* g) {
          tree.add(P, false, u, g);
          tree.add(P, true, u, g);
        },
        ut);
    double e2[2] = {0.0, 0.0}, r2[2] = {0.0, 0.0};  // velocity, gradient
    for (std::size_t i = 0; i < 12 * m; ++i) {
      const int part = i % 12 < 3 ? 0 : 1;
      e2[part] += std::pow(ut[i] - ud[i], 2);
      r2[part] += ud[i] * ud[i];
    }
    rows.push_back({{"sources", n}, {"targets", m}, {"direct_wall_s", td}, {"tree_wall_s", tt},
                    {"speedup", td / tt}, {"rms_relative_error", std::sqrt(e2[0] / r2[0])},
                    {"rms_relative_error_gradient", std::sqrt(e2[1] / r2[1])}});
  }
  nlohmann::json j;
  j["order"] = aero::PointSourceTree::kOrder;
  j["theta"] = aero::PointSourceTree::kTheta;
  j["min_expand"] = aero::PointSourceTree::kMinExpand;
  j["rows"] = rows;
  return j;
}

// (2b) The surface panels' influence matrices (doublet and source, with the mirror image) at their
// own collocation points, as every coupling iteration of a flexible panel wing rebuilds them: the
// seed case's NACA 0012 wing (semi-span 4.56 m, chord 1 m, 24 x 12 cosine panels a side, far
// field beyond 5 diameters), the vector kernels against the scalar twin; best of 5 (twin: of 2).
nlohmann::json bench_panel_influence() {
  aero::WingSpec w;
  w.semi_span = 4.56;
  w.chord = 1.0;
  w.symmetric = true;
  w.airfoil = aero::Airfoil::parse("NACA0012");
  w.chordwise = 12;
  w.spanwise = 24;
  w.chord_spacing = aero::Spacing::cosine;
  w.span_spacing = aero::Spacing::cosine;
  const aero::SurfaceGrid g = aero::build_thick_surface(w);
  const aero::PanelMesh mesh = aero::panel_mesh(g);
  const aero::PanelGeometry geo = aero::panel_geometry(mesh, g.nodes);
  std::vector<int> self(geo.centre.size());
  for (std::size_t k = 0; k < self.size(); ++k) self[k] = static_cast<int>(k);
  const double far = aero::PanelOptions{}.far_field_ratio;
  Eigen::MatrixXd D, S, D0, S0;
  auto best_of = [&](int reps, auto&& f) {
    double best = 1e300;
    for (int r = 0; r < reps; ++r) {
      const Timer t;
      f();
      best = std::min(best, t.wall());
    }
    return best;
  };
  const double tk = best_of(5, [&] { aero::panel_detail::body_influence(mesh, g.nodes, geo, far, geo.centre, D, S, &self); });
  const double tr =
      best_of(2, [&] { aero::panel_detail::body_influence_reference(mesh, g.nodes, geo, far, geo.centre, D0, S0, &self); });
  const double dd = ((D - D0).array().abs().rowwise().maxCoeff() / D0.array().abs().rowwise().maxCoeff()).maxCoeff();
  const double ds = ((S - S0).array().abs().rowwise().maxCoeff() / S0.array().abs().rowwise().maxCoeff()).maxCoeff();
  return {{"panels", mesh.size()}, {"points", geo.centre.size()}, {"far_field_ratio", far},
          {"kernels_wall_s", tk}, {"twin_wall_s", tr}, {"speedup", tr / tk},
          {"largest_difference_doublet", dd}, {"largest_difference_source", ds}};
}

// (3) examples/wing_ar8.yaml end to end, with the fast multipole method and with direct summation.
nlohmann::json bench_wing(const std::string& file) {
  nlohmann::json j;
  j["case"] = file;
  const auto tmp = std::filesystem::temp_directory_path() / fmt::format("swirl-bench-{}", ::getpid());
  for (const char* method : {"fmm", "direct"}) {
    const auto dir = tmp / method;
    const auto c = caseio::Case::load(file, {std::string("wake.summation=") + method, "output.dir=" + dir.string()});
    AeroRunSettings st;
    st.quiet = true;
    st.command_line = "swirl bench";
    const Timer t;
    run_aero(c, st);
    const double wall = t.wall();
    std::ifstream in(dir / "run.json");
    const auto r = nlohmann::json::parse(in);
    j[method] = {{"wall_s", wall}, {"particles", r["particles"]}, {"CL", r["CL"]}};
    j["model"] = c.text("wing.aero_mesh.model");
  }
  std::filesystem::remove_all(tmp);
  j["CL_relative_difference"] = j["fmm"]["CL"].get<double>() / j["direct"]["CL"].get<double>() - 1.0;
  return j;
}

// (4) A hover rotor with lifting lines and particle wake (the A8 setting) against steady BEM with
// the same polar: a two-blade untwisted NACA 0012 rotor of the Caradonna-Tung size (R 1.143 m,
// c 0.1905 m, root 0.2 R, 1250 rpm, collective 8 deg), 16 strips, 10 deg steps, 8 revolutions
// from an impulsive start, mean over the last; with the default core and with a 0.3 m core. Without
// the blow-up limit: the rolled-up starting vortex below the rotor passes it (a particle stretched
// 100 times) at step 280 with the default core, and the figure is the one A8 has always been read
// from; the largest stretch is printed beside it.
nlohmann::json bench_hover() {
  using namespace swirl::aero;
  const double pi = std::numbers::pi, deg = pi / 180.0, rho = 1.225;
  const RotorSpec sp = a8_hover_rotor_spec(16);
  const auto polar = std::make_shared<const Polar>(Polar::read_csv(shipped_naca0012_polar_path()));
  const auto rotor = std::make_shared<const Rotor>(sp, polar);
  const double omega = 1250.0 * 2 * pi / 60, collective = 8.0 * deg;
  const double scale = rho * pi * sp.radius * sp.radius * std::pow(omega * sp.radius, 2);  // C_T = T / scale
  const BemResult bem = solve_bem(*rotor, 0.0, omega, rho, collective);
  nlohmann::json j;
  j["CT_bem"] = bem.thrust / scale;
  j["CQ_bem"] = bem.torque / (scale * sp.radius);
  nlohmann::json rows = nlohmann::json::array();
  for (double core : {0.0, 0.3}) {
    RotorWakeOptions o;
    o.density = rho;
    o.dt = 10.0 * deg / omega;
    o.nominal_omega = omega;
    o.core_radius = core;
    o.max_stretch = 0.0;
    const LiftingLineRotor model(rotor, o, std::make_shared<FmmEvaluator>());
    RotorPose pose;  // shaft along -z: thrust along +z
    pose.R_GH << 0, 1, 0, 0, 0, -1, -1, 0, 0;
    pose.omega = omega;
    pose.collective = collective;
    const Timer t;
    nlohmann::json r;
    r["core_m"] = model.core_radius();
    try {
      const RotorWakeRun run = march_rotor_wake(model, pose, 8, 1);
      r["wall_s"] = t.wall();
      r["particles"] = run.state.particles.size();
      r["CT"] = run.mean.thrust / scale;
      r["CQ"] = run.mean.torque / (scale * sp.radius);
      r["thrust_ratio_to_bem"] = run.mean.thrust / bem.thrust;
      r["particle_stretch_max"] = max_stretch(run.state.particles);
    } catch (const std::exception& e) {
      r["failed"] = e.what();
    }
    rows.push_back(r);
  }
  j["rows"] = rows;
  return j;
}

}  // namespace

int run_bench(bool json, const std::string& seed_case, std::size_t max_particles, bool end_to_end) {
  nlohmann::json out;
  out["threads"] = omp_get_max_threads();
  out["structure_stepping"] = bench_structure(seed_case);
  out["matrix_pencil"] = bench_pencil();
  out["direct_kernel"] = bench_direct();
  out["fast_summation"] = bench_fmm(max_particles);
  out["body_sources"] = bench_sources();
  out["panel_influence"] = bench_panel_influence();
  if (end_to_end) {
    out["wing_ar8"] = bench_wing(SWIRL_SOURCE_DIR "/examples/wing_ar8.yaml");
    out["hover_rotor"] = bench_hover();
  }
  out["units"] = {{"wall_s", "s"}, {"s_per_particle", "s"}, {"gflop_per_s", "1e9 flop/s"},
                  {"interactions_per_s", "1/s"}, {"memory_bytes_per_particle", "byte"},
                  {"cpu_s_per_simulated_s", "s/s"}, {"wall_s_per_simulated_s", "s/s"}};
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
  const auto& d = out["direct_kernel"];
  fmt::print("direct kernel ({} x {} particles, {} threads; peak by a multiply-add loop: {:.1f} GFLOP/s):\n",
             d["particles"].get<std::size_t>(), d["particles"].get<std::size_t>(), out["threads"].get<int>(),
             d["peak_gflop_per_s"].get<double>());
  for (const char* k : {"velocity", "with_gradient"})
    fmt::print("  {:<14} {:.3g} interactions/s, {} flop each: {:.1f} GFLOP/s = {:.0f} % of peak\n", k,
               d[k]["interactions_per_s"].get<double>(), d[k]["flops_per_interaction"].get<int>(),
               d[k]["gflop_per_s"].get<double>(), 100.0 * d[k]["fraction_of_peak"].get<double>());
  const auto& sgk = d["segments"];
  fmt::print("  segments ({} x {} targets, the particles' kernel integrated along each): velocity {:.3g}, "
             "with gradient {:.3g} interactions/s\n", sgk["segments"].get<std::size_t>(),
             sgk["targets"].get<std::size_t>(), sgk["velocity"]["interactions_per_s"].get<double>(),
             sgk["with_gradient"]["interactions_per_s"].get<double>());
  const auto& f = out["fast_summation"];
  fmt::print("fast multipole method (order {}, theta {}, leaf {}), velocity and gradient at every particle:\n",
             f["order"].get<int>(), f["theta"].get<double>(), f["leaf_size"].get<int>());
  fmt::print("  {:>9} {:<6} {:>9} {:>13} {:>11} {:>12} {:>8}   where the time goes (s): tree+plan / P2M+M2M / "
             "M2L+L2L / L2P+P2P, P2P per target\n", "particles", "cloud", "wall s", "us/particle",
             "rms error", "bytes/part.", "M2L");
  for (const auto& r : f["rows"])
    fmt::print("  {:>9} {:<6} {:>9.3f} {:>13.2f} {:>11.2e} {:>12.0f} {:>8}   {:.3f} / {:.3f} / {:.3f} / {:.3f}, "
               "{:.0f}{}\n", r["particles"].get<std::size_t>(),
               r["distribution"].get<std::string>(), r["wall_s"].get<double>(),
               1e6 * r["s_per_particle"].get<double>(), r["rms_relative_error"].get<double>(),
               r["memory_bytes_per_particle"].get<double>(), r["m2l"].get<std::size_t>(),
               r["tree_build_s"].get<double>(), r["upward_s"].get<double>(), r["downward_s"].get<double>(),
               r["leaves_s"].get<double>(), r["p2p_interactions_per_target"].get<double>(),
               r["direct_chosen"].get<bool>() ? " (direct)" : "");
  const auto& bs = out["body_sources"];
  fmt::print("body point sources with their images, velocity and gradient (treecode order {}, theta {}, clusters of "
             "more than {} sources expanded):\n", bs["order"].get<int>(), bs["theta"].get<double>(),
             bs["min_expand"].get<int>());
  for (const auto& r : bs["rows"])
    fmt::print("  {:>6} sources x 2 at {} targets: direct {:.4f} s, treecode {:.4f} s ({:.2f} x), rms error velocity "
               "{:.2e}, gradient {:.2e}\n",
               r["sources"].get<std::size_t>(), r["targets"].get<std::size_t>(), r["direct_wall_s"].get<double>(),
               r["tree_wall_s"].get<double>(), r["speedup"].get<double>(), r["rms_relative_error"].get<double>(),
               r["rms_relative_error_gradient"].get<double>());
  const auto& pi = out["panel_influence"];
  fmt::print("surface panels' influence matrices with the image ({} panels at their collocation points, far field "
             "beyond {} diameters): vector kernels {:.2f} ms, scalar twin {:.2f} ms ({:.2f} x); largest difference "
             "relative to its row's largest entry: doublet {:.1e}, source {:.1e}\n",
             pi["panels"].get<int>(), pi["far_field_ratio"].get<double>(), 1e3 * pi["kernels_wall_s"].get<double>(),
             1e3 * pi["twin_wall_s"].get<double>(), pi["speedup"].get<double>(),
             pi["largest_difference_doublet"].get<double>(), pi["largest_difference_source"].get<double>());
  if (out.contains("wing_ar8")) {
    const auto& e = out["wing_ar8"];
    for (const char* m : {"fmm", "direct"})
      fmt::print("examples/wing_ar8.yaml ({}), {:<6}: {:.2f} s wall, {} particles at the end, C_L = {:.7f}\n",
                 e["model"].get<std::string>(), m, e[m]["wall_s"].get<double>(), e[m]["particles"].get<std::size_t>(),
                 e[m]["CL"].get<double>());
    fmt::print("  C_L fmm against direct: {:+.2e} relative\n", e["CL_relative_difference"].get<double>());
  }
  if (out.contains("hover_rotor")) {
    const auto& h = out["hover_rotor"];
    fmt::print("hover rotor, lifting lines + particle wake (2 blades, untwisted, 8 deg, 8 revolutions); "
               "BEM: C_T {:.5f}, C_Q {:.6f}\n", h["CT_bem"].get<double>(), h["CQ_bem"].get<double>());
    for (const auto& r : h["rows"]) {
      if (r.contains("failed")) {
        fmt::print("  core {:.3f} m: failed: {}\n", r["core_m"].get<double>(), r["failed"].get<std::string>());
        continue;
      }
      fmt::print("  core {:.3f} m: C_T {:.5f} ({:.3f} of BEM), C_Q {:.6f}, {} particles, largest particle stretch "
                 "{:.3g} (the runs' limit is {:g}; none here), {:.1f} s wall\n",
                 r["core_m"].get<double>(), r["CT"].get<double>(), r["thrust_ratio_to_bem"].get<double>(),
                 r["CQ"].get<double>(), r["particles"].get<std::size_t>(), r["particle_stretch_max"].get<double>(),
                 swirl::aero::kDefaultMaxStretch, r["wall_s"].get<double>());
    }
  }
  return 0;
}

}  // namespace swirl::app
