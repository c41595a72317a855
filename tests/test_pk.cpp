// Frequency-domain flutter: Theodorsen's function, strip theory and the p-k method.
//
// The Goland wing is modelled here independently of the multibody library: a Rayleigh-Ritz
// basis of uncoupled cantilever bending and torsion modes, coupled through the CG offset.
#include "swirl/coupling/pk.hpp"
#include "swirl/coupling/strip_theory.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <tuple>
#include <vector>

using namespace swirl::flutter;

namespace {
constexpr double kPi = std::numbers::pi;

// Cantilever Euler-Bernoulli mode n (1-based) at xi = y/L, and its second derivative in xi.
struct Bending {
  double beta, sigma;
  explicit Bending(int n) {
    const double roots[] = {1.87510407, 4.69409113, 7.85475744, 10.99554073, 14.13716839};
    beta = roots[n - 1];
    sigma = (std::cosh(beta) + std::cos(beta)) / (std::sinh(beta) + std::sin(beta));
  }
  double phi(double x) const {
    const double b = beta * x;
    return std::cosh(b) - std::cos(b) - sigma * (std::sinh(b) - std::sin(b));
  }
  double phi2(double x) const {
    const double b = beta * x;
    return beta * beta * (std::cosh(b) + std::cos(b) - sigma * (std::sinh(b) + std::sin(b)));
  }
};

struct Goland {
  double L = 6.096, c = 1.8288, m = 35.71, Iea = 8.64, EI = 9.77e6, GJ = 0.99e6;
  double x_theta = (0.43 - 0.33) * 1.8288;  // CG aft of the elastic axis, m
  int nb = 4, nt = 4;
  Eigen::MatrixXd M, K;
  StripModes strips;

  Goland() {
    const int n = nb + nt, pts = 4000;
    M = Eigen::MatrixXd::Zero(n, n);
    K = Eigen::MatrixXd::Zero(n, n);
    std::vector<Bending> bend;
    for (int i = 1; i <= nb; ++i) bend.emplace_back(i);
    auto shapes = [&](double xi, Eigen::VectorXd& w, Eigen::VectorXd& th, Eigen::VectorXd& w2,
                      Eigen::VectorXd& th1) {
      w = th = w2 = th1 = Eigen::VectorXd::Zero(n);
      for (int i = 0; i < nb; ++i) {
        w(i) = bend[i].phi(xi);
        w2(i) = bend[i].phi2(xi) / (L * L);
      }
      for (int j = 0; j < nt; ++j) {
        const double k = (2 * j + 1) * kPi / 2;
        th(nb + j) = std::sin(k * xi);
        th1(nb + j) = k / L * std::cos(k * xi);
      }
    };
    // midpoint rule over the span
    Eigen::VectorXd w, th, w2, th1;
    const double dy = L / pts;
    for (int p = 0; p < pts; ++p) {
      shapes((p + 0.5) / pts, w, th, w2, th1);
      M += dy * (m * w * w.transpose() - m * x_theta * (w * th.transpose() + th * w.transpose()) +
                 Iea * th * th.transpose());
      K += dy * (EI * w2 * w2.transpose() + GJ * th1 * th1.transpose());
    }
    const int ns = 40;
    strips.heave.resize(ns, n);
    strips.pitch.resize(ns, n);
    for (int s = 0; s < ns; ++s) {
      Strip st;
      st.y = (s + 0.5) * L / ns;
      st.width = L / ns;
      st.b = c / 2;
      st.a = (0.33 - 0.5) / 0.5;  // elastic axis at 33 % chord
      strips.strips.push_back(st);
      shapes(st.y / L, w, th, w2, th1);
      strips.heave.row(s) = w.transpose();
      strips.pitch.row(s) = th.transpose();
    }
  }
};

// Durand-Kerner roots of a monic polynomial sum c_k p^k (c[deg] = 1): an independent path.
std::vector<std::complex<double>> poly_roots(const std::vector<double>& c) {
  const int deg = static_cast<int>(c.size()) - 1;
  std::vector<std::complex<double>> z(deg);
  for (int i = 0; i < deg; ++i) z[i] = std::pow(std::complex<double>(0.4, 0.9), i) * 30.0;
  auto eval = [&](std::complex<double> x) {
    std::complex<double> v = 0;
    for (int k = deg; k >= 0; --k) v = v * x + c[k];
    return v;
  };
  for (int it = 0; it < 2000; ++it) {
    for (int i = 0; i < deg; ++i) {
      std::complex<double> d = 1;
      for (int j = 0; j < deg; ++j)
        if (j != i) d *= z[i] - z[j];
      z[i] -= eval(z[i]) / d;
    }
  }
  return z;
}
}  // namespace

TEST_CASE("Theodorsen's function against tabulated F and G", "[unit]") {
  const double k[] = {0.1, 0.3, 0.5};
  const double F[] = {0.8319, 0.6650, 0.5979}, G[] = {-0.1723, -0.1793, -0.1507};
  for (int i = 0; i < 3; ++i) {
    const auto C = theodorsen(k[i]);
    std::printf("C(%.1f) = %.4f %+.4f i (reference %.4f %+.4f i)\n", k[i], C.real(), C.imag(), F[i], G[i]);
    CHECK(C.real() == Approx(F[i]).margin(1e-4));
    CHECK(C.imag() == Approx(G[i]).margin(1e-4));
  }
  CHECK(theodorsen(0.0) == std::complex<double>(1.0, 0.0));
  CHECK(std::abs(theodorsen(1e-6) - 1.0) < 1e-4);
}

TEST_CASE("strip theory: steady limit equals 2 pi alpha lift and the quarter-chord moment", "[unit]") {
  StripModes s;
  s.strips.push_back({0.5, 1.0, 0.5, -0.2});
  s.heave = Eigen::MatrixXd::Zero(1, 2);
  s.pitch = Eigen::MatrixXd::Zero(1, 2);
  s.heave(0, 0) = 1.0;  // mode 0: unit heave
  s.pitch(0, 1) = 1.0;  // mode 1: unit pitch
  const double rho = 1.2, U = 50.0, q = 0.5 * rho * U * U;
  const Eigen::MatrixXcd Q = strip_forces(s, rho, U, 1e-9);
  // lift of unit pitch: q 2 pi c; moment about the axis: lift times (a + 1/2) b
  CHECK(Q(0, 1).real() == Approx(q * 2 * kPi * 1.0).epsilon(1e-9));
  CHECK(Q(1, 1).real() == Approx(q * 2 * kPi * 1.0 * 0.5 * (-0.2 + 0.5)).epsilon(1e-9));
  const Eigen::MatrixXd A0 = strip_steady_stiffness(s);
  CHECK(A0(0, 1) * q == Approx(Q(0, 1).real()).epsilon(1e-9));
  // a steady heave rate w' = 1 m/s up lowers the angle of attack by 1/U: lift -q 2 pi c / U
  const double w = 1e-4;
  const Eigen::MatrixXcd Qw = strip_forces(s, rho, U, w);
  CHECK(Qw(0, 0).imag() / w == Approx(-q * 2 * kPi / U).epsilon(1e-5));  // C(k = 1e-6) differs from 1 by 2e-6
}

TEST_CASE("Goland wing Ritz model: in-vacuo frequencies (independent of the beam model)", "[unit]") {
  const Goland g;
  const PkSolver pk(g.M, Eigen::MatrixXd::Zero(8, 8), g.K, [](double, double) { return Eigen::MatrixXcd::Zero(8, 8); });
  const auto roots = pk.structural_roots();
  const double ref[] = {48.16, 95.84, 244.0};
  for (int i = 0; i < 3; ++i) {
    std::printf("Goland in vacuo mode %d: %.2f rad/s (reference %.2f)\n", i + 1, roots[i].p.imag(), ref[i]);
    CHECK(roots[i].p.imag() == Approx(ref[i]).epsilon(0.01));
  }
}

TEST_CASE("F1: Goland wing flutter and divergence by strip theory and p-k, rho = 1.225", "[validation]") {
  const Goland g;
  const double rho = 1.225;
  const StripModes& sm = g.strips;
  const PkSolver pk(g.M, Eigen::MatrixXd::Zero(8, 8), g.K,
                    [&](double U, double w) { return strip_forces(sm, rho, U, w); });
  std::vector<double> speeds;
  for (double U = 10; U <= 200; U += 10) speeds.push_back(U);
  const PkResult r = pk.sweep(speeds);
  for (const auto& s : r.speeds)
    for (const auto& m : s.modes) REQUIRE(m.converged);
  REQUIRE(r.flutter.has_value());
  const double Uf = r.flutter->speed_mps, wf = 2 * kPi * r.flutter->frequency_hz;
  const auto Ud = divergence_speed(g.K, strip_steady_stiffness(sm), rho);
  REQUIRE(Ud.has_value());
  std::printf("F1 Goland: flutter %.2f m/s (reference 137.2-138.1, tolerance 2 %%), %.2f rad/s "
              "(reference 70.0-70.7), mode %d; divergence %.1f m/s (reference 253)\n",
              Uf, wf, r.flutter->mode + 1, *Ud);
  CHECK(Uf > 137.2 * 0.98);
  CHECK(Uf < 138.1 * 1.02);
  CHECK(wf > 70.0 * 0.98);
  CHECK(wf < 70.7 * 1.02);
  CHECK(*Ud == Approx(253.0).epsilon(0.02));
}

TEST_CASE("p-k roots with frozen derivatives equal the characteristic polynomial's roots", "[unit]") {
  // Pylon pitch and yaw with a spinning rotor: I th'' + Ix W psi' + K th = f_th,
  // I psi'' - Ix W th' + K psi = f_psi; frozen aerodynamic stiffness and damping derivatives.
  const double I = 4.99, Ix = 2.35, W = 2500 * 2 * kPi / 60, Kp = 188000, Ky = 150000;
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(2, 2) * I, C(2, 2), K(2, 2);
  C << 2.0, Ix * W, -Ix * W, 3.0;
  K << Kp, 0, 0, Ky;
  const double rho = 1.225, S = kPi * 0.81, R = 0.9;
  Eigen::MatrixXd Dk(2, 2), Dc(2, 2);  // per q S R, and per q S R (R / U)
  Dk << 0.05, -0.6, 0.6, 0.05;
  Dc << -0.9, 0.1, -0.1, -0.9;
  const double U = 133.0, q = 0.5 * rho * U * U;
  const PkSolver pk(M, C, K, [&](double u, double w) {
    const double qq = 0.5 * rho * u * u;
    Eigen::MatrixXcd Q = (qq * S * R * Dk).cast<std::complex<double>>();
    Q += std::complex<double>(0.0, w) * (qq * S * R * R / u * Dc).cast<std::complex<double>>();
    return Q;
  });
  const auto r = pk.sweep({50.0, 100.0, U});
  const Eigen::MatrixXd Ke = K - q * S * R * Dk, Ce = C - q * S * R * R / U * Dc;
  // det(p^2 M + p Ce + Ke) for 2 x 2, as a monic quartic
  const double m = I;
  std::vector<double> c(5);
  c[4] = m * m;
  c[3] = m * Ce(1, 1) + m * Ce(0, 0);
  c[2] = m * Ke(1, 1) + Ce(0, 0) * Ce(1, 1) + m * Ke(0, 0) - Ce(0, 1) * Ce(1, 0);
  c[1] = Ce(0, 0) * Ke(1, 1) + Ke(0, 0) * Ce(1, 1) - Ce(0, 1) * Ke(1, 0) - Ke(0, 1) * Ce(1, 0);
  c[0] = Ke(0, 0) * Ke(1, 1) - Ke(0, 1) * Ke(1, 0);
  for (auto& x : c) x /= m * m;
  const auto z = poly_roots(c);
  for (const auto& mode : r.speeds.back().modes) {
    double best = 1e300;
    for (const auto& zz : z) best = std::min(best, std::abs(zz - mode.p) / std::abs(zz));
    std::printf("frozen-derivative p-k root %.10f %+.10f i: nearest polynomial root differs by %.2e (limit 1e-8)\n",
                mode.p.real(), mode.p.imag(), best);
    CHECK(best < 1e-8);
    CHECK(mode.converged);
  }
  CHECK(r.speeds.back().modes.size() == 2);
}

#include "swirl/coupling/propeller_derivatives.hpp"

namespace {
// The reconstructed seed propeller (VALIDATION.md): 4 blades, R 0.9 m, root 0.2 R, chord
// 0.12 m, the twist table added to a collective at 0.75 R.
PropellerGeometry seed_propeller(double collective_deg, int sign) {
  PropellerGeometry g;
  g.blades = 4;
  g.radius = 0.9;
  g.hub_radius = 0.18;
  g.r_over_R = {0.2, 0.3, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0};
  const double twist[] = {33.52, 25.04, 17.71, 11.50, 6.28, 0.0, -4.87, -7.53};
  for (int i = 0; i < 8; ++i) {
    g.chord.push_back(0.12);
    g.pitch_rad.push_back((collective_deg + twist[i]) * kPi / 180);
  }
  g.rotation_sign = sign;
  return g;
}
}  // namespace

TEST_CASE("propeller derivatives: the linearisation matches direct quadrature of the element loads", "[unit]") {
  const double rho = 1.225, U = 133.0, W = 2500 * 2 * kPi / 60;
  for (int sign : {1, -1}) {
    const PropellerGeometry g = seed_propeller(38.2, sign);
    const PropellerDerivatives d = propeller_derivatives(g, rho, U, W);
    double worst = 0;
    for (int j = 0; j < 8; ++j) {
      Eigen::Vector4d x = Eigen::Vector4d::Zero(), xd = Eigen::Vector4d::Zero();
      const double eps = j < 4 ? 1e-6 : 1e-4;
      (j < 4 ? x : xd)(j % 4) = eps;
      const Eigen::Vector4d fp = propeller_hub_loads(g, rho, U, W, x, xd);
      (j < 4 ? x : xd)(j % 4) = -eps;
      const Eigen::Vector4d fm = propeller_hub_loads(g, rho, U, W, x, xd);
      const Eigen::Vector4d fd = (fp - fm) / (2 * eps);
      const Eigen::Vector4d lin = j < 4 ? Eigen::Vector4d(d.K.col(j)) : Eigen::Vector4d(d.C.col(j - 4));
      const double scale = std::max(1.0, lin.cwiseAbs().maxCoeff());
      worst = std::max(worst, (fd - lin).cwiseAbs().maxCoeff() / scale);
    }
    std::printf("propeller (sense %+d): T0 = %.1f N, Q0 = %.1f N m; dF_z/dtheta_y = %.1f N/rad, "
                "dM_y/dtheta_z = %.1f N m/rad, dM_y/dtheta_y' = %.2f N m s/rad; largest relative "
                "difference to quadrature %.1e (limit 1e-5)\n",
                sign, d.thrust, d.torque, d.K(1, 2), d.K(2, 3), d.C(2, 2), worst);
    CHECK(worst < 1e-5);
    // isotropy of a rotor with 3 or more blades
    CHECK(d.K(1, 2) == Approx(-d.K(0, 3)).epsilon(1e-12));
    CHECK(d.K(3, 2) == Approx(-d.K(2, 3)).epsilon(1e-12));
    CHECK(d.C(2, 2) < 0);  // pitch-rate damping
  }
  const auto a = propeller_derivatives(seed_propeller(38.2, 1), rho, U, W);
  const auto b = propeller_derivatives(seed_propeller(38.2, -1), rho, U, W);
  CHECK(a.K(2, 3) == Approx(-b.K(2, 3)).epsilon(1e-12));  // cross-coupling flips with the sense
  CHECK(a.K(1, 2) == Approx(b.K(1, 2)).epsilon(1e-12));
}

#include "seed_propeller.hpp"
#include "swirl/aero/polar.hpp"

#include <sstream>

TEST_CASE("quasi-steady BEM derivatives: Houbolt & Reed's as the chord vanishes, solve_bem's thrust and torque",
          "[unit]") {
  using namespace swirl::aero;
  const double rho = 1.225, U = 133.0, W = 2500 * 2 * kPi / 60, col = 38.2 * kPi / 180;
  // a flat-plate polar, cl = 2 pi alpha, no drag, over +-30 deg (the angles here stay inside)
  std::istringstream lin("alpha_deg,cl,cd,cm\n-180,0,0,0\n-30," + std::to_string(-2 * kPi * kPi / 6) + ",0,0\n30," +
                         std::to_string(2 * kPi * kPi / 6) + ",0,0\n180,0,0,0\n");
  const auto flat = std::make_shared<const Polar>(Polar::parse_csv(lin, "flat.csv"));
  // (a) the induced velocity of local momentum scales with the solidity: with the chord 1e-4 and
  // 1e-5 of the seed's, no losses and the flat-plate polar, the BEM derivatives are the strip
  // formulas' to within 1e-4 of the largest entry, and the difference falls with the chord (by at
  // least 8 of the 10 times)
  for (int sign : {1, -1}) {
    double prev = 0.0;
    for (double shrink : {1e-4, 1e-5}) {
      RotorSpec s = seed_propeller_spec(sign > 0 ? RotationSense::clockwise : RotationSense::counterclockwise, 64);
      for (double& c : s.chord_m) c *= shrink;
      const Rotor rotor(s, flat);
      const PropellerDerivatives b = propeller_derivatives_bem(rotor, col, rho, U, W, BemOptions{false, false, true});
      PropellerGeometry g = seed_propeller(38.2, sign);
      for (double& c : g.chord) c *= shrink;
      const PropellerDerivatives q = propeller_derivatives(g, rho, U, W, 64);
      const double kmax = q.K.cwiseAbs().maxCoeff(), cmax = q.C.cwiseAbs().maxCoeff();
      const double dk = (b.K - q.K).cwiseAbs().maxCoeff() / kmax, dc = (b.C - q.C).cwiseAbs().maxCoeff() / cmax;
      std::printf("chord x %.0e, sense %+d: dM_y/dtheta_z BEM %.6e, strip %.6e N m/rad; largest difference %.1e of the "
                  "largest stiffness, %.1e of the largest damping (limit 1e-4); thrust %.6e vs %.6e N\n",
                  shrink, sign, b.K(2, 3), q.K(2, 3), dk, dc, b.thrust, q.thrust);
      CHECK(dk < 1e-4);
      CHECK(dc < 1e-4);
      CHECK(b.thrust == Approx(q.thrust).epsilon(1e-4));
      if (prev > 0) CHECK(std::max(dk, dc) < prev / 8);
      prev = std::max(dk, dc);
    }
  }
  // (b) the full seed propeller with the NACA 0012 polar, losses and swirl: at zero hub motion the
  // thrust and torque are solve_bem's; the four-blade rotor is isotropic
  const auto naca = std::make_shared<const Polar>(Polar::read_csv(shipped_naca0012_polar_path()));
  const Rotor rotor(seed_propeller_spec(RotationSense::counterclockwise, 24), naca);
  const PropellerDerivatives b = propeller_derivatives_bem(rotor, col, rho, U, W);
  const BemResult ref = solve_bem(rotor, U, W, rho, col);
  std::printf("seed propeller, 38.2 deg, 133 m/s: thrust %.6f N (solve_bem %.6f), torque %.6f N m (%.6f); "
              "dF_z/dtheta_y %.2f N/rad, dM_y/dtheta_z %.2f N m/rad, dM_y/dtheta_y' %.3f N m s/rad\n",
              b.thrust, ref.thrust, b.torque, ref.torque, b.K(1, 2), b.K(2, 3), b.C(2, 2));
  CHECK(b.thrust == Approx(ref.thrust).epsilon(1e-10));
  CHECK(b.torque == Approx(ref.torque).epsilon(1e-10));
  CHECK(b.K(1, 2) == Approx(-b.K(0, 3)).epsilon(1e-8));
  CHECK(b.K(3, 2) == Approx(-b.K(2, 3)).epsilon(1e-8));
  CHECK(b.C(2, 2) == Approx(b.C(3, 3)).epsilon(1e-8));
  CHECK(b.C(2, 2) < 0);
}

namespace {
// A typical section in heave h (down) and pitch alpha (nose up) about an axis at b a behind
// mid-chord, with quasi-steady aerodynamics: lift L = 2 pi rho U b (U alpha + h' + b (1/2 - a)
// alpha'), moment b (1/2 + a) L - pi rho b^3 (1/2 - a) U alpha'. Frequency-independent, so the p-k
// roots are exactly the roots of the characteristic quartic. Heave and pitch frequencies 40 and
// 50 rad/s, mass ratio 10, x_alpha 0.2, r_alpha^2 0.25, a = -0.2, b = 1 m, rho = 1.225.
struct Section {
  double b = 1.0, a = -0.2, xa = 0.2, ra2 = 0.25, rho = 1.225, wa = 50.0, wh = 40.0;
  double m = 10.0 * kPi * 1.225 * 1.0;
  Eigen::MatrixXd M{2, 2}, K{2, 2};
  Section() {
    M << m, m * xa * b, m * xa * b, m * ra2 * b * b;
    K << m * wh * wh, 0, 0, m * ra2 * b * b * wa * wa;
  }
  void aero(double U, Eigen::MatrixXd& Ka, Eigen::MatrixXd& Ca) const {
    const double q = 2 * kPi * rho * U * b;
    Ka.resize(2, 2);
    Ca.resize(2, 2);
    Ka << 0, -q * U, 0, q * U * b * (0.5 + a);
    Ca << -q, -q * b * (0.5 - a), q * b * (0.5 + a),
        q * b * b * (0.5 + a) * (0.5 - a) - kPi * rho * b * b * b * (0.5 - a) * U;
  }
  Eigen::MatrixXcd Q(double U, double w) const {
    Eigen::MatrixXd Ka, Ca;
    aero(U, Ka, Ca);
    return Ka.cast<std::complex<double>>() + std::complex<double>(0.0, w) * Ca.cast<std::complex<double>>();
  }
  // the quartic det(p^2 M - p Ca + K - Ka), monic
  std::vector<std::complex<double>> roots(double U) const {
    Eigen::MatrixXd Ka, Ca;
    aero(U, Ka, Ca);
    const Eigen::MatrixXd C = -Ca, Kq = K - Ka;
    std::vector<double> c(5);
    c[4] = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    c[3] = M(0, 0) * C(1, 1) + C(0, 0) * M(1, 1) - M(0, 1) * C(1, 0) - C(0, 1) * M(1, 0);
    c[2] = M(0, 0) * Kq(1, 1) + C(0, 0) * C(1, 1) + Kq(0, 0) * M(1, 1) - M(0, 1) * Kq(1, 0) - C(0, 1) * C(1, 0) -
           Kq(0, 1) * M(1, 0);
    c[1] = C(0, 0) * Kq(1, 1) + Kq(0, 0) * C(1, 1) - C(0, 1) * Kq(1, 0) - Kq(0, 1) * C(1, 0);
    c[0] = Kq(0, 0) * Kq(1, 1) - Kq(0, 1) * Kq(1, 0);
    const double lead = c[4];
    for (auto& x : c) x /= lead;
    return poly_roots(c);
  }
};
}  // namespace

TEST_CASE("p-k: a long first speed step loses no root (continuation from U = 0)", "[unit]") {
  // Every mode is carried from its structural root at U = 0 to the first speed and from speed to
  // speed in steps of at most 5 m/s. Jumping from the wind-off shapes straight to 60 m/s, past
  // this section's flutter (40.8 m/s), both modes land on the unstable root (the shapes there are
  // alike), so a sweep that starts at 60 m/s saw one mode twice and lost the other.
  const Section s;
  const PkSolver pk(s.M, Eigen::MatrixXd::Zero(2, 2), s.K, [&](double U, double w) { return s.Q(U, w); });
  const PkResult r = pk.sweep({60.0});
  // the quartic's upper-half-plane roots at 60 m/s, each matched by one tracked mode
  const auto z = s.roots(60.0);
  const auto& modes = r.speeds.back().modes;
  REQUIRE(modes.size() == 2);
  std::vector<std::complex<double>> upper;
  for (const auto& x : z)
    if (x.imag() > 0) upper.push_back(x);
  REQUIRE(upper.size() == 2);
  double worst = 0.0;
  for (const auto& u : upper) {
    double best = 1e300;
    for (const auto& m : modes) best = std::min(best, std::abs(m.p - u) / std::abs(u));
    worst = std::max(worst, best);
  }
  std::printf("typical section at 60 m/s: p-k roots %.6f%+.6fi and %.6f%+.6fi; the quartic's %.6f%+.6fi and "
              "%.6f%+.6fi; largest relative difference %.2e (limit 1e-8)\n",
              modes[0].p.real(), modes[0].p.imag(), modes[1].p.real(), modes[1].p.imag(), upper[0].real(),
              upper[0].imag(), upper[1].real(), upper[1].imag(), worst);
  CHECK(worst < 1e-8);
  CHECK(std::abs(modes[0].p - modes[1].p) > 1.0);
  CHECK(r.speeds.back().shared_roots == 0);
  // flutter: the speed where the quartic's largest real part crosses zero, by bisection
  auto growth = [&](double U) {
    double g = -1e300;
    for (const auto& x : s.roots(U)) g = std::max(g, x.real());
    return g;
  };
  double lo = 30.0, hi = 60.0;
  REQUIRE(growth(lo) < 0);
  REQUIRE(growth(hi) > 0);
  for (int it = 0; it < 60; ++it) (growth(0.5 * (lo + hi)) > 0 ? hi : lo) = 0.5 * (lo + hi);
  const PkResult rf = pk.sweep({30.0, 60.0});
  REQUIRE(rf.flutter.has_value());
  // (p-k counts a damping ratio above -1e-7 as neutral, which moves its crossing by about 1e-6
  // relative here)
  std::printf("typical section flutter: p-k over {30, 60} m/s %.8f m/s, the quartic's %.8f m/s (limit 1e-5 "
              "relative)\n", rf.flutter->speed_mps, 0.5 * (lo + hi));
  CHECK(rf.flutter->speed_mps == Approx(0.5 * (lo + hi)).epsilon(1e-5));
}

TEST_CASE("p-k: the tracked roots at a speed do not depend on where the sweep starts", "[unit]") {
  // Goland wing, strip theory, rho = 1.225. Every mode is carried from its structural root at
  // U = 0; a sweep that starts at 130 m/s must find at 130 and 140 m/s the same set of roots as one
  // that starts at 10 m/s (each root distinct: two modes on one root would hide a mode), and the
  // same flutter crossing (F1: 137.2-138.1 m/s).
  const Goland g;
  const double rho = 1.225;
  const StripModes& sm = g.strips;
  auto Q = [&](double U, double w) { return strip_forces(sm, rho, U, w); };
  auto check = [&](const PkOptions& o, const char* what) {
    const PkSolver pk(g.M, Eigen::MatrixXd::Zero(8, 8), g.K, Q, o);
    std::vector<double> fine;
    for (double U = 10; U <= 140; U += 10) fine.push_back(U);
    const PkResult a = pk.sweep(fine), b = pk.sweep({130.0, 140.0});
    double worst = 0.0;
    int unmatched = 0;
    for (std::size_t k = 0; k < 2; ++k) {
      const auto& ra = a.speeds[a.speeds.size() - 2 + k].modes;
      const auto& rb = b.speeds[k].modes;
      REQUIRE(ra.size() == rb.size());
      // each root of the fine sweep has a root of the short one, each used once
      std::vector<char> used(rb.size(), 0);
      for (const auto& x : ra) {
        double best = 1e300;
        std::size_t at = 0;
        for (std::size_t j = 0; j < rb.size(); ++j)
          if (!used[j] && std::abs(rb[j].p - x.p) / std::abs(x.p) < best) {
            best = std::abs(rb[j].p - x.p) / std::abs(x.p);
            at = j;
          }
        used[at] = 1;
        worst = std::max(worst, best);
        unmatched += best > 1e-6;
      }
    }
    std::printf("p-k %s: the sweep from 130 m/s against the one from 10 m/s: %d of 16 roots unmatched, "
                "largest relative difference %.2e (limit 1e-6); flutter %.3f against %.3f m/s\n",
                what, unmatched, worst, b.flutter ? b.flutter->speed_mps : 0.0,
                a.flutter ? a.flutter->speed_mps : 0.0);
    return std::tuple{unmatched, worst, a.flutter, b.flutter};
  };
  const auto [unmatched, worst, fa, fb] = check(PkOptions{}, "continuation");
  CHECK(unmatched == 0);
  CHECK(worst < 1e-6);
  REQUIRE(fa.has_value());
  REQUIRE(fb.has_value());
  CHECK(fb->speed_mps == Approx(fa->speed_mps).epsilon(1e-8));
  CHECK(fb->speed_mps > 137.2 * 0.98);
  CHECK(fb->speed_mps < 138.1 * 1.02);
}
