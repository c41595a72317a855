// The surface panels' kernels against their plain twins (panel_detail.hpp, kernels.hpp): the
// point-source kernel, the influence matrices with shared edges, the implicit and free wake rows'
// potentials, the body's sources at wake points and the point sources' treecode.
#include "swirl/aero/kernels.hpp"
#include "swirl/aero/panels.hpp"
#include "swirl/aero/wing.hpp"
#include "naca_wing.hpp"

#include "panel_detail.hpp"  // aero/src: the influence matrices and their twin

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

using namespace swirl::aero;
constexpr double pi = std::numbers::pi;

TEST_CASE("point-source kernel equals its plain scalar twin", "[unit]") {
  std::vector<double> x, y, z, q;
  std::uint64_t seed = 12345;
  auto rnd = [&seed]() {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) / 9007199254740992.0 - 0.5;
  };
  for (int k = 0; k < 257; ++k) {
    x.push_back(rnd());
    y.push_back(rnd() + 0.7);
    z.push_back(rnd());
    q.push_back(rnd());
  }
  const Vec3 P(0.3, -0.2, 1.4);
  for (bool mirror : {false, true}) {
    double u[3] = {0, 0, 0}, g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    swirl::aero::kernels::point_sources(x.data(), y.data(), z.data(), q.data(), x.size(), mirror, P.data(), u, g);
    Vec3 ur = Vec3::Zero();
    Eigen::Matrix3d gr = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < x.size(); ++k) {
      const Vec3 r = P - Vec3(x[k], mirror ? -y[k] : y[k], z[k]);
      const double rr = r.norm();
      ur += q[k] / (4 * pi) * r / (rr * rr * rr);
      gr += q[k] / (4 * pi) * (Eigen::Matrix3d::Identity() / (rr * rr * rr) - 3.0 * r * r.transpose() / std::pow(rr, 5));
    }
    const double du = (Vec3(u[0], u[1], u[2]) - ur).norm() / ur.norm();
    const double dg = (Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(g) - gr).norm() / gr.norm();
    std::printf("point sources (%s): velocity %.1e, gradient %.1e relative to the scalar twin (limit 1e-12)\n",
                mirror ? "images" : "sources", du, dg);
    CHECK(du <= 1e-12);
    CHECK(dg <= 1e-12);
  }
}

TEST_CASE("panel influence matrices with shared edges equal their twin panel by panel", "[unit]") {
  // body_influence shares node distances and edge logarithms between the triangles that meet
  // them and evaluates eight points at once in the vector kernels, with the C library's vector
  // atan2 and log (a few ulp from the scalar ones); body_influence_reference evaluates every
  // triangle on its own with the scalar functions. On a twisted, bent wing with non-planar panels
  // (nodes moved at random), with and without the mirror image and the far fields, at the panel
  // centres (self terms), at points off the body (a number of points that is not a multiple of
  // eight) and at points on vertices, and on the grid as built, whose trailing edge has coincident
  // nodes: every entry must agree to round-off relative to the largest entry of its row (limit
  // 1e-14, a few ulp; an entry far smaller than its row's loses those ulp's relative accuracy to
  // cancellation, so the near entries are not compared each to itself). The entries whose panel
  // and image both lie beyond the far field take no atan2 or log: those must be equal exactly
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (const bool moved : {false, true})
  for (const bool sym : {true, false})
    for (const double far : {0.0, 5.0}) {
      // unmoved: the grid as built (coincident trailing-edge nodes of different indices, planar
      // panels); moved: bent, twisted and every node moved at random
      SurfaceGrid g = build_thick_surface(naca_wing(10, 8, sym));
      for (Vec3& x : g.nodes) {
        if (!moved) break;
        const double y = x.y();
        x += Vec3(0.02 * y * y, 0.0, 0.01 * y * y - 0.03 * y * x.x()) + 2e-3 * Vec3(U(rng), U(rng), U(rng));
      }
      const PanelMesh mesh = panel_mesh(g);
      const PanelGeometry geo = panel_geometry(mesh, g.nodes);
      std::vector<Vec3> pts = geo.centre;
      std::vector<int> self(pts.size());
      for (std::size_t k = 0; k < self.size(); ++k) self[k] = static_cast<int>(k);
      for (int q = 0; q < 41; ++q) {
        pts.push_back(Vec3(0.5 + 0.8 * U(rng), 2.0 + 2.5 * U(rng), 0.3 * U(rng)));
        self.push_back(-1);
      }
      for (int q = 0; q < 4; ++q) {  // points on vertices
        pts.push_back(g.nodes[static_cast<std::size_t>(q * 37) % g.nodes.size()]);
        self.push_back(-1);
      }
      Eigen::MatrixXd D0, S0, D1, S1;
      panel_detail::body_influence_reference(mesh, g.nodes, geo, far, pts, D0, S0, &self);
      panel_detail::body_influence(mesh, g.nodes, geo, far, pts, D1, S1, &self);
      const double dd = ((D1 - D0).array().abs().rowwise().maxCoeff() / D0.array().abs().rowwise().maxCoeff()).maxCoeff();
      const double ds = ((S1 - S0).array().abs().rowwise().maxCoeff() / S0.array().abs().rowwise().maxCoeff()).maxCoeff();
      std::printf("influence matrices (%s, %s, far field %.0f diameters, %zu points x %d panels): largest "
                  "difference of an entry relative to its row's largest: doublet %.2e, source %.2e (limit 1e-14)\n",
                  moved ? "moved nodes" : "as built", sym ? "mirror image" : "no mirror", far, pts.size(),
                  mesh.size(), dd, ds);
      CHECK(D1.allFinite());
      CHECK(S1.allFinite());
      CHECK(dd <= 1e-14);
      CHECK(ds <= 1e-14);
      int far_entries = 0, far_unequal = 0;
      for (std::size_t i = 0; i < pts.size() && far > 0.0; ++i)
        for (int k = 0; k < mesh.size(); ++k) {
          const std::size_t ku = static_cast<std::size_t>(k);
          const double rad = far * geo.diameter[ku];
          const bool main_far = self[i] != k && (pts[i] - geo.centre[ku]).norm() > rad;
          const bool image_far = !sym || (pts[i] - panel_detail::mirror(geo.centre[ku])).norm() > rad;
          if (!(main_far && image_far)) continue;
          ++far_entries;
          const Eigen::Index r = static_cast<Eigen::Index>(i), c = k;
          if (D1(r, c) != D0(r, c) || S1(r, c) != S0(r, c)) ++far_unequal;
        }
      if (far > 0.0) {
        std::printf("  far-field entries: %d, unequal to the twin: %d (limit 0)\n", far_entries, far_unequal);
        CHECK(far_entries > 0);
        CHECK(far_unequal == 0);
      }
    }
}

TEST_CASE("the implicit wake row's potentials equal wake_panel_potential panel by panel", "[unit]") {
  // wake_strip_potentials takes a row's atan2s together (the vector atan2, a few ulp from the
  // scalar one); against wake_panel_potential (no far field) panel by panel, on a sheared, wavy
  // row of 9 strips, at points around it, in its plane and on its nodes, with and without the
  // image. Each potential is a solid angle over 4 pi, at most 1/2 in size: limit 1e-14 absolute
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int n = 9;
  std::vector<Vec3> a, f;
  for (int j = 0; j <= n; ++j) {
    a.push_back(Vec3(1.0 + 0.01 * j, 0.05 + 0.45 * j, 0.02 * std::sin(0.9 * j)));
    f.push_back(a.back() + Vec3(0.3, 0.03 * U(rng), 0.01 * U(rng)));
  }
  std::vector<Vec3> pts;
  for (int q = 0; q < 60; ++q) pts.push_back(Vec3(0.5 + 1.2 * U(rng), 2.0 + 2.5 * U(rng), 0.4 * U(rng)));
  for (int q = 0; q < 10; ++q) pts.push_back(Vec3(1.1 + 0.1 * U(rng), 2.0 + 2.0 * U(rng), 0.0));
  pts.push_back(a[3]);
  pts.push_back(f[6]);
  std::vector<double> out(n), num, den, at;
  for (const bool sym : {true, false}) {
    double worst = 0.0;
    for (const Vec3& p : pts) {
      panel_detail::wake_strip_potentials(p, a.data(), f.data(), n, sym, out.data(), num, den, at);
      for (int j = 0; j < n; ++j) {
        const double ref = panel_detail::wake_panel_potential(p, a[j], a[j + 1], f[j], f[j + 1], sym);
        CHECK(std::isfinite(out[static_cast<std::size_t>(j)]));
        worst = std::max(worst, std::fabs(out[static_cast<std::size_t>(j)] - ref));
      }
    }
    std::printf("implicit wake row (%s, %zu points x %d panels): largest difference %.2e (limit 1e-14)\n",
                sym ? "mirror image" : "no mirror", pts.size(), n, worst);
    CHECK(worst <= 1e-14);
  }
}

TEST_CASE("the panels' sources at wake points equal their panel-by-panel twin", "[unit]") {
  // SourcePanels::add (point sources by their treecode, the intermediate zone's Gauss points
  // gathered per point and image, the near panels found by the tree) against add_reference
  // (source_unit panel by panel): velocity and gradient at points in every zone (on the surface's
  // far side, between 0.3 and 1 far_field_ratio diameters, beyond), with and without the mirror
  // image. A coarse mesh, which the treecode sums directly (no cluster above kMinExpand panels),
  // and a fine one with the expansions off (theta 0): limit 1e-12 of the largest velocity and
  // gradient; the fine one at the default theta: limit 1e-4 (the fast summation's target)
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  struct Setting {
    int nc, ns;
    double theta, limit;
  };
  for (const bool sym : {true, false})
    for (const Setting c : {Setting{10, 8, PointSourceTree::kTheta, 1e-12},
                            Setting{24, 24, 0.0, 1e-12}, Setting{24, 24, PointSourceTree::kTheta, 1e-4}}) {
      const SurfaceGrid g = build_thick_surface(naca_wing(c.nc, c.ns, sym));
      const PanelMesh mesh = panel_mesh(g);
      const PanelGeometry geo = panel_geometry(mesh, g.nodes);
      std::vector<double> sigma(static_cast<std::size_t>(mesh.size()));
      for (double& v : sigma) v = U(rng);
      sigma[3] = 0.0;
      const panel_detail::SourcePanels src(mesh, g.nodes, geo, sigma, 5.0, 0.05, c.theta);
      panel_detail::SourcePanels::Scratch work;
      double du = 0.0, dg = 0.0, mu = 0.0, mg = 0.0;
      for (int q = 0; q < 300; ++q) {
        const double r = std::pow(10.0, -2.0 + 3.0 * (0.5 + 0.5 * U(rng)));  // 0.01 to 10 m off the wing
        const Vec3 P(0.5 + 0.6 * U(rng) + (U(rng) > 0.5 ? 9.0 * r : 0.0), 2.0 + 2.0 * U(rng) * (sym ? 1.0 : 2.0),
                     r * (U(rng) > 0 ? 1.0 : -1.0));
        double u0[3] = {0, 0, 0}, u1[3] = {0, 0, 0}, g0[9] = {}, g1[9] = {};
        src.add_reference(P, u0, g0);
        src.add(P, u1, g1, work);
        for (int a = 0; a < 3; ++a) {
          du = std::max(du, std::fabs(u1[a] - u0[a]));
          mu = std::max(mu, std::fabs(u0[a]));
        }
        for (int a = 0; a < 9; ++a) {
          dg = std::max(dg, std::fabs(g1[a] - g0[a]));
          mg = std::max(mg, std::fabs(g0[a]));
        }
      }
      std::printf("panel sources at 300 wake points (%d panels, %s, theta %.2f): largest difference velocity %.2e of "
                  "%.3f m/s, gradient %.2e of %.3f 1/s (limit %.0e relative)\n", mesh.size(),
                  sym ? "mirror image" : "no mirror", c.theta, du, mu, dg, mg, c.limit);
      CHECK(du <= c.limit * mu);
      CHECK(dg <= c.limit * mg);
    }
}

TEST_CASE("the point sources' treecode converges to the direct sum at its order", "[unit]") {
  // PointSourceTree (order 4) against kernels::point_sources over all sources: 3000 sources of random
  // sign on a thin cambered sheet 1 m x 4.5 m, 2000 targets from the sheet's surface to 10 m
  // behind it, velocity and gradient, the sources and their images in y = 0; the errors over the
  // targets at least 1 m from the sheet (the nearer ones are mostly summed directly). Random
  // signs are the hard case: the field far away cancels, the truncation error does not. Limits:
  // at the default settings the rms error is below 1e-4 of the rms value (the fast summation's
  // target); with clusters of more than 40 sources expanded (all but the smallest take part),
  // theta 0 equals the direct sum to 1e-13 (only the summation order differs), and halving theta
  // lowers the error at least 20 times (the truncation error goes as theta^(order + 1), 32 times
  // for a halving: a wrong term of the highest order would leave theta^order, 16)
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const std::size_t n = 3000, m = 2000;
  std::vector<double> x(n), y(n), z(n), q(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double s = 0.5 + 0.5 * U(rng);
    x[k] = s;
    y[k] = 0.05 + 4.5 * (0.5 + 0.5 * U(rng));
    z[k] = 0.06 * s * (1.0 - s) * (U(rng) > 0 ? 1.0 : -0.5);
    q[k] = 0.01 * U(rng);
  }
  std::vector<std::array<double, 3>> P(m);
  std::vector<bool> far(m);  // at least 1 m from the sheet: where clusters are expanded
  for (std::size_t i = 0; i < m; ++i) {
    const double d = std::pow(10.0, -2.0 + 3.0 * (0.5 + 0.5 * U(rng)));  // 0.01 to 10 m
    const bool behind = U(rng) > 0;
    const double h = d * U(rng);
    P[i] = {0.5 + 0.5 * U(rng) + (behind ? d : 0.0), 2.3 + 2.5 * U(rng), h};
    far[i] = (behind ? d - 0.5 : std::fabs(h) - 0.02) >= 1.0;
  }
  std::vector<double> ref(12 * m);
  for (std::size_t i = 0; i < m; ++i)
    for (int img = 0; img < 2; ++img)
      kernels::point_sources(x.data(), y.data(), z.data(), q.data(), n, img == 1, P[i].data(), &ref[12 * i],
                             &ref[12 * i + 3]);
  auto error = [&](double theta, int min_expand = 40) {
    const PointSourceTree tree(x.data(), y.data(), z.data(), q.data(), n, {}, theta, min_expand);
    double eu = 0.0, ru = 0.0, eg = 0.0, rg = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      double u[3] = {0, 0, 0}, g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      tree.add(P[i].data(), false, u, g);
      tree.add(P[i].data(), true, u, g);
      if (!far[i]) continue;
      for (int a = 0; a < 3; ++a) {
        eu += std::pow(u[a] - ref[12 * i + a], 2);
        ru += std::pow(ref[12 * i + a], 2);
      }
      for (int a = 0; a < 9; ++a) {
        eg += std::pow(g[a] - ref[12 * i + 3 + a], 2);
        rg += std::pow(ref[12 * i + 3 + a], 2);
      }
    }
    return std::array<double, 2>{std::sqrt(eu / ru), std::sqrt(eg / rg)};
  };
  const double th = PointSourceTree::kTheta;
  const auto e0 = error(0.0), eh = error(0.5 * th), e1 = error(th);
  const auto ed = error(th, PointSourceTree::kMinExpand);
  std::printf("point sources' treecode, %zu sources x 2, %zu targets, rms relative error velocity / gradient at the %zu "
              "targets 1 m or more away: default (theta %.2f, clusters above %d sources): %.2e / %.2e (limit 1e-4); "
              "clusters above 40 sources: theta 0: %.2e / %.2e (limit 1e-13), theta %.3f: %.2e / %.2e, theta %.3f: "
              "%.2e / %.2e (ratio %.1f / %.1f, limit >= 20)\n",
              n, m, static_cast<std::size_t>(std::count(far.begin(), far.end(), true)), th,
              PointSourceTree::kMinExpand, ed[0], ed[1], e0[0], e0[1], 0.5 * th, eh[0], eh[1], th, e1[0], e1[1],
              e1[0] / eh[0], e1[1] / eh[1]);
  CHECK(e0[0] <= 1e-13);
  CHECK(e0[1] <= 1e-13);
  CHECK(ed[0] <= 1e-4);
  CHECK(ed[1] <= 1e-4);
  CHECK(e1[0] >= 20.0 * eh[0]);
  CHECK(e1[1] >= 20.0 * eh[1]);
}

TEST_CASE("the free wake rows' potential with shared node distances equals its panel-by-panel twin", "[unit]") {
  // wake_rows_potential against wake_panel_potential summed panel by panel in the same order, on
  // a wavy, sheared wake sheet behind a wing (some strengths zero), at points on and around the
  // wing and in the sheet's plane, with and without the image and the far field; entry by entry,
  // limit 1e-13 relative (the same arithmetic but for the vector atan2 of wake_rows_potential,
  // a few ulp from the scalar one: measured 1.5e-15)
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const int rows = 9, ns = 7;
  std::vector<Vec3> nodes;
  for (int r = 0; r <= rows; ++r)
    for (int j = 0; j <= ns; ++j)
      nodes.push_back(Vec3(1.0 + 0.15 * r, 0.1 + 0.5 * j + 0.02 * r, 0.03 * std::sin(0.7 * r + 0.3 * j) + 1e-3 * U(rng)));
  std::vector<double> mu(static_cast<std::size_t>(rows * ns));
  for (double& m : mu) m = U(rng) > -0.6 ? U(rng) : 0.0;
  std::vector<Vec3> pts;
  for (int q = 0; q < 200; ++q) pts.push_back(Vec3(0.5 + 1.5 * U(rng), 1.8 + 2.2 * U(rng), 0.5 * U(rng) * std::fabs(U(rng))));
  pts.push_back(nodes[5]);
  for (const bool sym : {true, false})
    for (const double far : {0.0, 5.0}) {
      Eigen::VectorXd r0 = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(pts.size()), 0.25), r1 = r0;
      for (std::size_t i = 0; i < pts.size(); ++i)
        for (int r = 0; r < rows; ++r)
          for (int j = 0; j < ns; ++j) {
            const double m = mu[static_cast<std::size_t>(r * ns + j)];
            if (m == 0.0) continue;
            const auto N = [&](int rr, int jj) { return nodes[static_cast<std::size_t>(rr * (ns + 1) + jj)]; };
            r0[static_cast<Eigen::Index>(i)] -=
                m * panel_detail::wake_panel_potential(pts[i], N(r, j), N(r, j + 1), N(r + 1, j), N(r + 1, j + 1), sym, far);
          }
      panel_detail::wake_rows_potential(pts, nodes, rows, ns, mu, sym, far, r1);
      const double d = ((r1 - r0).array().abs() / (r0.array().abs() + 1e-300)).maxCoeff();
      std::printf("free wake rows' potential (%s, far field %.0f diameters, %zu points x %d panels): largest "
                  "relative difference %.2e (limit 1e-13)\n", sym ? "mirror image" : "no mirror", far, pts.size(),
                  rows * ns, d);
      CHECK(r1.allFinite());
      CHECK(d <= 1e-13);
    }
}
