// Matrix pencil against exact signals (VALIDATION.md M1-M3) and seeded noise (M2).
#include "swirl/coupling/errors.hpp"
#include "swirl/coupling/matrix_pencil.hpp"
#include "swirl/coupling/sweep_command.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

using swirl::stability::matrix_pencil;
using swirl::stability::PencilMode;
using swirl::stability::PencilOptions;
using swirl::stability::PencilResult;

namespace {
constexpr double kPi = std::numbers::pi;

// e^(-zeta w t) cos(w_d t + phi), w = 2 pi f (natural), w_d = w sqrt(1 - zeta^2)
double mode(double t, double f, double zeta, double amp, double phi) {
  const double w = 2 * kPi * f;
  return amp * std::exp(-zeta * w * t) * std::cos(w * std::sqrt(1 - zeta * zeta) * t + phi);
}

// The M1 signal: y = e^(-z1 w1 t) cos(w_d1 t) + 0.5 e^(-z2 w2 t) sin(w_d2 t + 0.3)
Eigen::MatrixXd m1_signal(int n, double dt) {
  Eigen::MatrixXd y(n, 1);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    y(k, 0) = mode(t, 2.0, 0.02, 1.0, 0.0) + mode(t, 5.0, 0.05, 0.5, 0.3 - kPi / 2);
  }
  return y;
}

const PencilMode* nearest(const PencilResult& r, double f) {
  const PencilMode* best = nullptr;
  for (const auto& m : r.modes)
    if (!best || std::fabs(m.frequency_hz - f) < std::fabs(best->frequency_hz - f)) best = &m;
  return best;
}

// Standard normal deviates from the fully specified mt19937_64 by Box-Muller, so the
// realisations are the same with every standard library.
struct Gauss {
  std::mt19937_64 gen;
  explicit Gauss(std::uint64_t seed) : gen(seed) {}
  double uniform() { return (static_cast<double>(gen() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double operator()() {
    return std::sqrt(-2.0 * std::log(uniform())) * std::cos(2 * kPi * uniform());
  }
};
}  // namespace

TEST_CASE("M1: noise-free two-mode signal, frequency and damping to 1e-6", "[validation]") {
  const PencilResult r = matrix_pencil(m1_signal(300, 0.01), 0.01);
  REQUIRE(r.modes.size() == 2);
  const double ref_f[2] = {2.0, 5.0}, ref_z[2] = {0.02, 0.05}, ref_a[2] = {1.0, 0.5};
  const double ref_phi[2] = {0.0, 0.3 - kPi / 2};
  for (int i = 0; i < 2; ++i) {
    const auto& m = r.modes[i];
    std::printf("M1 mode %d: f = %.10f Hz (ref %.1f), zeta = %.10f (ref %.2f), A = %.8f (ref %.1f), "
                "phase = %.8f (ref %.8f), confidence %.3f\n", i + 1, m.frequency_hz, ref_f[i],
                m.damping_ratio, ref_z[i], m.amplitude[0], ref_a[i], m.phase_rad[0], ref_phi[i], m.confidence);
    CHECK(std::fabs(m.frequency_hz - ref_f[i]) / ref_f[i] < 1e-6);
    CHECK(std::fabs(m.damping_ratio - ref_z[i]) / ref_z[i] < 1e-6);
    CHECK(std::fabs(m.amplitude[0] - ref_a[i]) / ref_a[i] < 1e-6);
    CHECK(std::fabs(m.phase_rad[0] - ref_phi[i]) < 1e-6);
    CHECK(m.confidence > 0.99);
  }
  std::printf("M1 order %d, fit residual %.2e\n", r.order, r.fit_residual);
  CHECK(r.order == 4);
  CHECK(r.fit_residual < 1e-9);
}

TEST_CASE("M2: 30 dB white noise, 200 seeded realisations", "[validation]") {
  const int n = 300, runs = 200;
  const double dt = 0.01;
  const Eigen::MatrixXd clean = m1_signal(n, dt);
  const double rms = std::sqrt(clean.squaredNorm() / n);
  const double sigma = rms / std::pow(10.0, 30.0 / 20.0);  // SNR 30 dB on power
  for (const bool fixed_order : {false, true}) {
    Gauss g(20261212);
    double sum_dz = 0, sum_df = 0, sum_z = 0, sum_z2 = 0;
    int found = 0, exact_order = 0;
    for (int run = 0; run < runs; ++run) {
      Eigen::MatrixXd y = clean;
      for (int k = 0; k < n; ++k) y(k, 0) += sigma * g();
      PencilOptions opt;
      if (fixed_order) opt.modes = 2;
      opt.estimate_confidence = false;
      const PencilResult r = matrix_pencil(y, dt, opt);
      if (r.order == 4) ++exact_order;
      const PencilMode* m = nearest(r, 2.0);
      if (!m || std::fabs(m->frequency_hz - 2.0) > 0.2) continue;
      ++found;
      sum_dz += std::fabs(m->damping_ratio - 0.02);
      sum_df += std::fabs(m->frequency_hz - 2.0) / 2.0;
      sum_z += m->damping_ratio;
      sum_z2 += m->damping_ratio * m->damping_ratio;
    }
    const double mean_dz = sum_dz / found, mean_df = sum_df / found;
    const double mean_z = sum_z / found, sd_z = std::sqrt(sum_z2 / found - mean_z * mean_z);
    std::printf("M2 (%s order): mode 1 found in %d/%d; mean |dzeta| = %.5f (limit 0.002), mean |df|/f = "
                "%.5f %% (limit 0.1 %%); zeta mean %.5f, spread (sd) %.5f (ref 0.02)\n",
                fixed_order ? "fixed" : "automatic", found, runs, mean_dz, 100 * mean_df, mean_z, sd_z);
    std::printf("M2 (%s order): the order is the true 4 poles in %d/%d realisations\n",
                fixed_order ? "fixed" : "automatic", exact_order, runs);
    CHECK(found == runs);
    CHECK(exact_order >= 190);  // the noise floor is not mistaken for modes
    CHECK(mean_dz < 0.002);
    CHECK(mean_df < 0.001);
  }
}

TEST_CASE("M3: growing mode, zeta = -0.01, to 1e-6", "[validation]") {
  const double dt = 0.01;
  Eigen::MatrixXd y(300, 1);
  for (int k = 0; k < 300; ++k) y(k, 0) = mode(k * dt, 3.0, -0.01, 0.2, 0.7);
  const PencilResult r = matrix_pencil(y, dt);
  REQUIRE(r.modes.size() == 1);
  const auto& m = r.modes[0];
  std::printf("M3: f = %.10f Hz (ref 3), zeta = %.10f (ref -0.01)\n", m.frequency_hz, m.damping_ratio);
  CHECK(std::fabs(m.frequency_hz - 3.0) / 3.0 < 1e-6);
  CHECK(std::fabs(m.damping_ratio + 0.01) / 0.01 < 1e-6);
  CHECK(m.amplitude[0] == Approx(0.2).epsilon(1e-6));
}

TEST_CASE("two modes 10 % apart are both found when the record resolves them", "[validation]") {
  // 5.0 and 5.5 Hz; a 4 s record spans 8 beat periods (1 / 0.5 Hz = 2 s)
  const double dt = 0.01;
  Eigen::MatrixXd y(400, 1);
  for (int k = 0; k < 400; ++k) y(k, 0) = mode(k * dt, 5.0, 0.01, 1.0, 0.2) + mode(k * dt, 5.5, 0.015, 0.8, -0.4);
  const PencilResult r = matrix_pencil(y, dt);
  REQUIRE(r.modes.size() == 2);
  std::printf("close modes: %.8f Hz zeta %.8f, %.8f Hz zeta %.8f (ref 5.0/0.01, 5.5/0.015)\n",
              r.modes[0].frequency_hz, r.modes[0].damping_ratio, r.modes[1].frequency_hz,
              r.modes[1].damping_ratio);
  CHECK(r.modes[0].frequency_hz == Approx(5.0).epsilon(1e-6));
  CHECK(r.modes[1].frequency_hz == Approx(5.5).epsilon(1e-6));
  CHECK(r.modes[0].damping_ratio == Approx(0.01).epsilon(1e-5));
  CHECK(r.modes[1].damping_ratio == Approx(0.015).epsilon(1e-5));
}

TEST_CASE("several channels share the poles, amplitudes per channel", "[unit]") {
  const double dt = 0.005;
  const int n = 400;
  Eigen::MatrixXd y(n, 2);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    y(k, 0) = mode(t, 4.0, 0.03, 0.05, 0.0) + mode(t, 9.0, 0.02, 0.001, 1.0);  // heave, m
    y(k, 1) = mode(t, 4.0, 0.03, 0.002, 0.5) + mode(t, 9.0, 0.02, 0.01, -1.0); // pitch, rad
  }
  const PencilResult r = matrix_pencil(y, dt);
  REQUIRE(r.modes.size() == 2);
  std::printf("two channels: %.8f Hz A = (%.6f, %.6f), %.8f Hz A = (%.6f, %.6f)\n", r.modes[0].frequency_hz,
              r.modes[0].amplitude[0], r.modes[0].amplitude[1], r.modes[1].frequency_hz,
              r.modes[1].amplitude[0], r.modes[1].amplitude[1]);
  CHECK(r.modes[0].frequency_hz == Approx(4.0).epsilon(1e-8));
  CHECK(r.modes[1].frequency_hz == Approx(9.0).epsilon(1e-8));
  CHECK(r.modes[0].amplitude[0] == Approx(0.05).epsilon(1e-8));
  CHECK(r.modes[0].amplitude[1] == Approx(0.002).epsilon(1e-8));
  CHECK(r.modes[1].amplitude[1] == Approx(0.01).epsilon(1e-8));
  CHECK(r.modes[1].phase_rad[0] == Approx(1.0).epsilon(1e-8));
}

TEST_CASE("band, fixed order and bad data", "[unit]") {
  const Eigen::MatrixXd y = m1_signal(300, 0.01);
  PencilOptions opt;
  opt.band = std::make_pair(3.0, 10.0);
  const PencilResult r = matrix_pencil(y, 0.01, opt);
  REQUIRE(r.modes.size() == 1);
  CHECK(r.modes[0].frequency_hz == Approx(5.0).epsilon(1e-6));
  PencilOptions one;
  one.modes = 1;
  CHECK(matrix_pencil(y, 0.01, one).order == 2);

  Eigen::MatrixXd flat = Eigen::MatrixXd::Constant(100, 1, 3.0);
  CHECK_THROWS_AS(matrix_pencil(flat, 0.01), swirl::InputError);
  Eigen::MatrixXd bad = y;
  bad(10, 0) = std::nan("");
  CHECK_THROWS_AS(matrix_pencil(bad, 0.01), swirl::InputError);
  PencilOptions many;
  many.modes = 40;
  CHECK_THROWS_AS(matrix_pencil(y, 0.01, many), swirl::InputError);
}

TEST_CASE("real poles: a growing exponential and an offset beside a damped mode, rates and amplitudes to 1e-8",
          "[unit]") {
  // y_c = a_c e^(0.8 t) + b_c + mode(3 Hz, zeta 0.02): the pencil lists the oscillatory pair as a
  // mode and the two real poles (0.8 /s and 0, the offset) apart, with signed amplitudes.
  const double dt = 0.005;
  const int n = 400;
  Eigen::MatrixXd y(n, 2);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    y(k, 0) = 0.4 * std::exp(0.8 * t) + 0.05 + mode(t, 3.0, 0.02, 1.0, 0.2);
    y(k, 1) = -0.1 * std::exp(0.8 * t) + 0.02 + mode(t, 3.0, 0.02, 0.3, 1.1);
  }
  const PencilResult r = matrix_pencil(y, dt);
  REQUIRE(r.modes.size() == 1);
  REQUIRE(r.real_poles.size() == 2);
  const auto& g = r.real_poles[0];  // the fastest-growing first
  const auto& o = r.real_poles[1];
  std::printf("real poles: %.12f /s (ref 0.8), amplitudes %.12f, %.12f (ref 0.4, -0.1); offset %.3e /s (ref 0), "
              "amplitudes %.12f, %.12f (ref 0.05, 0.02); mode %.10f Hz (ref 3)\n",
              g.s, g.amplitude[0] * g.sign[0], g.amplitude[1] * g.sign[1], o.s, o.amplitude[0] * o.sign[0],
              o.amplitude[1] * o.sign[1], r.modes[0].frequency_hz);
  CHECK(std::fabs(g.s - 0.8) < 1e-8);
  CHECK(std::fabs(g.amplitude[0] * g.sign[0] - 0.4) < 1e-8);
  CHECK(std::fabs(g.amplitude[1] * g.sign[1] + 0.1) < 1e-8);
  CHECK(std::fabs(o.s) < 1e-8);
  CHECK(std::fabs(o.amplitude[0] * o.sign[0] - 0.05) < 1e-8);
  CHECK(std::fabs(o.amplitude[1] * o.sign[1] - 0.02) < 1e-8);
  CHECK(std::fabs(r.modes[0].frequency_hz - 3.0) < 1e-8);
}

TEST_CASE("the sweep's reading of a speed: static divergence is a real pole growing by e over the window", "[unit]") {
  // tip heave and pitch as a sweep sees them: a lightly damped 13 Hz mode, an offset, and a
  // non-oscillatory term e^(r t) over a 1.4 s window. Diverging only when r x window >= 1. And a
  // growing response fitted by a pair with under half a cycle in the window counts as a real pole.
  const double dt = 0.005;
  const int n = 281;  // window (n - 1) dt = 1.4 s
  const auto signal = [&](double r) {
    Eigen::MatrixXd y(n, 2);
    for (int k = 0; k < n; ++k) {
      const double t = k * dt;
      y(k, 0) = mode(t, 13.0, 0.025, 1e-3, 0.3) + 5e-4 * std::exp(r * t) + 2e-4;
      y(k, 1) = mode(t, 13.0, 0.025, 4e-4, 1.0) + 2e-4 * std::exp(r * t) - 1e-4;
    }
    return y;
  };
  const std::pair<double, double> band{0.5, 0.4 / dt};
  struct Case { double r; bool diverging; };
  for (const Case c : {Case{1.5, true}, Case{0.5, false}, Case{-0.3, false}}) {
    const swirl::coupling::SpeedModes s = swirl::coupling::analyse_speed(signal(c.r), dt, band);
    REQUIRE(s.leading_rate_per_s);
    // a decaying term leaves the offset (rate 0) as the leading real pole
    const double expect = std::max(c.r, 0.0);
    std::printf("static term e^(%.1f t) over %.2f s: leading real pole %.10f /s (ref %.1f), diverging %d (ref %d); "
                "mode %.8f Hz (ref 13)\n",
                c.r, s.window_s, *s.leading_rate_per_s, expect, int(s.diverging), int(c.diverging),
                s.pencil.modes.empty() ? 0.0 : s.pencil.modes[0].frequency_hz);
    CHECK(std::fabs(*s.leading_rate_per_s - expect) < 1e-7);
    CHECK(s.diverging == c.diverging);
    // the decaying pole is found beside the offset (it sets the divergence speed's interpolation)
    if (c.r < 0) {
      REQUIRE(s.decay_rate_per_s);
      std::printf("  decaying real pole %.10f /s (ref %.1f)\n", *s.decay_rate_per_s, c.r);
      CHECK(std::fabs(*s.decay_rate_per_s - c.r) < 1e-7);
    }
    REQUIRE(s.pencil.modes.size() == 1);
    CHECK(std::fabs(s.pencil.modes[0].frequency_hz - 13.0) < 1e-7);
  }
}

TEST_CASE("the sweep's reading: a pair with under half a cycle in the window is a non-oscillatory term", "[unit]") {
  // y = 1e-3 e^(6 t) cos(2 pi 0.2 t + 0.4) + a damped 13 Hz mode over 1 s: 0.2 cycle of the slow
  // pair, which grows like a static divergence; it must not be read as a growing 0.98 Hz mode.
  const double dt = 0.005;
  const int n = 201;
  Eigen::MatrixXd y(n, 1);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    y(k, 0) = 1e-3 * std::exp(6.0 * t) * std::cos(2 * kPi * 0.2 * t + 0.4) + mode(t, 13.0, 0.025, 1e-2, 0.3);
  }
  const swirl::coupling::SpeedModes s = swirl::coupling::analyse_speed(y, dt, {0.5, 80.0});
  REQUIRE(s.leading_rate_per_s);
  std::printf("slow growing pair: leading non-oscillatory rate %.10f /s (ref 6), diverging %d (ref 1), modes in the band %zu "
              "(ref 1: 13 Hz)\n", *s.leading_rate_per_s, int(s.diverging), s.pencil.modes.size());
  CHECK(std::fabs(*s.leading_rate_per_s - 6.0) < 1e-6);
  CHECK(s.diverging);
  REQUIRE(s.pencil.modes.size() == 1);
  CHECK(std::fabs(s.pencil.modes[0].frequency_hz - 13.0) < 1e-6);
}

TEST_CASE("separate_slow_pairs: a ramp beside a damped mode is no mode of huge amplitude", "[unit]") {
  // session 35, from a bug hunt: y = 2 t + e^(-0.2 t) cos(2 pi 3 t) over 2 s; a ramp is a double
  // pole at zero, which the pencil splits into a slow pair of opposite huge amplitudes (swirl mpe
  // listed it as a 0 Hz mode of amplitude 8e6 m). After separate_slow_pairs the modes are the
  // 3 Hz one alone (zeta = 0.2 / (2 pi 3)), and the slow terms are real poles whose values at the
  // start add up to the ramp's, 0.
  const double dt = 0.01;
  const int n = 200;
  Eigen::MatrixXd y(n, 1);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    y(k, 0) = 2.0 * t + std::exp(-0.2 * t) * std::cos(2 * kPi * 3.0 * t);
  }
  PencilResult r = matrix_pencil(y, dt);
  const std::size_t before = r.modes.size();
  swirl::stability::separate_slow_pairs(r, (n - 1) * dt);
  double start = 0, pair_hz = 0;
  for (const auto& p : r.real_poles) {
    start += p.amplitude[0] * p.sign[0];
    pair_hz = std::max(pair_hz, p.pair_frequency_hz);
  }
  std::printf("ramp + 3 Hz: %zu pencil modes before, %zu after (ref 1); mode %.8f Hz (damped) zeta %.8f (ref 3, %.8f); "
              "%zu real poles, slowest pair %.3g Hz, their sum at t = 0 %.3e (ref 0)\n",
              before, r.modes.size(), r.modes.empty() ? 0.0 : r.modes[0].damped_frequency_hz,
              r.modes.empty() ? 0.0 : r.modes[0].damping_ratio, 0.2 / std::hypot(0.2, 2 * kPi * 3.0),
              r.real_poles.size(), pair_hz, start);
  REQUIRE(r.modes.size() == 1);
  CHECK(std::fabs(r.modes[0].damped_frequency_hz - 3.0) < 1e-6);
  CHECK(std::fabs(r.modes[0].damping_ratio - 0.2 / std::hypot(0.2, 2 * kPi * 3.0)) < 1e-6);
  CHECK(!r.real_poles.empty());
  CHECK(std::fabs(start) < 1e-6);
}

TEST_CASE("the sweep's reading: a rotor's blade-passage harmonic is no candidate for the critical mode", "[unit]") {
  // y = a 13 Hz mode at 2 % damping + a 30 Hz mode at 3 %, 2 % of its size + the forced response
  // at 4 blades x 2500 rpm = 166.67 Hz, three times the 13 Hz mode's size and growing slightly
  // (damping -0.05 %, as a fit of a periodic response can come out), 1 ms samples over 1 s.
  // Without the harmonics the 166.67 Hz pole is the least damped kept mode (it would be read as
  // flutter) and the 30 Hz mode falls below 1 % of it; with them it is flagged periodic, left
  // out, and no longer sets the 1 % scale: the 13 Hz mode is the least damped kept one.
  const double dt = 0.001, f_bp = 4.0 * 2500.0 / 60.0;
  const int n = 1001;
  Eigen::MatrixXd y(n, 1);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    y(k, 0) = mode(t, 13.0, 0.02, 1.0, 0.3) + mode(t, 30.0, 0.03, 0.02, 1.1) + mode(t, f_bp, -0.0005, 3.0, 0.7);
  }
  auto least_damped_kept = [](const swirl::coupling::SpeedModes& s) {
    int pick = -1;
    for (std::size_t i = 0; i < s.pencil.modes.size(); ++i)
      if (s.mode_kept[i] && (pick < 0 || s.pencil.modes[i].damping_ratio < s.pencil.modes[static_cast<std::size_t>(pick)].damping_ratio))
        pick = static_cast<int>(i);
    return pick;
  };
  auto kept_near = [](const swirl::coupling::SpeedModes& s, double f) {
    for (std::size_t i = 0; i < s.pencil.modes.size(); ++i)
      if (std::fabs(s.pencil.modes[i].frequency_hz - f) < 0.01 * f) return bool(s.mode_kept[i]);
    return false;
  };
  const swirl::coupling::SpeedModes a = swirl::coupling::analyse_speed(y, dt, {0.5, 400.0});
  const swirl::coupling::SpeedModes b = swirl::coupling::analyse_speed(y, dt, {0.5, 400.0}, {f_bp});
  const int pa = least_damped_kept(a), pb = least_damped_kept(b);
  REQUIRE(pa >= 0);
  REQUIRE(pb >= 0);
  const auto& ma = a.pencil.modes[static_cast<std::size_t>(pa)];
  const auto& mb = b.pencil.modes[static_cast<std::size_t>(pb)];
  std::printf("blade-passage harmonic %.4f Hz: without the harmonics the least damped kept mode is %.4f Hz at %.5f "
              "(ref: the harmonic, -0.0005), the 30 Hz mode kept %d (ref 0); with them %.4f Hz at %.5f (ref 13 Hz, "
              "0.02), the 30 Hz mode kept %d (ref 1)\n",
              f_bp, ma.frequency_hz, ma.damping_ratio, int(kept_near(a, 30.0)), mb.frequency_hz, mb.damping_ratio,
              int(kept_near(b, 30.0)));
  CHECK(std::fabs(ma.frequency_hz - f_bp) < 1e-6 * f_bp);
  CHECK(!kept_near(a, 30.0));
  CHECK(std::fabs(mb.frequency_hz - 13.0) < 1e-6);
  CHECK(std::fabs(mb.damping_ratio - 0.02) < 1e-6);
  CHECK(kept_near(b, 30.0));
  bool flagged = false;
  for (std::size_t i = 0; i < b.pencil.modes.size(); ++i)
    flagged = flagged || (b.mode_periodic[i] && std::fabs(b.pencil.modes[i].frequency_hz - f_bp) < 1e-6 * f_bp);
  CHECK(flagged);
}

TEST_CASE("hub channels read on the poles of a fit give each mode's whirl sense", "[unit]") {
  // Two modes in the monitored channels (heave, pitch). The hub's attitude is not in the fit: its
  // pitch and yaw are read on the fit's poles. Mode A (4 Hz): the nose (y ~ yaw, z ~ pitch)
  // runs a circle from +y toward +z, about +x; mode B (9 Hz): an ellipse the other way,
  // yaw 0.3 cos(w t), pitch -0.1 sin(w t). With the rotor spinning about +x, A whirls forward and
  // B backward; the circularity is 2 A_y A_z sin(phi_y - phi_z) / (A_y^2 + A_z^2).
  const double dt = 0.005;
  const int n = 400;
  Eigen::MatrixXd y(n, 2), hub(n, 2);
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    y(k, 0) = mode(t, 4.0, 0.03, 0.05, 0.0) + mode(t, 9.0, 0.02, 0.01, 1.0);
    y(k, 1) = mode(t, 4.0, 0.03, 0.002, 0.5) + mode(t, 9.0, 0.02, 0.01, -1.0);
    hub(k, 0) = mode(t, 4.0, 0.03, 0.2, -kPi / 2) + mode(t, 9.0, 0.02, 0.1, kPi / 2);  // pitch: sin, -sin
    hub(k, 1) = mode(t, 4.0, 0.03, 0.2, 0.0) + mode(t, 9.0, 0.02, 0.3, 0.0);           // yaw: cos, cos
  }
  const PencilResult r = matrix_pencil(y, dt);
  REQUIRE(r.modes.size() == 2);
  REQUIRE(r.poles_z.size() == 4);
  const Eigen::MatrixXcd R = swirl::stability::residues_on_poles(hub, r.poles_z);
  REQUIRE(R.rows() == 4);
  double c[2];
  for (int m = 0; m < 2; ++m) {
    const std::complex<double> zm = std::exp(r.modes[m].s * dt);
    Eigen::Index best = 0;
    for (Eigen::Index k = 1; k < 4; ++k)
      if (std::abs(r.poles_z[k] - zm) < std::abs(r.poles_z[best] - zm)) best = k;
    const double ap = 2 * std::abs(R(best, 0)), ay = 2 * std::abs(R(best, 1));
    c[m] = swirl::stability::whirl_circularity(R(best, 0), R(best, 1), +1.0);
    std::printf("mode %.4f Hz: hub pitch amplitude %.8f phase %+.8f, yaw %.8f phase %+.8f, circularity %+.8f\n",
                r.modes[m].frequency_hz, ap, std::arg(R(best, 0)), ay, std::arg(R(best, 1)), c[m]);
  }
  // exact signals: the residues and the circularity to the fit's accuracy
  const double cB = -2 * 0.3 * 0.1 / (0.09 + 0.01);  // sin(0 - pi/2) = -1
  std::printf("circularity: A %+.10f (exact +1), B %+.10f (exact %+.10f)\n", c[0], c[1], cB);
  CHECK(c[0] == Approx(1.0).epsilon(1e-8));
  CHECK(c[1] == Approx(cB).epsilon(1e-8));
  CHECK(std::string(swirl::coupling::whirl_name(c[0])) == "forward");
  CHECK(std::string(swirl::coupling::whirl_name(c[1])) == "backward");
  // a rotor turning the other way (about -x): the same orbits are the opposite whirls
  CHECK(swirl::stability::whirl_circularity(R(0, 0), R(0, 1), -1.0) ==
        Approx(-swirl::stability::whirl_circularity(R(0, 0), R(0, 1), +1.0)).epsilon(1e-12));
  // a straight-line orbit (pitch and yaw in phase) is planar; no motion gives 0
  CHECK(swirl::stability::whirl_circularity({1.0, 0.0}, {0.5, 0.0}, 1.0) == 0.0);
  CHECK(std::string(swirl::coupling::whirl_name(0.05)) == "planar");
  CHECK(swirl::stability::whirl_circularity({0.0, 0.0}, {0.0, 0.0}, 1.0) == 0.0);
  CHECK_THROWS_AS(swirl::stability::residues_on_poles(hub.topRows(3), r.poles_z), swirl::InputError);
}
