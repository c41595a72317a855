// Surface panels (panels.hpp): the triangle closed forms against quadrature, the closed-surface
// identity, the doublet-panel / vortex-ring equivalence, and VALIDATION A3 (thick NACA 0012
// rectangular wing: lift slope and midspan pressure distribution against XFOIL's inviscid
// solution of the same section, tests/data/naca0012_cp_inviscid.csv).
#include "swirl/aero/induced.hpp"
#include "swirl/aero/kernels.hpp"
#include "swirl/aero/panels.hpp"
#include "swirl/aero/uvlm.hpp"
#include "swirl/aero/wing.hpp"

#include "naca_wing.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

using namespace swirl::aero;
constexpr double pi = std::numbers::pi;

namespace {

// Gauss-Legendre nodes and weights on [0, 1].
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.resize(n);
  w.resize(n);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(pi * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::fabs(dz) < 1e-16) break;
    }
    x[i] = 0.5 * (1.0 - z);
    w[i] = 1.0 / ((1.0 - z * z) * dp * dp);
  }
}

// Quadrature over triangle (a, b, c) in collapsed coordinates: q = a + u (b - a) + u v (c - b).
TriangleInfluence quadrature(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, int n) {
  std::vector<double> x, w;
  gauss_legendre(n, x, w);
  const Vec3 nn = (b - a).cross(c - a);
  const Vec3 nrm = nn.normalized();
  const double jac0 = nn.norm();
  TriangleInfluence t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double u = x[i], v = x[j], wt = w[i] * w[j] * u * jac0;
      const Vec3 q = a + u * (b - a) + u * v * (c - b);
      const Vec3 r = p - q;
      const double rr = r.norm();
      t.solid_angle += wt * nrm.dot(r) / (rr * rr * rr);
      t.source_potential += -wt / (4.0 * pi * rr);
      t.source_velocity += wt * r / (4.0 * pi * rr * rr * rr);
    }
  return t;
}


struct Steady {
  double cl = 0.0, cd = 0.0;
  PanelSolution s;
};

Steady steady(const SurfaceGrid& g, double alpha, double far = 5.0) {
  PanelOptions o;
  o.freestream_G = Vec3(std::cos(alpha), 0.0, std::sin(alpha));
  o.far_field_ratio = far;
  const PanelModel m(g, o);
  Steady r;
  r.s = m.solve_steady();
  const double q = 0.5 * o.density;
  r.cl = r.s.force.dot(Vec3(-std::sin(alpha), 0.0, std::cos(alpha))) / (q * m.reference_area());
  r.cd = r.s.force.dot(o.freestream_G) / (q * m.reference_area());
  return r;
}

}  // namespace

TEST_CASE("panel triangle closed forms equal Gauss quadrature", "[unit]") {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized())).toRotationMatrix();
  const Vec3 a = R * Vec3(0, 0, 0), b = R * Vec3(1, 0, 0), c = R * Vec3(0.3, 0.8, 0);
  struct Pt {
    Vec3 p;
    const char* what;
  };
  const Pt pts[] = {{R * Vec3(0.4, 0.3, 0.35), "above, foot inside"},
                    {R * Vec3(0.4, 0.3, -0.5), "below, foot inside"},
                    {R * Vec3(1.6, 0.9, 0.2), "beside"},
                    {R * Vec3(1.5, 0.5, 0.0), "in the plane, outside"},
                    {R * Vec3(6.0, -3.0, 4.0), "far"}};
  for (const auto& pt : pts) {
    const TriangleInfluence e = triangle_influence(pt.p, a, b, c);
    const TriangleInfluence q = quadrature(pt.p, a, b, c, 60);
    std::printf("triangle, %-22s: Omega %.12f (quadrature %.12f), S %.12f (%.12f), |u| %.12f (%.12f)\n",
                pt.what, e.solid_angle, q.solid_angle, e.source_potential, q.source_potential,
                e.source_velocity.norm(), q.source_velocity.norm());
    CHECK(std::fabs(e.solid_angle - q.solid_angle) <= 1e-9 * std::max(1.0, std::fabs(q.solid_angle)));
    CHECK(std::fabs(e.source_potential - q.source_potential) <= 1e-10 * std::fabs(q.source_potential));
    CHECK((e.source_velocity - q.source_velocity).norm() <= 1e-9 * q.source_velocity.norm());
  }
  // the velocity is the gradient of the potential
  const Vec3 p = pts[0].p;
  const double h = 1e-5;
  Vec3 fd;
  for (int k = 0; k < 3; ++k) {
    Vec3 dp = Vec3::Zero();
    dp[k] = h;
    fd[k] = (triangle_influence(p + dp, a, b, c).source_potential -
             triangle_influence(p - dp, a, b, c).source_potential) / (2 * h);
  }
  const Vec3 u = triangle_influence(p, a, b, c).source_velocity;
  std::printf("source velocity %.10f %.10f %.10f, gradient of its potential %.10f %.10f %.10f\n", u.x(), u.y(),
              u.z(), fd.x(), fd.y(), fd.z());
  CHECK((u - fd).norm() <= 1e-8 * u.norm());
  // a degenerate triangle (a collapsed quadrilateral edge) induces nothing
  const TriangleInfluence z = triangle_influence(p, a, b, b);
  CHECK(z.solid_angle == 0.0);
  CHECK(z.source_potential == 0.0);
}

TEST_CASE("panel triangle source velocity gradient, analytic against central differences", "[unit]") {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Vec3(-1, 2, 0.5).normalized())).toRotationMatrix();
  const Vec3 a = R * Vec3(0, 0, 0), b = R * Vec3(0.8, 0.1, 0), c = R * Vec3(0.2, 0.6, 0);
  const Vec3 pts[] = {R * Vec3(0.3, 0.2, 0.15), R * Vec3(0.3, 0.2, -0.02), R * Vec3(1.2, 0.7, 0.3),
                      R * Vec3(1.1, -0.4, 0.0), R * Vec3(0.4, 0.05, 0.01), R * Vec3(3.0, -2.0, 1.5),
                      R * Vec3(0.35, 0.25, 1e-4)};  // closer than the old differences' step (1e-3 core)
  double worst = 0.0;
  for (double smoothing : {0.0, 0.05}) {
    for (const Vec3& p : pts) {
      double g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      const Vec3 u = triangle_influence(p, a, b, c, smoothing, g).source_velocity;
      // the velocity itself is unchanged by asking for the gradient
      CHECK(u == triangle_influence(p, a, b, c, smoothing).source_velocity);
      const double h = 1e-6;
      double gmax = 0.0, err = 0.0;
      for (int j = 0; j < 3; ++j) {
        Vec3 dp = Vec3::Zero();
        dp[j] = h;
        const Vec3 fd = (triangle_influence(p + dp, a, b, c, smoothing).source_velocity -
                         triangle_influence(p - dp, a, b, c, smoothing).source_velocity) / (2 * h);
        for (int i = 0; i < 3; ++i) {
          gmax = std::max(gmax, std::fabs(fd[i]));
          err = std::max(err, std::fabs(fd[i] - g[3 * i + j]));
        }
      }
      std::printf("triangle source gradient, smoothing %.2f, p (%.2f %.2f %.2f): largest entry %.6e, "
                  "analytic - central difference %.2e\n", smoothing, p.x(), p.y(), p.z(), gmax, err);
      worst = std::max(worst, err / gmax);
    }
  }
  // on an edge and at a vertex, where differences cannot reach: finite (smoothed, and unsmoothed
  // at the vertex, whose end of the logarithm has no finite gradient and is left out)
  for (const auto& [q, sm] : {std::pair{Vec3(0.5 * (a + b)), 0.05}, std::pair{a, 0.0}}) {
    double g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    triangle_influence(q, a, b, c, sm, g);
    bool finite = true;
    for (double x : g) finite = finite && std::isfinite(x);
    CHECK(finite);
  }
  // central differences with h = 1e-6 carry about 1e-8 relative (truncation and round-off)
  std::printf("largest relative difference %.2e (bound 1e-6)\n", worst);
  CHECK(worst <= 1e-6);
}

TEST_CASE("panel doublet potential closes the body and its gradient is the vortex ring's velocity", "[unit]") {
  for (bool sym : {false, true}) {
    const SurfaceGrid g = build_thick_surface(naca_wing(8, 6, sym));
    PanelOptions o;
    o.far_field_ratio = 0.0;
    const PanelModel m(g, o);
    const std::vector<Vec3> pts = {Vec3(0.3, 2.0, 0.01), Vec3(0.3, 2.0, 0.2), Vec3(0.5, -2.0, 0.0),
                                   Vec3(0.9, 3.99, 0.0)};
    const double expect[] = {-1.0, 0.0, sym ? -1.0 : 0.0, -1.0};
    Eigen::MatrixXd D, S;
    m.influence(pts, D, S);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double sum = D.row(static_cast<Eigen::Index>(i)).sum();
      std::printf("root %s, point (%.2f, %.2f, %.2f): sum of doublet potentials %.15f (exact %g)\n",
                  sym ? "symmetry" : "free", pts[i].x(), pts[i].y(), pts[i].z(), sum, expect[i]);
      CHECK(std::fabs(sum - expect[i]) <= 1e-12);
    }
    // at the collocation points (own panel -1/2 by the limit from inside)
    std::vector<int> self(static_cast<std::size_t>(m.mesh().size()));
    for (int k = 0; k < m.mesh().size(); ++k) self[k] = k;
    m.influence(m.geometry().centre, D, S, &self);
    const double worst = (D.rowwise().sum().array() + 1.0).abs().maxCoeff();
    std::printf("root %s: sum of doublet potentials at the collocation points, largest |sum + 1| = %.2e\n",
                sym ? "symmetry" : "free", worst);
    CHECK(worst < 2e-3);
  }
  // one panel of unit doublet strength: the gradient of its potential equals the velocity of the
  // vortex ring of unit circulation along its edges v1 -> v4 -> v3 -> v2 (left-handed about n)
  const SurfaceGrid g = build_thick_surface(naca_wing(8, 6, false));
  PanelOptions o;
  o.far_field_ratio = 0.0;
  const PanelModel m(g, o);
  const int k = m.mesh().index(11, 2);
  const auto& v = m.mesh().vertices[k];
  const Vec3 P = m.geometry().centre[k] + 0.07 * m.geometry().normal[k] + Vec3(0.02, 0.05, 0.0);
  const double h = 1e-5;
  Vec3 grad;
  for (int d = 0; d < 3; ++d) {
    Vec3 dp = Vec3::Zero();
    dp[d] = h;
    Eigen::MatrixXd D, S;
    m.influence({P + dp, P - dp}, D, S);
    grad[d] = (D(0, k) - D(1, k)) / (2 * h);
  }
  double u[3] = {0, 0, 0};
  for (int e = 0; e < 4; ++e) {
    const Vec3 A = g.nodes[v[(e + 1) % 4]], B = g.nodes[v[e]];
    segment_velocity(P.data(), A.data(), B.data(), 1.0, 0.0, u);
  }
  const Vec3 ring(u[0], u[1], u[2]);
  std::printf("doublet panel: gradient of potential %.10f %.10f %.10f, vortex ring %.10f %.10f %.10f\n", grad.x(),
              grad.y(), grad.z(), ring.x(), ring.y(), ring.z());
  CHECK((grad - ring).norm() <= 1e-7 * ring.norm());
}

TEST_CASE("A3 thick NACA 0012 AR 8 rectangular wing with surface panels against VLM and XFOIL", "[validation]") {
  const double t_c = 0.12, a = 2.0 * pi / 180.0;
  // the vortex-lattice value of the flat plate: A2's reference, which the converged lattice
  // reproduces (test_vlm A2: 4.6088 /rad at 64 x 32)
  const double vlm = 4.61;
  std::printf("A3 mesh convergence (chordwise per side x spanwise, cosine both):\n");
  std::printf("   nc   ns  panels  dCL/da /rad  CD(0)      CD(2 deg)  CL^2/(pi AR)\n");
  double slope = 0.0;
  Steady zero;
  for (auto [nc, ns] : {std::pair{12, 12}, {20, 16}, {30, 24}, {40, 32}}) {
    const SurfaceGrid g = build_thick_surface(naca_wing(nc, ns));
    const Steady s0 = steady(g, 0.0), s2 = steady(g, a);
    slope = (s2.cl - s0.cl) / a;
    std::printf("  %3d  %3d  %6d  %10.4f  %9.2e  %9.2e  %9.2e\n", nc, ns, 2 * nc * ns + nc, slope, s0.cd, s2.cd,
                s2.cl * s2.cl / (pi * 8.0));
    if (nc == 30) zero = s0;
  }
  const double trend = vlm * (1.0 + 0.77 * t_c);
  std::printf("A3 lift slope %.4f /rad (finest mesh): %.4f x the A2 value 4.61 (issue: 1.00-1.10), "
              "%+.2f %% from the thickness trend VLM x (1 + 0.77 t/c) = %.4f (VALIDATION: 3 %%)\n",
              slope, slope / vlm, 100.0 * (slope / trend - 1.0), trend);
  CHECK(slope >= 1.00 * vlm);
  CHECK(slope <= 1.10 * vlm);
  CHECK(std::fabs(slope / trend - 1.0) <= 0.03);

  // midspan (the root strip beside the symmetry plane) pressures at alpha = 0, mesh 30 x 24
  std::ifstream f(std::string(SWIRL_SOURCE_DIR) + "/tests/data/naca0012_cp_inviscid.csv");
  REQUIRE(f.good());
  std::vector<double> xu, cu, xl, cl;
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("x_over_c", 0) == 0) continue;
    std::istringstream ls(line);
    std::string xs, side, cps;
    std::getline(ls, xs, ',');
    std::getline(ls, side, ',');
    std::getline(ls, cps, ',');
    (side == "upper" ? xu : xl).push_back(std::stod(xs));
    (side == "upper" ? cu : cl).push_back(std::stod(cps));
  }
  REQUIRE(xu.size() > 50);
  REQUIRE(xl.size() > 50);
  auto interp = [](const std::vector<double>& x, const std::vector<double>& y, double v) {
    if (v <= x.front()) return y.front();
    std::size_t i = 1;
    while (i + 1 < x.size() && x[i] < v) ++i;
    const double t = (v - x[i - 1]) / (x[i] - x[i - 1]);
    return y[i - 1] + t * (y[i] - y[i - 1]);
  };
  const SurfaceGrid g = build_thick_surface(naca_wing(30, 24));
  PanelOptions o;
  const PanelModel m(g, o);
  const Airfoil section = Airfoil::parse("NACA0012");
  double worst = 0.0, worst_x = 0.0, cpmin = 0.0, cpmin_x = 0.0;
  std::printf("A3 midspan Cp at alpha = 0 (strip centre y = %.4f m), panels against XFOIL inviscid:\n",
              m.geometry().centre[m.mesh().index(0, 0)].y());
  std::printf("   side   x/c      Cp panel  Cp XFOIL  diff\n");
  for (int k = 0; k < m.mesh().nc2; ++k) {
    const int i = m.mesh().index(k, 0);
    // the panel's station: the foot of its collocation point on the section (near the leading
    // edge a panel's centroid lies well inside the body, ahead of its arc-length middle)
    const Vec3& c = m.geometry().centre[i];
    double x = 0.0, best = 1e300;
    for (int n = 0; n <= 200000; ++n) {
      const double xi = 0.5 * (1.0 - std::cos(pi * n / 200000.0));
      const double zt = section.thickness(xi);
      const double d = std::hypot(c.x() - xi, std::fabs(c.z()) - zt);
      if (d < best) best = d, x = xi;
    }
    const bool upper = k >= m.mesh().nc2 / 2;
    const double ref = upper ? interp(xu, cu, x) : interp(xl, cl, x);
    const double d = zero.s.cp[i] - ref;
    if (k % 3 == 0 || x < 0.05) std::printf("   %-5s  %.4f  %8.4f  %8.4f  %+.4f\n", upper ? "upper" : "lower", x, zero.s.cp[i], ref, d);
    if (x <= 0.9 && std::fabs(d) > worst) worst = std::fabs(d), worst_x = x;
    if (zero.s.cp[i] < cpmin) cpmin = zero.s.cp[i], cpmin_x = x;
  }
  std::printf("A3 midspan Cp: largest |Cp - Cp_XFOIL| for x/c <= 0.9: %.4f at x/c %.4f (limit 0.05); "
              "min Cp %.4f at x/c %.3f (XFOIL -0.4142 at 0.120)\n", worst, worst_x, cpmin, cpmin_x);
  CHECK(worst <= 0.05);
}

// ---- time marching --------------------------------------------------------------------------------

TEST_CASE("panels: an impulsively started wing converges to the steady panel solution", "[validation]") {
  // AR 8 NACA 0012, alpha 5 deg, U = 1 m/s, c = 1 m; 30 chords of travel with the particle wake
  const double a = 5.0 * pi / 180.0;
  const SurfaceGrid g = build_thick_surface(naca_wing(12, 8));
  PanelOptions o;
  o.freestream_G = Vec3(std::cos(a), 0.0, std::sin(a));
  o.dt = 0.2;
  o.particle_capacity = 100000;
  const PanelModel m(g, o);
  const Vec3 eL(-std::sin(a), 0.0, std::cos(a));
  const double q = 0.5 * o.density * m.reference_area();
  const double cl_steady = m.solve_steady().force.dot(eL) / q;
  UvlmState s = m.start(FrameMotion{});
  for (int k = 1; k <= 150; ++k) {
    m.advance(s, FrameMotion{});
    if (k % 25 == 0)
      std::printf("impulsive start: t U / c = %5.1f  CL = %.5f  particles %zu  panel rows %d\n", s.t,
                  s.loads.force.dot(eL) / q, s.particles.size(), s.wake_rows);
  }
  const double cl = s.loads.force.dot(eL) / q;
  std::printf("impulsive start after 30 chords: CL %.5f, steady panel solution %.5f (%+.3f %%, limit 0.5 %%); "
              "%d panel rows before particles, core %.3f m\n",
              cl, cl_steady, 100.0 * (cl / cl_steady - 1.0), m.wake_panel_rows(), m.core_radius());
  CHECK(std::fabs(cl / cl_steady - 1.0) <= 0.005);
  CHECK(s.particles.size() > 0);
}

TEST_CASE("panels: a wing descending at constant speed has the steady lift of the equivalent angle", "[validation]") {
  // descent w = U tan(alpha) in still air at U along x equals the wing at rest at alpha (the
  // source strengths and Bernoulli see the body's velocity); 30 chords of travel
  const double a = 5.0 * pi / 180.0, U = 1.0, w = U * std::tan(a);
  const SurfaceGrid g = build_thick_surface(naca_wing(12, 8));
  PanelOptions o;
  o.freestream_G = Vec3(U, 0.0, 0.0);
  o.dt = 0.2;
  o.particle_capacity = 100000;
  const PanelModel m(g, o);
  PanelOptions os = o;
  os.freestream_G = Vec3(U, 0.0, w);
  const PanelModel ms(g, os);
  const Vec3 eL = Vec3(-w, 0.0, U).normalized();
  const double q = 0.5 * o.density * (U * U + w * w) * m.reference_area();
  const double cl_steady = ms.solve_steady().force.dot(eL) / q;
  auto pose = [&](double t) {
    FrameMotion f;
    f.p_GB = Vec3(0.0, 0.0, -w * t);
    f.v_GB = Vec3(0.0, 0.0, -w);
    return f;
  };
  UvlmState s = m.start(pose(0.0));
  for (int k = 1; k <= 150; ++k) m.advance(s, pose(k * o.dt));
  const double cl = s.loads.force.dot(eL) / q;
  std::printf("descending wing after 30 chords: CL %.5f (normal to the relative wind), steady at alpha = "
              "atan(w/U) = 5 deg %.5f (%+.3f %%, limit 0.5 %%)\n", cl, cl_steady, 100.0 * (cl / cl_steady - 1.0));
  CHECK(std::fabs(cl / cl_steady - 1.0) <= 0.005);
}

TEST_CASE("panels: a wing yawed by its frame equals the same wing built yawed", "[regression]") {
  const double a = 3.0 * pi / 180.0, yaw = 0.3;
  const SurfaceGrid g = build_thick_surface(naca_wing(8, 4, false));
  PanelOptions o;
  o.freestream_G = Vec3(std::cos(a), 0.0, std::sin(a));
  o.dt = 0.1;
  o.near_wake_length = 0.3;  // particles from the fourth step
  o.particle_capacity = 10000;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  SurfaceGrid gy = g;
  for (auto& x : gy.nodes) x = R * x;
  const PanelModel m(g, o), my(gy, o);
  FrameMotion f;
  f.R_GB = R;
  UvlmState s = m.start(f), sy = my.start(FrameMotion{});
  for (int k = 0; k < 8; ++k) {
    m.advance(s, f);
    my.advance(sy, FrameMotion{});
  }
  const double dF = (s.loads.force - sy.loads.force).norm() / sy.loads.force.norm();
  const double dM = (s.loads.moment0 - sy.loads.moment0).norm() / sy.loads.moment0.norm();
  double dx = 0.0;
  REQUIRE(s.particles.size() == sy.particles.size());
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    dx = std::max(dx, std::hypot(s.particles.x[i] - sy.particles.x[i], s.particles.y[i] - sy.particles.y[i],
                                 s.particles.z[i] - sy.particles.z[i]));
  std::printf("yawed by the frame against built yawed (%zu particles): force %.2e, moment %.2e relative, "
              "particle positions %.2e m (limit 1e-10)\n", s.particles.size(), dF, dM, dx);
  CHECK(s.particles.size() > 0);
  CHECK(dF <= 1e-10);
  CHECK(dM <= 1e-10);
  CHECK(dx <= 1e-10);
}

TEST_CASE("panels: the pressure lift of a thin wing converges to Kutta-Joukowski on its circulation", "[validation]") {
  // NACA 0004, AR 8, alpha 1 deg, U = 1: the root strip's lift from the integrated pressures
  // against rho U Gamma with Gamma = mu_w (the potential jump at the trailing edge); the
  // pressures resolve the leading edge with the chordwise panels, to first order
  const double a = pi / 180.0;
  std::printf("   nc   pressure lift/span  rho U Gamma   ratio\n");
  double last = 0.0, prev = 0.0;
  for (int nc : {8, 16, 32}) {
    WingSpec w = naca_wing(nc, 16);
    w.airfoil = Airfoil::parse("NACA0004");
    PanelOptions o;
    o.freestream_G = Vec3(std::cos(a), 0.0, std::sin(a));
    const PanelModel m(build_thick_surface(w), o);
    const PanelSolution s = m.solve_steady();
    Vec3 F = Vec3::Zero();
    for (int k = 0; k < m.mesh().nc2; ++k) F += s.panel_force[m.mesh().index(k, 0)];
    const double width = m.grid().node(nc, 1).y() - m.grid().node(nc, 0).y();
    const double lp = F.dot(Vec3(-std::sin(a), 0.0, std::cos(a))) / width, kj = o.density * 1.0 * s.wake_mu[0];
    prev = last;
    last = lp / kj - 1.0;
    std::printf("  %3d  %18.6f  %11.6f  %+.2f %%\n", nc, lp, kj, 100.0 * last);
  }
  std::printf("thin wing: pressure lift against rho U Gamma %+.2f %% at 32 panels per side (limit 2 %%), "
              "%+.2f %% at 16\n", 100.0 * last, 100.0 * prev);
  CHECK(std::fabs(last) <= 0.02);
  CHECK(std::fabs(last) < std::fabs(prev));
}

TEST_CASE("panels: the exact forms everywhere give the time-marched lift of the default far fields", "[regression]") {
  // far_field_ratio = 0 keeps the closed forms for every panel, in the influence matrices and in
  // the velocities that move the wake; the default (5 diameters) must agree to its own accuracy,
  // in the velocity beside the surface and in the lift after 40 steps with particles
  const double a = 5.0 * pi / 180.0;
  const SurfaceGrid g = build_thick_surface(naca_wing(12, 8));
  double cl[2] = {0.0, 0.0};
  std::size_t np[2] = {0, 0};
  // points near the surface and just behind the trailing edge, where a panel's source is far
  // from a point source
  const std::vector<Vec3> near = {Vec3(1.02, 1.0, 0.01), Vec3(1.05, 2.0, -0.02), Vec3(0.5, 1.5, 0.08),
                                  Vec3(0.02, 3.0, 0.03), Vec3(0.7, 3.95, 0.05)};
  std::vector<Vec3> u_near[2];
  for (int e = 0; e < 2; ++e) {
    PanelOptions o;
    o.freestream_G = Vec3(std::cos(a), 0.0, std::sin(a));
    o.dt = 0.2;
    o.near_wake_length = 0.4;  // particles from the third step
    o.particle_capacity = 10000;
    o.far_field_ratio = e == 0 ? 0.0 : 5.0;
    const PanelModel m(g, o);
    UvlmState s = m.start(FrameMotion{});
    u_near[e] = m.velocity_at(s, near);
    for (int k = 0; k < 40; ++k) m.advance(s, FrameMotion{});
    cl[e] = s.loads.force.dot(Vec3(-std::sin(a), 0.0, std::cos(a))) / (0.5 * o.density * m.reference_area());
    np[e] = s.particles.size();
  }
  std::printf("exact forms everywhere: CL %.6f, default far fields %.6f (%+.3f %%, limit 0.5 %%), %zu particles\n",
              cl[0], cl[1], 100.0 * (cl[1] / cl[0] - 1.0), np[0]);
  double du = 0.0;
  for (std::size_t i = 0; i < near.size(); ++i) {
    du = std::max(du, (u_near[0][i] - u_near[1][i]).norm());
    std::printf("  (%.2f, %.2f, %+.2f): |u| %.5f exact, %.5f default\n", near[i].x(), near[i].y(), near[i].z(),
                u_near[0][i].norm(), u_near[1][i].norm());
  }
  std::printf("velocity beside the surface at the start: largest difference %.2e m/s of |V_inf| = 1 (limit 1e-2: "
              "the default's Gauss rule and point fields beyond 1.5 diameters)\n", du);
  CHECK(du <= 1e-2);
  CHECK(np[0] == np[1]);
  CHECK(np[0] > 0);
  CHECK(std::fabs(cl[1] / cl[0] - 1.0) <= 0.005);
}

TEST_CASE("panels: a symmetric wing bent and twisted as its own mirror image carries the mirror-image loads", "[regression]") {
  // NACA 0012 at alpha = 0, its nodes set from outside: heave and twist of +A in one run and -A in
  // the other, so that each deformed surface is the other's mirror image in z = 0. The twist
  // warps every panel. Reference: exact symmetry, lift and pitching moment opposite, drag equal,
  // at every step: 1e-10 of the largest lift (drag and lift share the round-off of the same
  // pressures; drag is 150 times smaller here) and of the largest moment. Before session 27 each panel's collocation point
  // and its velocity came from one fixed split into triangles, the same on the upper and lower
  // surfaces, which is not the mirror image of itself: the coupled seed wing then answered a
  // reversed impulse 2e-3 unlike its mirror image after 0.1 s.
  const SurfaceGrid g = build_thick_surface(naca_wing(10, 8));
  PanelOptions o;
  o.freestream_G = Vec3(1.0, 0.0, 0.0);
  o.dt = 0.1;
  o.particle_capacity = 20000;
  const PanelModel m(g, o);
  const int steps = 20;
  auto shape = [&](int k, double sign, std::vector<Vec3>& x, std::vector<Vec3>& v) {
    const double t = k * o.dt, w = 2.0 * pi / (steps * o.dt);
    const double A = sign * 0.04 * std::sin(w * t), dA = sign * 0.04 * w * std::cos(w * t);  // tip heave, m
    const double B = sign * 0.02 * std::sin(w * t), dB = sign * 0.02 * w * std::cos(w * t);  // tip twist, rad
    x = g.nodes;
    v.assign(x.size(), Vec3::Zero());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double eta = g.nodes[i].y() / 4.0, f = eta * eta, xa = g.nodes[i].x() - 0.3;
      x[i].z() += A * f - B * eta * eta * xa;
      v[i].z() = dA * f - dB * eta * eta * xa;
    }
  };
  std::vector<Vec3> x, v;
  UvlmState sp = m.start(FrameMotion{}), sm = m.start(FrameMotion{});
  double dl = 0.0, dd = 0.0, dmy = 0.0, lmax = 0.0, dmax = 0.0, mmax = 0.0;
  for (int k = 1; k <= steps; ++k) {
    shape(k, 1.0, x, v);
    m.advance(sp, x, v);
    shape(k, -1.0, x, v);
    m.advance(sm, x, v);
    const Vec3 fp = sp.loads.force, fm = sm.loads.force, mp = sp.loads.moment0, mm = sm.loads.moment0;
    dl = std::max(dl, std::fabs(fp.z() + fm.z()));
    dd = std::max(dd, std::fabs(fp.x() - fm.x()));
    dmy = std::max(dmy, std::fabs(mp.y() + mm.y()));
    lmax = std::max(lmax, std::fabs(fp.z()));
    dmax = std::max(dmax, std::fabs(fp.x()));
    mmax = std::max(mmax, std::fabs(mp.y()));
  }
  std::printf("mirror-image deformations, %d steps: lift %.2e of %.4f N, drag %.2e of %.4f N, pitching moment "
              "%.2e of %.4f N m apart (limits 1e-10 of the largest lift for the forces, of the largest "
              "moment for the moment; lift above 0.01 N)\n",
              steps, dl, lmax, dd, dmax, dmy, mmax);
  CHECK(lmax > 0.01);
  CHECK(dmax > 0.0);
  CHECK(dl <= 1e-10 * lmax);
  CHECK(dd <= 1e-10 * lmax);
  CHECK(dmy <= 1e-10 * mmax);
}

TEST_CASE("panels: a bending wing solved with the kept factorisation equals factorising every step", "[regression]") {
  // nodes set from outside: the wing bends (tip heave up to 4 % of the chord, and back) and
  // twists, so the doublet system is new every step; keep_factorisation solves it by iterative
  // refinement with the last factorisation kept (the body frame's at the start), and factorises
  // afresh when that needs more than 4 corrections. Against factorising every step: the lift at
  // every step to 1e-10, and both paths taken (a fresh factorisation at least once, not every step)
  const double a = 5.0 * pi / 180.0;
  const SurfaceGrid g = build_thick_surface(naca_wing(10, 8));
  PanelOptions o;
  o.freestream_G = Vec3(std::cos(a), 0.0, std::sin(a));
  o.dt = 0.1;
  o.particle_capacity = 20000;
  PanelOptions ofull = o;
  ofull.keep_factorisation = false;
  const PanelModel mk(g, o), mf(g, ofull);
  const int steps = 30;
  auto shape = [&](int k, std::vector<Vec3>& x, std::vector<Vec3>& v) {
    const double t = k * o.dt, w = 2.0 * pi / (steps * o.dt);
    const double A = 0.04 * std::sin(w * t), dA = 0.04 * w * std::cos(w * t);  // tip heave, m
    const double B = 0.01 * std::sin(w * t), dB = 0.01 * w * std::cos(w * t);  // tip twist, rad
    x = g.nodes;
    v.assign(x.size(), Vec3::Zero());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double eta = g.nodes[i].y() / 4.0, f = eta * eta, xa = g.nodes[i].x() - 0.3;
      x[i].z() += A * f - B * eta * xa;
      v[i].z() = dA * f - dB * eta * xa;
    }
  };
  std::vector<Vec3> x, v;
  shape(0, x, v);
  UvlmState sk = mk.start(FrameMotion{}), sf = mf.start(FrameMotion{});
  double worst = 0.0, lmax = 0.0;
  for (int k = 1; k <= steps; ++k) {
    shape(k, x, v);
    mk.advance(sk, x, v);
    mf.advance(sf, x, v);
    const double lk = sk.loads.force.z(), lf = sf.loads.force.z();
    worst = std::max(worst, std::fabs(lk - lf));
    lmax = std::max(lmax, std::fabs(lf));
  }
  std::printf("bending wing, %d steps: largest lift difference %.2e N of %.4f N (limit 1e-10 relative); "
              "factorisations: %ld kept-and-refined, %ld every step\n",
              steps, worst, lmax, sk.panel_factorisations, sf.panel_factorisations);
  CHECK(worst <= 1e-10 * lmax);
  CHECK(sf.panel_factorisations == steps);
  CHECK(sk.panel_factorisations >= 1);
  CHECK(sk.panel_factorisations < steps / 2);
}
