// The fast multipole method against direct summation (VALIDATION.md A7), its convergence with the
// expansion order, the segment kernel's analytic gradient, thread-count independence, and the
// case options that choose and check it.
#include "cli_util.hpp"
#include "swirl/aero/fmm.hpp"
#include "swirl/aero/induced.hpp"
#include "swirl/aero/kernels.hpp"
#include "fmm_tree.hpp"  // the trees themselves (aero/src)

#include <catch2/catch.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

using namespace swirl::aero;

namespace {

// Particles with a fixed seed: uniform in the unit cube (the hardest case for a multipole method)
// or on a wavy sheet 4 x 1 m (a wake). Strengths of order h^2 in random directions, cores
// 1.5 h (the overlap of a vortex-particle wake) times (1 + spread U(-1, 1)).
struct Cloud {
  std::vector<double> x, y, z, ax, ay, az, s;
  Cloud(std::size_t n, bool sheet, double spread, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(0.0, 1.0), A(-1.0, 1.0);
    const double h = sheet ? 2.0 / std::sqrt(double(n)) : 1.0 / std::cbrt(double(n));
    for (std::size_t i = 0; i < n; ++i) {
      if (sheet) {
        x.push_back(4.0 * U(rng));
        y.push_back(U(rng));
        z.push_back(0.05 * std::sin(1.5 * x.back()) + 1e-3 * A(rng));
      } else {
        x.push_back(U(rng));
        y.push_back(U(rng));
        z.push_back(U(rng));
      }
      ax.push_back(h * h * A(rng));
      ay.push_back(h * h * A(rng));
      az.push_back(h * h * A(rng));
      s.push_back(1.5 * h * (1.0 + spread * A(rng)));
    }
  }
  ParticleSpan span() const { return ParticleSpan{x, y, z, ax, ay, az, s}; }
};

struct Errors {
  double vel = 0.0, grad = 0.0;  // rms relative: sqrt(sum |d|^2 / sum |ref|^2)
};

// The fast evaluator at every particle, direct summation at `samples` of them.
Errors fast_vs_direct(const Cloud& c, bool mirror, std::size_t samples, const FmmOptions& o,
                      FmmStats* stats = nullptr, const SegmentSpan* segments = nullptr) {
  const std::size_t n = c.x.size();
  SourceSpan S;
  S.particles = c.span();
  if (segments) S.segments = *segments;
  S.mirror_y = mirror;
  std::vector<double> u(n), v(n), w(n), g(9 * n);
  const FmmEvaluator fmm(o);
  fmm.evaluate(S, TargetSpan{c.x, c.y, c.z, u, v, w, g});
  if (stats) *stats = fmm.stats();
  const std::size_t k = std::min(samples, n);
  std::vector<double> x(k), y(k), z(k), ud(k), vd(k), wd(k), gd(9 * k);
  std::vector<std::size_t> idx(k);
  for (std::size_t q = 0; q < k; ++q) {
    idx[q] = q * n / k;
    x[q] = c.x[idx[q]];
    y[q] = c.y[idx[q]];
    z[q] = c.z[idx[q]];
  }
  DirectEvaluator().evaluate(S, TargetSpan{x, y, z, ud, vd, wd, gd});
  double e2 = 0, r2 = 0, ge2 = 0, gr2 = 0;
  for (std::size_t q = 0; q < k; ++q) {
    const std::size_t i = idx[q];
    e2 += std::pow(u[i] - ud[q], 2) + std::pow(v[i] - vd[q], 2) + std::pow(w[i] - wd[q], 2);
    r2 += ud[q] * ud[q] + vd[q] * vd[q] + wd[q] * wd[q];
    for (int r = 0; r < 9; ++r) {
      ge2 += std::pow(g[9 * i + r] - gd[9 * q + r], 2);
      gr2 += gd[9 * q + r] * gd[9 * q + r];
    }
  }
  return Errors{std::sqrt(e2 / r2), std::sqrt(ge2 / gr2)};
}

}  // namespace

TEST_CASE("A7: fast multipole method against direct summation, 1e4 and 1e5 random particles, "
          "default order: rms relative velocity error <= 1e-4", "[validation]") {
  const FmmOptions def;
  // second: every other particle's core times this factor (two wakes shed with their own cores,
  // a wing's and a rotor's: one tree per core, fmm_evaluator.cpp)
  struct Row { std::size_t n; bool sheet; double spread; bool mirror; const char* what; double second = 0.0; };
  const Row rows[] = {
      {10000, false, 0.0, false, "cube, one core"},
      {100000, false, 0.0, false, "cube, one core"},
      {100000, false, 0.01, false, "cube, cores +-1 %"},
      {10000, false, 0.2, false, "cube, cores +-20 %"},
      {10000, true, 0.0, true, "sheet with its mirror image"},
      {100000, true, 0.0, false, "sheet, one core"},
      {100000, true, 0.0, true, "sheet, two cores 1 : 1.6, mirror", 1.6},
      {30000, false, 0.0, false, "cube, two cores 1 : 1.6", 1.6},
  };
  std::printf("A7 (order %d, theta %.2f, leaf %d; reference: direct summation, limit 1e-4)\n",
              def.order, def.theta, def.leaf_size);
  for (const Row& r : rows) {
    Cloud c(r.n, r.sheet, r.spread, 20261212u + static_cast<unsigned>(r.n));
    if (r.second > 0.0)
      for (std::size_t i = 1; i < r.n; i += 2) c.s[i] *= r.second;
    FmmStats st;
    const Errors e = fast_vs_direct(c, r.mirror, 2000, def, &st);
    std::printf("  N = %6zu %-34s velocity rms rel %.2e, gradient rms rel %.2e (%zu M2L, %zu core group%s, "
                "%.0f direct interactions a target%s)\n", r.n, r.what, e.vel, e.grad, st.m2l, st.core_groups,
                st.core_groups == 1 ? "" : "s", st.p2p_interactions / double(r.mirror ? 2 * r.n : r.n),
                st.direct ? ", direct chosen" : "");
    if (r.second > 0.0) CHECK(st.core_groups == 2);
    // cores that differ by 20 % keep the far field out of reach (its one core would be wrong):
    // the cost model then sums directly, which is right; every other row must use the FMM
    if (r.spread < 0.1) CHECK(!st.direct);
    CHECK(e.vel <= 1e-4);
    // the stretching term uses the gradient: our own limit, ten times the velocity's
    CHECK(e.grad <= 1e-3);
  }
}

TEST_CASE("A7 with segments: a lattice of vortex rings ahead of a particle sheet, the segments "
          "carried by the FMM as Gauss points, against direct summation", "[validation]") {
  // the sheet (4 x 1 m, its mirror image) and, at -1 < x < 0, a 16 x 48 lattice of rings on the
  // same wavy surface, cores as the particles'; targets: the particles and 3000 points scattered
  // over the lattice and just off it (the collocation points and shed particles of a wing)
  // the last row: the segments with a guard core (a lattice's, 1e-6 of the chord) beside the
  // particles' cores, so they get a tree of their own
  // and a row whose particles have two cores (every other one 1.6 times): the Gauss points join
  // the group of their own core, the other group has a tree of its own
  struct Row { std::size_t n; bool guard; bool two_cores = false; };
  for (const Row row : {Row{30000u, false}, Row{100000u, false}, Row{30000u, true}, Row{30000u, false, true}}) {
    const std::size_t n = row.n;
    Cloud c(n, true, 0.0, 4242u + static_cast<unsigned>(n));
    if (row.two_cores)
      for (std::size_t i = 1; i < n; i += 2) c.s[i] *= 1.6;
    const double eps = row.guard ? 1e-6 : c.s[0];
    std::mt19937_64 rng(7u);
    std::uniform_real_distribution<double> U(0.0, 1.0), A(-1.0, 1.0);
    for (int k = 0; k < 3000; ++k) {
      c.x.push_back(-U(rng));
      c.y.push_back(U(rng));
      c.z.push_back(0.05 * std::sin(1.5 * c.x.back()) + 0.02 * A(rng));
      c.ax.push_back(0.0); c.ay.push_back(0.0); c.az.push_back(0.0); c.s.push_back(eps);
    }
    std::vector<double> sax, say, saz, sbx, sby, sbz, sg;
    const int nc = 16, nsp = 48;
    auto surf = [](double x, double y, double* p) { p[0] = x; p[1] = y; p[2] = 0.05 * std::sin(1.5 * x); };
    for (int i = 0; i <= nc; ++i)
      for (int j = 0; j <= nsp; ++j) {
        const double x0 = -1.0 + double(i) / nc, y0 = double(j) / nsp;
        double a[3], b[3];
        if (j < nsp) {  // spanwise edge
          surf(x0, y0, a);
          surf(x0, y0 + 1.0 / nsp, b);
          sax.push_back(a[0]); say.push_back(a[1]); saz.push_back(a[2]);
          sbx.push_back(b[0]); sby.push_back(b[1]); sbz.push_back(b[2]);
          sg.push_back(0.02 * A(rng));
        }
        if (i < nc) {  // chordwise edge
          surf(x0, y0, a);
          surf(x0 + 1.0 / nc, y0, b);
          sax.push_back(a[0]); say.push_back(a[1]); saz.push_back(a[2]);
          sbx.push_back(b[0]); sby.push_back(b[1]); sbz.push_back(b[2]);
          sg.push_back(0.02 * A(rng));
        }
      }
    const SegmentSpan seg{sax, say, saz, sbx, sby, sbz, sg, eps};
    FmmStats st;
    const Errors e = fast_vs_direct(c, true, 3000, FmmOptions{}, &st, &seg);
    std::printf("  N = %6zu particles (%zu core group%s) + %zu segments, core %.2g m (%zu Gauss points%s, %zu near "
                "pairs, %.3f s of %.3f s): velocity rms rel %.2e, gradient %.2e (limits 1e-4, 1e-3)\n",
                n, st.core_groups, st.core_groups == 1 ? "" : "s", sg.size(), eps, st.segment_points,
                st.segment_tree ? " in their own tree" : "", st.near_pairs, st.near_s, st.evaluate_s, e.vel, e.grad);
    CHECK(st.core_groups == (row.two_cores ? 2u : 1u));
    CHECK(!st.direct);
    CHECK(st.segment_tree == row.guard);
    CHECK(st.segment_points == 3 * sg.size());
    CHECK(st.near_pairs > 0);
    CHECK(e.vel <= 1e-4);
    CHECK(e.grad <= 1e-3);
  }
}

TEST_CASE("fmm: the error falls with the expansion order (the expansions converge)", "[unit]") {
  // Each two orders must cut the error at least threefold, and order 14 reach 1e-6. (The cost
  // model decides which leaf pairs are expanded: since the translations became cheaper (SIMD
  // batches), order 12 expands more pairs and gives 1.6e-6 where it gave 8e-7 before.)
  const Cloud c(20000, false, 0.0, 7u);
  double prev = 1.0;
  for (int p : {4, 6, 8, 10, 12, 14}) {
    FmmOptions o;
    o.order = p;
    FmmStats st;
    const Errors e = fast_vs_direct(c, false, 500, o, &st);
    std::printf("order %2d: velocity rms rel %.2e, gradient %.2e (%zu M2L; %.1f times below the previous order's, "
                "limit 3)\n", p, e.vel, e.grad, st.m2l, prev / e.vel);
    REQUIRE(st.m2l > 0);
    if (p > 4) CHECK(e.vel * 3 < prev);
    prev = e.vel;
  }
  CHECK(prev < 1e-6);  // order 14
}

TEST_CASE("fmm: bit-identical for the same thread count, independent of it, mirror and segments "
          "included", "[regression]") {
  const Cloud c(30000, true, 0.1, 99u);
  std::vector<double> sax, say, saz, sbx, sby, sbz, sg;
  // 10 rows of 100 segments at 60 000 targets (with the images): enough for the Gauss points in
  // their own tree too (with fewer, the cost model sums them directly)
  for (int r = 0; r < 10; ++r)
    for (int k = 0; k < 100; ++k) {
      sax.push_back(0.02 * k); say.push_back(0.3 + 0.05 * r); saz.push_back(0.0);
      sbx.push_back(0.02 * k + 0.02); sby.push_back(0.31 + 0.05 * r); sbz.push_back(0.01);
      sg.push_back(0.1 * std::sin(k + 7 * r));
    }
  double s2 = 0.0;
  for (double s : c.s) s2 += s * s;
  s2 /= static_cast<double>(c.s.size());
  const std::size_t n = c.x.size();
  // the segments' core: 0.02 m (a tree of their own: the particles' cores differ) and the
  // particles' rms core (they share the particles' tree)
  for (const double eps : {0.02, std::sqrt(s2)}) {
    SourceSpan S;
    S.particles = c.span();
    S.segments = SegmentSpan{sax, say, saz, sbx, sby, sbz, sg, eps};
    S.mirror_y = true;
    FmmStats st;
    auto run = [&](int threads) {
      const int saved = omp_get_max_threads();
      omp_set_num_threads(threads);
      std::vector<double> u(n), v(n), w(n), g(9 * n);
      const FmmEvaluator f;
      f.evaluate(S, TargetSpan{c.x, c.y, c.z, u, v, w, g});
      st = f.stats();
      omp_set_num_threads(saved);
      u.insert(u.end(), v.begin(), v.end());
      u.insert(u.end(), w.begin(), w.end());
      u.insert(u.end(), g.begin(), g.end());
      return u;
    };
    const auto a = run(2), b = run(2), one = run(1);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != one[i];
    std::printf("segment core %.4f m (%zu Gauss points%s): 2 threads twice: %s; 1 thread against 2: %zu of %zu "
                "values differ\n", eps, st.segment_points, st.segment_tree ? ", own tree" : ", with the particles",
                a == b ? "bit-identical" : "DIFFERENT", differ, a.size());
    CHECK(st.segment_points == 3000);
    CHECK(st.segment_tree == (eps == 0.02));
    CHECK(a == b);
    CHECK(differ == 0);
  }
}

TEST_CASE("fmm: few particles are summed directly (the cost model) and equal direct to 1e-12",
          "[regression]") {
  const Cloud c(800, false, 0.3, 5u);
  SourceSpan S;
  S.particles = c.span();
  const std::size_t n = c.x.size();
  std::vector<double> u1(n), v1(n), w1(n), g1(9 * n), u2(n), v2(n), w2(n), g2(9 * n);
  const FmmEvaluator f;
  f.evaluate(S, TargetSpan{c.x, c.y, c.z, u1, v1, w1, g1});
  DirectEvaluator().evaluate(S, TargetSpan{c.x, c.y, c.z, u2, v2, w2, g2});
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    worst = std::max({worst, std::fabs(u1[i] - u2[i]), std::fabs(v1[i] - v2[i]), std::fabs(w1[i] - w2[i])});
    scale = std::max({scale, std::fabs(u2[i]), std::fabs(v2[i]), std::fabs(w2[i])});
  }
  std::printf("800 particles: direct chosen %d, largest difference %.2e of %.2e\n", f.stats().direct, worst, scale);
  CHECK(f.stats().direct);
  CHECK(worst <= 1e-12 * scale);
}

TEST_CASE("fmm: a cluster of particles one ulp apart stays a leaf when halved (its midpoint rounds onto an end)",
          "[regression]") {
  // x takes two neighbouring doubles, whose midpoint rounds up to the larger: a split at the
  // middle would put every particle on one side, the same range again, without end. The tree
  // halves this line of 400 points when leaves of 100 fit it four times (thirds at the default
  // 96: 400 / 96 leaves round up to 6, and thirds keep the two ends apart: two leaves)
  const double lo = 1.0 + std::ldexp(1.0, -52), hi = std::nextafter(lo, 2.0);
  REQUIRE(0.5 * (lo + hi) == hi);
  // 400 such particles, alone and inside a cloud of 6000 (strengths 1/20 of the cloud's); beside
  // the second, the same 400 spread over 0.1 mm, which the tree splits as usual. A cluster of
  // (nearly) coincident targets takes translations up to the acceptance limit from every side, so
  // its error is well above the cloud's own (1.8e-5 without it); the test asks that the
  // coincident cluster be as accurate as the spread one (within 50 %: two different trees)
  auto with_cluster = [&](std::size_t cloud, bool spread) {
    Cloud c(cloud, false, 0.0, 12u);
    const double h = cloud ? 1.0 / std::cbrt(double(cloud)) : 0.05;
    std::mt19937_64 rng(11u);
    std::uniform_real_distribution<double> U(0.0, 1.0), A(-1.0, 1.0);
    for (int i = 0; i < 400; ++i) {
      c.x.push_back(spread ? lo - 1e-4 * U(rng) : (i % 2 ? hi : lo));
      c.y.push_back(0.5);
      c.z.push_back(0.5);
      c.ax.push_back(0.05 * h * h * A(rng));
      c.ay.push_back(0.05 * h * h * A(rng));
      c.az.push_back(0.05 * h * h * A(rng));
      c.s.push_back(1.5 * h);
    }
    return c;
  };
  FmmStats st;
  FmmOptions halves;
  halves.leaf_size = 100;
  const Errors alone = fast_vs_direct(with_cluster(0, false), false, 400, halves, &st);
  std::printf("400 particles one ulp apart, leaves of 100: %zu source cluster(s), direct chosen %d, rms error %.2e (limit 1e-12)\n",
              st.source_clusters, st.direct, alone.vel);
  CHECK(st.source_clusters == 1);  // the root is the leaf
  CHECK(alone.vel <= 1e-12);
  const Errors thirds = fast_vs_direct(with_cluster(0, false), false, 400, FmmOptions{}, &st);
  std::printf("the same, leaves of 96: %zu source cluster(s), rms error %.2e (limit 1e-12)\n", st.source_clusters,
              thirds.vel);
  CHECK(st.source_clusters == 3);  // the root and its two ends
  CHECK(thirds.vel <= 1e-12);
  const Errors tight = fast_vs_direct(with_cluster(6000, false), false, 800, FmmOptions{}, &st);
  CHECK(!st.direct);
  const Errors spread = fast_vs_direct(with_cluster(6000, true), false, 800, FmmOptions{});
  std::printf("in a cloud of 6000: rms error %.2e / %.2e (velocity / gradient); spread over 0.1 mm "
              "%.2e / %.2e (limit: 1.5 times these)\n",
              tight.vel, tight.grad, spread.vel, spread.grad);
  CHECK(tight.vel <= 1.5 * spread.vel);
  CHECK(tight.grad <= 1.5 * spread.grad);
}

TEST_CASE("fmm trees: the leaves of a uniform cloud are near cubes (squares on a plane) at any size",
          "[unit]") {
  // Halves alone give 2:1:1 rods at 1e5 and 1e6 points in a cube (about 2^11 and 2^14 leaves) and
  // mostly 2:1 rectangles at 1e5 on a 4 x 1 plane; with thirds where they fit, the leaves of 96
  // come out close to the 12^3 and 24^3 cells of the cube (1693 and 13866 leaves) and to squares
  // on the plane. The measure: each leaf's
  // tight box, longest side over shortest (over the middle one on the plane), averaged over the
  // leaves; 1 for cubes, 2 for the rods. Limit 1.2 (measured 1.06 / 1.04 / 1.05; with halves alone
  // 2.00 / 2.00 / 1.69).
  auto mean_aspect = [](std::size_t n, bool plane) {
    std::mt19937_64 rng(5u);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::vector<double> x(n), y(n), z(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = (plane ? 4.0 : 1.0) * U(rng);
      y[i] = U(rng);
      z[i] = plane ? 0.0 : U(rng);
    }
    const fmm_detail::Clusters T = fmm_detail::build_clusters(fmm_detail::Points{x, y, z}, 96);
    double sum = 0.0;
    std::size_t leaves = 0, largest = 0;
    for (const fmm_detail::Cluster& c : T.cl) {
      if (!c.leaf()) continue;
      double side[3] = {c.hi[0] - c.lo[0], c.hi[1] - c.lo[1], c.hi[2] - c.lo[2]};
      std::sort(side, side + 3);
      sum += side[2] / (plane ? side[1] : side[0]);
      ++leaves;
      largest = std::max<std::size_t>(largest, c.size());
    }
    const double a = sum / static_cast<double>(leaves);
    std::printf("%7zu points %s: %zu leaves (%.1f points each, at most %zu), mean aspect %.3f (limit 1.2)\n", n,
                plane ? "on a 4 x 1 plane" : "in a cube", leaves, static_cast<double>(n) / static_cast<double>(leaves),
                largest, a);
    CHECK(largest <= 96);
    return a;
  };
  CHECK(mean_aspect(100000, false) <= 1.2);
  CHECK(mean_aspect(1000000, false) <= 1.2);
  CHECK(mean_aspect(100000, true) <= 1.2);
}

TEST_CASE("P2P kernel with eight targets in the SIMD lanes equals the one-target kernel (its twin) "
          "to 1e-12", "[unit]") {
  // 1000 particles with cores varied by 30 %; eight targets: inside the cloud, one on a particle,
  // one far away, and padding lanes that repeat a target
  const Cloud c(1000, false, 0.3, 11u);
  constexpr int B = kernels::kTargetLanes;
  const double tx[B] = {0.5, c.x[17], 0.1, 3.0, 0.9, 0.5, 0.5, 0.5};
  const double ty[B] = {0.5, c.y[17], 0.9, -2.0, 0.2, 0.5, 0.5, 0.5};
  const double tz[B] = {0.5, c.z[17], 0.3, 4.0, 0.7, 0.5, 0.5, 0.5};
  for (bool grad : {false, true}) {
    double u[3 * B] = {}, g[9 * B] = {};
    kernels::particles_lanes(tx, ty, tz, c.x.data(), c.y.data(), c.z.data(), c.ax.data(), c.ay.data(),
                             c.az.data(), c.s.data(), c.x.size(), u, grad ? g : nullptr);
    double worst = 0.0, scale = 0.0, gworst = 0.0, gscale = 0.0;
    for (int l = 0; l < B; ++l) {
      const double P[3] = {tx[l], ty[l], tz[l]};
      double ur[3] = {0, 0, 0}, gr[9] = {};
      kernels::particles(c.x.data(), c.y.data(), c.z.data(), c.ax.data(), c.ay.data(), c.az.data(),
                         c.s.data(), c.x.size(), false, P, ur, grad ? gr : nullptr);
      for (int r = 0; r < 3; ++r) {
        worst = std::max(worst, std::fabs(u[r * B + l] - ur[r]));
        scale = std::max(scale, std::fabs(ur[r]));
      }
      for (int r = 0; r < 9; ++r) {
        gworst = std::max(gworst, std::fabs(g[r * B + l] - gr[r]));
        gscale = std::max(gscale, std::fabs(gr[r]));
      }
    }
    std::printf("lanes kernel (gradient %d): velocity %.2e of %.2e, gradient %.2e of %.2e (limit 1e-12)\n",
                grad, worst, scale, gworst, gscale);
    CHECK(worst <= 1e-12 * scale);
    if (grad) CHECK(gworst <= 1e-12 * gscale);
    if (!grad) CHECK(gworst == 0.0);
  }
}

TEST_CASE("fmm: a source tree kept from an earlier evaluation gives what a fresh evaluator gives, "
          "and changed particles are not mistaken for it", "[unit]") {
  // two core groups (a wing's and a rotor's wake), evaluated at two target sets in turn with one
  // evaluator, then with one particle's strength changed; each result against a fresh evaluator
  Cloud c(20000, true, 0.0, 99u);
  for (std::size_t i = 1; i < c.x.size(); i += 2) c.s[i] *= 1.6;
  std::mt19937_64 rng(3u);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const std::size_t nq = 3000;
  std::vector<double> qx(nq), qy(nq), qz(nq);
  for (std::size_t i = 0; i < nq; ++i) {
    qx[i] = 4.0 * U(rng);
    qy[i] = U(rng);
    qz[i] = 0.1 * U(rng);
  }
  const FmmEvaluator kept;
  auto run = [&](const FmmEvaluator& f, bool at_particles, std::vector<double>& u) {
    SourceSpan S;
    S.particles = c.span();
    const std::vector<double>& x = at_particles ? c.x : qx;
    const std::vector<double>& y = at_particles ? c.y : qy;
    const std::vector<double>& z = at_particles ? c.z : qz;
    const std::size_t n = x.size();
    std::vector<double> v(n), w(n), g(9 * n);
    u.assign(n, 0.0);
    f.evaluate(S, TargetSpan{x, y, z, u, v, w, g});
    for (std::size_t i = 0; i < n; ++i) u[i] += 1e3 * v[i] + 1e6 * w[i] + g[9 * i + 4];  // all in one number
    return f.stats();
  };
  std::vector<double> a, b;
  const FmmStats s1 = run(kept, false, a);
  const FmmStats s2 = run(kept, true, a);
  run(FmmEvaluator(), true, b);
  std::printf("first evaluation: %zu core groups, %zu source trees reused; second: %zu reused\n",
              s1.core_groups, s1.source_trees_reused, s2.source_trees_reused);
  CHECK(s1.core_groups == 2);
  CHECK(s1.source_trees_reused == 0);
  CHECK(s2.source_trees_reused == 2);
  CHECK(a == b);  // bit-identical
  c.ax[777] += 1e-9;  // one strength changed by a little
  const FmmStats s3 = run(kept, false, a);
  run(FmmEvaluator(), false, b);
  std::printf("after one strength changed: %zu source trees reused (the unchanged group's)\n", s3.source_trees_reused);
  CHECK(s3.source_trees_reused == 1);  // particle 777 is in one group only
  CHECK(a == b);
}

TEST_CASE("fmm: bad settings are refused", "[unit]") {
  FmmOptions o;
  o.order = 1;
  CHECK_THROWS_AS(FmmEvaluator(o), std::invalid_argument);
  o = FmmOptions{};
  o.theta = 1.0;
  CHECK_THROWS_AS(FmmEvaluator(o), std::invalid_argument);
}

TEST_CASE("segment kernel: the analytic gradient equals central differences", "[unit]") {
  const double A[3] = {0.1, -0.2, 0.05}, B[3] = {0.7, 0.3, -0.1};
  const double ax[] = {A[0]}, ay[] = {A[1]}, az[] = {A[2]}, bx[] = {B[0]}, by[] = {B[1]}, bz[] = {B[2]};
  const double gam[] = {1.3};
  double worst = 0, scale = 0;
  // beside the middle, in the core, on the extension beyond B (both ends on one side of the foot)
  // and before A (the other side)
  const double Ps[][3] = {{0.35, 0.4, 0.2}, {0.41, 0.06, -0.02}, {1.3, 0.82, -0.25}, {-0.5, -0.6, 0.3}};
  for (bool mirror : {false, true})
    for (double eps : {0.0, 0.05})
      for (const auto& P : Ps) {
      double u[3] = {0, 0, 0}, g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      kernels::segments(ax, ay, az, bx, by, bz, gam, 1, eps, mirror, P, u, g);
      for (int j = 0; j < 3; ++j) {
        const double h = 1e-6;
        double qp[3] = {P[0], P[1], P[2]}, qm[3] = {P[0], P[1], P[2]};
        qp[j] += h;
        qm[j] -= h;
        double up[3] = {0, 0, 0}, um[3] = {0, 0, 0};
        kernels::segments(ax, ay, az, bx, by, bz, gam, 1, eps, mirror, qp, up, nullptr);
        kernels::segments(ax, ay, az, bx, by, bz, gam, 1, eps, mirror, qm, um, nullptr);
        for (int i = 0; i < 3; ++i) {
          const double fd = (up[i] - um[i]) / (2 * h);
          worst = std::max(worst, std::fabs(fd - g[3 * i + j]));
          scale = std::max(scale, std::fabs(fd));
        }
      }
    }
  std::printf("segment gradient: max |analytic - central difference| = %.2e (scale %.2e)\n", worst, scale);
  CHECK(worst < 1e-6 * scale);
}

TEST_CASE("segment kernel: the particles' kernel integrated along the segment, against a line of "
          "40 000 particles", "[unit]") {
  // the midpoint rule with N particles of strength Gamma (B - A)/N, core eps: error O(1/N^2)
  const double A[3] = {0.1, -0.2, 0.05}, B[3] = {0.7, 0.3, -0.1}, gam = 1.3;
  const double ax[] = {A[0]}, ay[] = {A[1]}, az[] = {A[2]}, bx[] = {B[0]}, by[] = {B[1]}, bz[] = {B[2]};
  const double gm[] = {gam};
  const int N = 40000;
  // targets: beside the middle, in the core, near an end, on the extension just off the axis,
  // far away (where the closed form's brackets would cancel without the rewriting)
  const double T[][3] = {{0.35, 0.4, 0.2}, {0.41, 0.06, -0.02}, {0.12, -0.17, 0.09},
                         {1.3, 0.82, -0.25}, {-3.0, 2.0, 5.0}, {60.1, 50.3, -14.9},
                         // 1000 lengths along the axis beyond B, 0.04 m off it: both ends on one
                         // side, where B minus A would lose 3.7e-10 and more to cancellation
                         {0.1 + 1000 * 0.6 + 0.03, -0.2 + 1000 * 0.5 - 0.02, 0.05 - 1000 * 0.15 + 0.01}};
  double worst = 0.0, worst_far = 0.0;
  for (double eps : {0.0, 0.02, 0.3})
    for (const auto& P : T) {
      double u[3] = {0, 0, 0}, q[3] = {0, 0, 0};
      kernels::segments(ax, ay, az, bx, by, bz, gm, 1, eps, false, P, u, nullptr);
      for (int k = 0; k < N; ++k) {
        const double f = (k + 0.5) / N;
        const double X[3] = {A[0] + f * (B[0] - A[0]), A[1] + f * (B[1] - A[1]), A[2] + f * (B[2] - A[2])};
        const double al[3] = {gam * (B[0] - A[0]) / N, gam * (B[1] - A[1]) / N, gam * (B[2] - A[2]) / N};
        if (eps > 0)
          particle_velocity(P, X, al, eps, q, nullptr);
        else {  // the singular law
          const double r[3] = {P[0] - X[0], P[1] - X[1], P[2] - X[2]};
          const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2], f3 = 0.25 / std::numbers::pi / (r2 * std::sqrt(r2));
          q[0] += f3 * (al[1] * r[2] - al[2] * r[1]);
          q[1] += f3 * (al[2] * r[0] - al[0] * r[2]);
          q[2] += f3 * (al[0] * r[1] - al[1] * r[0]);
        }
      }
      const double e = std::hypot(u[0] - q[0], u[1] - q[1], u[2] - q[2]) / std::hypot(q[0], q[1], q[2]);
      std::printf("eps %.2f, P (%6.2f %6.2f %6.2f): |u| %.9e, particles %.9e, relative difference %.1e\n", eps,
                  P[0], P[1], P[2], std::hypot(u[0], u[1], u[2]), std::hypot(q[0], q[1], q[2]), e);
      worst = std::max(worst, e);
      // far targets (100 lengths and more): the midpoint rule's error falls as (L / N d)^2; on the
      // axis the reference's own cross products, alpha x r at an angle of 5e-5, keep ~1e-12
      if (std::hypot(P[0] - A[0], P[1] - A[1], P[2] - A[2]) > 50.0) worst_far = std::max(worst_far, e);
    }
  std::printf("largest relative difference %.2e (limit 1e-8: the midpoint rule's error), %.2e at the far "
              "targets (limit 1e-10; the brackets as B minus A give 4e-10 at 100 lengths)\n", worst, worst_far);
  CHECK(worst < 1e-8);
  CHECK(worst_far < 1e-10);
}

TEST_CASE("swirl run: --check-fast reports the sampled error, and the two summations give the "
          "same lift", "[regression]") {
  using namespace swirl_test;
  const auto dir = scratch("fmm_cli");
  const std::string base = quote(std::string(SWIRL_SOURCE_DIR) + "/examples/wing_ar8.yaml") +
                           " --set time.steps=150 -q --threads 2";
  const auto fast = run_swirl("run " + base + " --check-fast --out " + quote((dir / "fmm").string()), dir);
  REQUIRE(fast.code == 0);
  // quiet: nothing on stderr; the check is in run.json
  const std::string json = slurp(dir / "fmm" / "run.json");
  CHECK(json.find("\"rms_relative_error\"") != std::string::npos);
  const auto direct = run_swirl("run " + base + " --set wake.summation=direct --out " +
                                    quote((dir / "direct").string()), dir);
  REQUIRE(direct.code == 0);
  auto last_cl = [](const std::string& csv) {
    const auto end = csv.find_last_not_of('\n');
    const auto start = csv.rfind('\n', end) + 1;
    std::stringstream row(csv.substr(start, end - start + 1));
    std::string cell;
    for (int k = 0; k <= 10; ++k) std::getline(row, cell, ',');
    return std::stod(cell);
  };
  const double cl_f = last_cl(slurp(dir / "fmm" / "history.csv"));
  const double cl_d = last_cl(slurp(dir / "direct" / "history.csv"));
  std::printf("wing_ar8, 150 steps: C_L %.8f (fmm) against %.8f (direct): %.2e relative (limit 0.5 %%)\n",
              cl_f, cl_d, std::fabs(cl_f / cl_d - 1.0));
  CHECK(std::fabs(cl_f / cl_d - 1.0) < 0.005);
  const auto loud = run_swirl("run " + quote(std::string(SWIRL_SOURCE_DIR) + "/examples/wing_ar8.yaml") +
                                  " --set time.steps=40 --threads 2 --check-fast --out " +
                                  quote((dir / "loud").string()), dir);
  REQUIRE(loud.code == 0);
  CHECK(loud.err.find("fast summation check:") != std::string::npos);
}

TEST_CASE("fmm: more segment spans of other cores in one evaluation, against direct summation and "
          "against separate evaluations", "[unit]") {
  // A particle sheet whose cores come in two groups (every other one 1.6 times) and three lattices
  // of rings beside it: span A with the first group's core, span B with the second's (each joins
  // the tree of its own core) and span C with the first group's core again (that tree is taken:
  // C gets a tree of its own). Targets: the particles (the wake convection of a wing whose wake
  // holds a propeller's particles, with the propeller's lines in the same evaluation).
  const std::size_t n = 20000;
  Cloud c(n, true, 0.0, 99u);
  for (std::size_t i = 1; i < n; i += 2) c.s[i] *= 1.6;
  std::mt19937_64 rng(11u);
  std::uniform_real_distribution<double> A(-1.0, 1.0);
  struct Lattice {
    std::vector<double> ax, ay, az, bx, by, bz, g;
  };
  // a 12 x 24 lattice of rings over x0 < x < x0 + 1, 0 < y < 1, lifted by z0
  auto lattice = [&](double x0, double z0) {
    Lattice L;
    const int nc = 12, nsp = 24;
    for (int i = 0; i <= nc; ++i)
      for (int j = 0; j <= nsp; ++j) {
        const double x = x0 + double(i) / nc, y = double(j) / nsp;
        if (j < nsp) {
          L.ax.push_back(x); L.ay.push_back(y); L.az.push_back(z0);
          L.bx.push_back(x); L.by.push_back(y + 1.0 / nsp); L.bz.push_back(z0);
          L.g.push_back(0.02 * A(rng));
        }
        if (i < nc) {
          L.ax.push_back(x); L.ay.push_back(y); L.az.push_back(z0);
          L.bx.push_back(x + 1.0 / nc); L.by.push_back(y); L.bz.push_back(z0);
          L.g.push_back(0.02 * A(rng));
        }
      }
    return L;
  };
  const Lattice la = lattice(-1.0, 0.0), lb = lattice(0.5, 0.15), lc = lattice(2.0, -0.1);
  auto span_of = [](const Lattice& L, double eps) { return SegmentSpan{L.ax, L.ay, L.az, L.bx, L.by, L.bz, L.g, eps}; };
  const SegmentSpan a = span_of(la, c.s[0]), b = span_of(lb, c.s[1]), cc = span_of(lc, c.s[0]);
  const std::vector<SegmentSpan> more{b, cc};
  SourceSpan S;
  S.particles = c.span();
  S.segments = a;
  S.more_segments = more;
  S.mirror_y = true;
  std::vector<double> u(n), v(n), w(n), g(9 * n);
  const FmmEvaluator fmm;
  fmm.evaluate(S, TargetSpan{c.x, c.y, c.z, u, v, w, g});
  const FmmStats st = fmm.stats();
  // the same sum as three evaluations: the particles with A, then B alone, then C alone
  std::vector<double> us(n, 0.0), vs(n, 0.0), ws(n, 0.0), gs(9 * n, 0.0);
  for (int part = 0; part < 3; ++part) {
    SourceSpan P;
    P.mirror_y = true;
    if (part == 0) {
      P.particles = c.span();
      P.segments = a;
    } else {
      P.segments = part == 1 ? b : cc;
    }
    std::vector<double> u1(n), v1(n), w1(n), g1(9 * n);
    FmmEvaluator().evaluate(P, TargetSpan{c.x, c.y, c.z, u1, v1, w1, g1});
    for (std::size_t i = 0; i < n; ++i) {
      us[i] += u1[i]; vs[i] += v1[i]; ws[i] += w1[i];
    }
    for (std::size_t k = 0; k < 9 * n; ++k) gs[k] += g1[k];
  }
  // direct summation (and its scalar twin) at 400 of the particles
  const std::size_t k = 400;
  std::vector<double> x(k), y(k), z(k), ud(k), vd(k), wd(k), gd(9 * k), ur(k), vr(k), wr(k), gr(9 * k);
  for (std::size_t q = 0; q < k; ++q) {
    x[q] = c.x[q * n / k];
    y[q] = c.y[q * n / k];
    z[q] = c.z[q * n / k];
  }
  DirectEvaluator().evaluate(S, TargetSpan{x, y, z, ud, vd, wd, gd});
  ScalarReferenceEvaluator().evaluate(S, TargetSpan{x, y, z, ur, vr, wr, gr});
  double e2 = 0, r2 = 0, ge2 = 0, gr2 = 0, s2 = 0, sg2 = 0, t2 = 0;
  for (std::size_t q = 0; q < k; ++q) {
    const std::size_t i = q * n / k;
    e2 += std::pow(u[i] - ud[q], 2) + std::pow(v[i] - vd[q], 2) + std::pow(w[i] - wd[q], 2);
    s2 += std::pow(us[i] - ud[q], 2) + std::pow(vs[i] - vd[q], 2) + std::pow(ws[i] - wd[q], 2);
    t2 += std::pow(ur[q] - ud[q], 2) + std::pow(vr[q] - vd[q], 2) + std::pow(wr[q] - wd[q], 2);
    r2 += ud[q] * ud[q] + vd[q] * vd[q] + wd[q] * wd[q];
    for (int r = 0; r < 9; ++r) {
      ge2 += std::pow(g[9 * i + r] - gd[9 * q + r], 2);
      sg2 += std::pow(gs[9 * i + r] - gd[9 * q + r], 2);
      gr2 += gd[9 * q + r] * gd[9 * q + r];
    }
  }
  const double ev = std::sqrt(e2 / r2), eg = std::sqrt(ge2 / gr2), sv = std::sqrt(s2 / r2), svg = std::sqrt(sg2 / gr2);
  const double tv = std::sqrt(t2 / r2);
  std::printf("three spans in one evaluation (%zu core groups, %zu Gauss points, a tree of their own %d): velocity "
              "rms rel %.2e, gradient %.2e against direct (limits 1e-4, 1e-3); three evaluations %.2e, %.2e; "
              "direct against its scalar twin %.2e (limit 1e-12)\n",
              st.core_groups, st.segment_points, int(st.segment_tree), ev, eg, sv, svg, tv);
  CHECK(st.core_groups == 2u);
  CHECK(!st.direct);
  CHECK(st.segment_points == 3 * (a.size() + b.size() + cc.size()));
  CHECK(st.segment_tree);  // span C: its core's tree was A's
  CHECK(ev <= 1e-4);
  CHECK(eg <= 1e-3);
  CHECK(sv <= 1e-4);
  CHECK(svg <= 1e-3);
  CHECK(tv <= 1e-12);
  // without C, A and B each join the tree of their core: no tree of their own
  const std::vector<SegmentSpan> only_b{b};
  S.more_segments = only_b;
  const FmmEvaluator two;
  two.evaluate(S, TargetSpan{c.x, c.y, c.z, u, v, w, g});
  std::printf("  spans A and B alone: %zu Gauss points, a tree of their own %d\n", two.stats().segment_points,
              int(two.stats().segment_tree));
  CHECK(two.stats().segment_points == 3 * (a.size() + b.size()));
  CHECK(!two.stats().segment_tree);
}

TEST_CASE("fmm: a segment span rides in the tree as Gauss points from 1e6 segment-target pairs, its closed form "
          "below", "[unit]") {
  // 20000 particles in a sheet, their velocity at themselves, and a span of segments with the
  // particles' core beside them: 49 segments x 20000 targets (9.8e5 pairs) keep the closed form
  // (no Gauss points), 50 (1.0e6) ride as 3 Gauss points each; with the mirror image the targets
  // count twice, so 25 segments (1.0e6) ride too. Both ways within 1e-4 rms of direct summation.
  const Cloud c(20000, true, 0.0, 99u);
  std::mt19937_64 rng(3u);
  std::uniform_real_distribution<double> U(0.0, 1.0), A(-1.0, 1.0);
  std::vector<double> ax, ay, az, bx, by, bz, g;
  for (int k = 0; k < 50; ++k) {
    const double x0 = 4.0 * U(rng), y0 = U(rng);
    ax.push_back(x0); ay.push_back(y0); az.push_back(0.05);
    bx.push_back(x0 + 0.05); by.push_back(y0 + 0.02 * A(rng)); bz.push_back(0.05);
    g.push_back(1e-3 * A(rng));
  }
  struct Row { std::size_t segments; bool mirror; std::size_t points; };
  for (const Row r : {Row{49, false, 0}, Row{50, false, 150}, Row{24, true, 0}, Row{25, true, 75}}) {
    const std::span<const double> s_ax(ax.data(), r.segments), s_ay(ay.data(), r.segments), s_az(az.data(), r.segments),
        s_bx(bx.data(), r.segments), s_by(by.data(), r.segments), s_bz(bz.data(), r.segments), s_g(g.data(), r.segments);
    const SegmentSpan seg{s_ax, s_ay, s_az, s_bx, s_by, s_bz, s_g, c.s[0]};
    FmmStats st;
    const Errors e = fast_vs_direct(c, r.mirror, 2000, FmmOptions{}, &st, &seg);
    const double pairs = double(r.segments) * double(c.x.size()) * (r.mirror ? 2.0 : 1.0);
    std::printf("  %zu segments%s: %.3g pairs, %zu Gauss points (expected %zu), velocity rms rel %.2e, gradient %.2e "
                "(limits 1e-4, 1e-3)\n", r.segments, r.mirror ? " and their images" : "", pairs, st.segment_points,
                r.points, e.vel, e.grad);
    CHECK(!st.direct);
    CHECK(st.segment_points == r.points);
    CHECK(e.vel <= 1e-4);
    CHECK(e.grad <= 1e-3);
  }
}
