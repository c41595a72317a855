// FmmEvaluator::evaluate: the front end of the particles' FMM (fmm.hpp states the method). It
// turns one evaluation's sources into trees (one per core group of the particles; the segments'
// Gauss points with the group of their core, or in a tree of their own), runs the method on each
// (fmm_detail::fmm, fmm.cpp), adds the segments' closed forms in their near zones and the
// images' share, and samples the result against direct summation when asked.
#include "swirl/aero/fmm.hpp"

#include "fmm_expansions.hpp"
#include "fmm_inputs.hpp"
#include "fmm_method.hpp"
#include "fmm_tree.hpp"
#include "swirl/aero/kernels.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace swirl::aero {

FmmEvaluator::FmmEvaluator(FmmOptions o) : opt_(o), cache_(std::make_shared<FmmSourceCache>()) {
  if (opt_.order < 2 || opt_.order > 16)
    throw std::invalid_argument("fmm: order must be 2..16 (got " + std::to_string(opt_.order) + ")");
  if (!(opt_.theta > 0.0 && opt_.theta < 1.0)) throw std::invalid_argument("fmm: theta must be in (0, 1)");
  if (opt_.leaf_size < 1) throw std::invalid_argument("fmm: leaf_size must be positive");
}

FmmStats FmmEvaluator::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

namespace {

using fmm_detail::assign_parallel;
using fmm_detail::BigVector;
using fmm_detail::fmm;
using fmm_detail::Indices;
using fmm_detail::kept_tree_bytes;
using fmm_detail::seconds_since;

using fmm_detail::CoreGroup;
using fmm_detail::core_groups;
using fmm_detail::GroupParticles;
using fmm_detail::SegmentZones;
using fmm_detail::kGauss;
using fmm_detail::kGaussW;
using fmm_detail::kGaussX;
using fmm_detail::kSegmentPairs;

// the statistics of several trees of one evaluation: counts and times add up
void add_stats(FmmStats& a, const FmmStats& b, bool first) {
  if (first) {
    a = b;
    return;
  }
  a.source_clusters += b.source_clusters;
  a.target_clusters += b.target_clusters;
  a.m2l += b.m2l;
  a.p2p_pairs += b.p2p_pairs;
  a.p2p_interactions += b.p2p_interactions;
  a.source_depth = std::max(a.source_depth, b.source_depth);
  a.direct = a.direct && b.direct;
  a.bytes += b.bytes;
  a.build_s += b.build_s;
  a.upward_s += b.upward_s;
  a.downward_s += b.downward_s;
  a.leaves_s += b.leaves_s;
  a.source_trees_reused += b.source_trees_reused;
}

}  // namespace

void FmmEvaluator::evaluate(const SourceSpan& S, const TargetSpan& Tg) const {
  const std::size_t n = Tg.size();
  if (Tg.y.size() != n || Tg.z.size() != n || Tg.u.size() != n || Tg.v.size() != n ||
      Tg.w.size() != n || (!Tg.gradient.empty() && Tg.gradient.size() != 9 * n))
    throw std::logic_error("induced velocity: target arrays of different lengths");
  const auto t0 = std::chrono::steady_clock::now();
  const bool want_grad = !Tg.gradient.empty();
  const std::size_t np = S.particles.size();
  // the segment spans, each with its core radius: S.segments, then S.more_segments
  std::vector<const SegmentSpan*> spans;
  if (S.segments.size() > 0) spans.push_back(&S.segments);
  for (const SegmentSpan& m : S.more_segments)
    if (m.size() > 0) spans.push_back(&m);
  const std::size_t nspan = spans.size();
  // the targets and, with mirror_y, their reflections
  const std::size_t nq = S.mirror_y ? 2 * n : n;
  // the segments travel as Gauss points (with a core: a singular point has no compact expansion)
  // when they meet enough targets for the trees to pay (kSegmentPairs closed forms or more), with
  // the particles when their cores agree, in a tree of their own otherwise (a guard core beside
  // the particles' would hold every cluster of a shared tree to the mixed-core criterion)
  std::vector<char> seg_points(nspan, 0);
  for (std::size_t k = 0; k < nspan; ++k) {
    const SegmentSpan& sg = *spans[k];
    seg_points[k] = sg.eps * sg.eps >= 1e-300 && n > 0 &&
                    static_cast<double>(sg.size()) * static_cast<double>(nq) >= kSegmentPairs;
  }
  const bool any_points = std::find(seg_points.begin(), seg_points.end(), char{1}) != seg_points.end();
  const bool use_fmm = n > 0 && (np > 0 || any_points);
  const std::vector<CoreGroup> groups = use_fmm ? core_groups(S.particles) : std::vector<CoreGroup>{};
  // the group each span's Gauss points join: the first whose mean core is theirs within 1 % in
  // sigma^2 and that no earlier span joined
  std::vector<std::size_t> seg_group(nspan, groups.size());
  std::vector<char> taken(groups.size(), 0);
  for (std::size_t k = 0; k < nspan; ++k) {
    if (!seg_points[k]) continue;
    const double e2 = spans[k]->eps * spans[k]->eps;
    for (std::size_t g = 0; g < groups.size(); ++g)
      if (!taken[g] && std::fabs(e2 - groups[g].s2mean) <= 0.01 * groups[g].s2mean) {
        seg_group[k] = g;
        taken[g] = 1;
        break;
      }
  }
  FmmStats st;
  BigVector<double> qu, qv, qw, qg;
  std::vector<char> segments_done(nspan, 0);
  if (use_fmm) {
    static thread_local std::unique_ptr<Indices> indices;
    if (!indices || indices->p != opt_.order) indices = std::make_unique<Indices>(opt_.order);
    // the targets as given, or followed by their reflections
    BigVector<double> mx, my, mz;
    std::span<const double> qx = Tg.x, qy = Tg.y, qz = Tg.z;
    if (S.mirror_y) {
      mx.resize(nq); my.resize(nq); mz.resize(nq);
      const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (n >= 16384)
      for (long q = 0; q < nl; ++q) {
        const std::size_t i = static_cast<std::size_t>(q);
        mx[i] = Tg.x[i]; my[i] = Tg.y[i]; mz[i] = Tg.z[i];
        mx[n + i] = Tg.x[i]; my[n + i] = -Tg.y[i]; mz[n + i] = Tg.z[i];
      }
      qx = mx; qy = my; qz = mz;
    }
    assign_parallel(qu, nq, 0.0); assign_parallel(qv, nq, 0.0); assign_parallel(qw, nq, 0.0);
    if (want_grad) assign_parallel(qg, 9 * nq, 0.0);
    // one tree per core group (one group: the particles as given, so that targets at the
    // particles reuse the source tree); the group the Gauss points join is summed with them below
    bool first_stats = true;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      if (taken[g]) continue;
      FmmStats gs;
      if (groups.size() == 1 && groups[0].index.size() == np) {
        fmm(*indices, opt_, S.particles, np, qx, qy, qz, want_grad, qu, qv, qw, qg, gs, cache_.get());
      } else {
        const GroupParticles gp(S.particles, groups[g].index);
        fmm(*indices, opt_, gp.span(), groups[g].index.size(), qx, qy, qz, want_grad, qu, qv, qw, qg, gs, cache_.get());
      }
      add_stats(st, gs, first_stats);
      first_stats = false;
    }
    st.core_groups = groups.size();
    for (std::size_t span = 0; span < nspan; ++span) {
      if (!seg_points[span]) continue;
      const SegmentSpan& sg = *spans[span];
      const std::size_t ns = sg.size();
      const bool merged = np == 0 || seg_group[span] < groups.size();
      // [the particles of the group of their core,] then the segments' Gauss points (kGauss per
      // segment, consecutive)
      static const std::vector<std::uint32_t> none;
      const std::vector<std::uint32_t>& own = merged && np > 0 ? groups[seg_group[span]].index : none;
      const std::size_t np0 = own.size(), ng = kGauss * ns, nall = np0 + ng;
      GroupParticles gp(S.particles, own, ng);
      std::vector<double>&x = gp.x, &y = gp.y, &z = gp.z, &ax = gp.ax, &ay = gp.ay, &az = gp.az, &sig = gp.s;
      for (std::size_t k = 0; k < ns; ++k) {
        const double lx = sg.bx[k] - sg.ax[k], ly = sg.by[k] - sg.ay[k], lz = sg.bz[k] - sg.az[k];
        for (int g = 0; g < kGauss; ++g) {
          const std::size_t j = np0 + kGauss * k + static_cast<std::size_t>(g);
          x[j] = sg.ax[k] + kGaussX[g] * lx;
          y[j] = sg.ay[k] + kGaussX[g] * ly;
          z[j] = sg.az[k] + kGaussX[g] * lz;
          const double f = sg.gamma[k] * kGaussW[g];
          ax[j] = f * lx; ay[j] = f * ly; az[j] = f * lz;
          sig[j] = sg.eps;
        }
      }
      const ParticleSpan all{x, y, z, ax, ay, az, sig};
      FmmStats ss;
      BigVector<double> su, sv, sw, sgr;  // the segments' own tree: its share, added below
      if (merged) {
        fmm(*indices, opt_, all, np0, qx, qy, qz, want_grad, qu, qv, qw, qg, ss, cache_.get());
        add_stats(st, ss, first_stats);
        first_stats = false;
      } else {
        assign_parallel(su, nq, 0.0); assign_parallel(sv, nq, 0.0); assign_parallel(sw, nq, 0.0);
        if (want_grad) assign_parallel(sgr, 9 * nq, 0.0);
        fmm(*indices, opt_, all, 0, qx, qy, qz, want_grad, su, sv, sw, sgr, ss, cache_.get());
        add_stats(st, ss, first_stats);  // first: no particle tree ran (no particles, or none with a strength)
        first_stats = false;
      }
      st.core_groups = groups.size();
      if (!ss.direct) {
        BigVector<double>& cu = merged ? qu : su;
        BigVector<double>& cv = merged ? qv : sv;
        BigVector<double>& cw = merged ? qw : sw;
        BigVector<double>& cg = merged ? qg : sgr;
        // near zones: the closed form instead of the Gauss points
        const auto tc = std::chrono::steady_clock::now();
        const SegmentZones zones(sg);
        const long nql = static_cast<long>(nq);
        std::size_t pairs = 0;
#pragma omp parallel reduction(+ : pairs)
        {
          std::vector<std::uint32_t> near;
          std::vector<double> b[7], p[6];
#pragma omp for schedule(dynamic, 256)
          for (long i = 0; i < nql; ++i) {
            const std::size_t a = static_cast<std::size_t>(i);
            const double X[3] = {qx[a], qy[a], qz[a]};
            zones.near(X, near);
            const std::size_t m = near.size();
            if (m == 0) continue;
            pairs += m;
            for (auto& v : b) v.resize(m);
            for (auto& v : p) v.resize(kGauss * m);
            for (std::size_t r = 0; r < m; ++r) {
              const std::size_t k = near[r];
              b[0][r] = sg.ax[k]; b[1][r] = sg.ay[k]; b[2][r] = sg.az[k];
              b[3][r] = sg.bx[k]; b[4][r] = sg.by[k]; b[5][r] = sg.bz[k]; b[6][r] = sg.gamma[k];
              for (int g = 0; g < kGauss; ++g) {
                const std::size_t j = np0 + kGauss * k + static_cast<std::size_t>(g), d = kGauss * r + static_cast<std::size_t>(g);
                p[0][d] = x[j]; p[1][d] = y[j]; p[2][d] = z[j]; p[3][d] = ax[j]; p[4][d] = ay[j]; p[5][d] = az[j];
              }
            }
            double uc[3] = {0, 0, 0}, gc[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
            double ug[3] = {0, 0, 0}, gg[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
            kernels::segments(b[0].data(), b[1].data(), b[2].data(), b[3].data(), b[4].data(), b[5].data(),
                              b[6].data(), m, sg.eps, false, X, uc, want_grad ? gc : nullptr);
            kernels::particles_one_core(p[0].data(), p[1].data(), p[2].data(), p[3].data(), p[4].data(),
                                        p[5].data(), sg.eps, kGauss * m, X, ug, want_grad ? gg : nullptr);
            cu[a] += uc[0] - ug[0];
            cv[a] += uc[1] - ug[1];
            cw[a] += uc[2] - ug[2];
            if (want_grad)
              for (std::size_t r = 0; r < 9; ++r) cg[9 * a + r] += gc[r] - gg[r];
          }
        }
        if (!merged)
          for (std::size_t a = 0; a < nq; ++a) {
            qu[a] += su[a]; qv[a] += sv[a]; qw[a] += sw[a];
            if (want_grad)
              for (std::size_t r = 0; r < 9; ++r) qg[9 * a + r] += sgr[9 * a + r];
          }
        segments_done[span] = 1;
        st.segment_points += ng;
        st.near_pairs += pairs;
        st.near_s += seconds_since(tc);
        st.segment_tree = st.segment_tree || !merged;
        st.bytes += 7 * nall * 8 + zones.bytes() + (merged ? 0 : 3 * nq * 8);  // the tree's own: add_stats
      }
    }
  }
  const long nt = static_cast<long>(n);
  // a small evaluation (a lifting line's own few segments at its control points, at every
  // iteration of its solve) runs on the calling thread: starting the team costs more than the sums
  std::size_t ns_direct = 0;  // the segments summed in closed form here
  for (std::size_t k = 0; k < nspan; ++k)
    if (!segments_done[k]) ns_direct += spans[k]->size();
  const bool all_done = nspan > 0 && ns_direct == 0;
  const bool team = all_done || static_cast<double>(n) * static_cast<double>(ns_direct + 1) * (S.mirror_y ? 2.0 : 1.0) > 2e4;
#pragma omp parallel for schedule(static) if (team)
  for (long i = 0; i < nt; ++i) {
    const double P[3] = {Tg.x[i], Tg.y[i], Tg.z[i]};
    double u[3] = {0, 0, 0}, g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    double* gp = want_grad ? g : nullptr;
    for (std::size_t k = 0; k < nspan; ++k)
      if (!segments_done[k]) add_segments(*spans[k], S.mirror_y, P, u, gp);
    if (use_fmm) {
      const std::size_t a = static_cast<std::size_t>(i);
      u[0] += qu[a]; u[1] += qv[a]; u[2] += qw[a];
      if (want_grad)
        for (std::size_t k = 0; k < 9; ++k) g[k] += qg[9 * a + k];
      if (S.mirror_y) {
        const std::size_t b = n + a;
        u[0] += qu[b]; u[1] -= qv[b]; u[2] += qw[b];
        if (want_grad) {
          const double sgn[3] = {1.0, -1.0, 1.0};
          for (std::size_t r = 0; r < 3; ++r)
            for (std::size_t c = 0; c < 3; ++c) g[3 * r + c] += sgn[r] * sgn[c] * qg[9 * b + 3 * r + c];
        }
      }
    }
    Tg.u[i] = u[0];
    Tg.v[i] = u[1];
    Tg.w[i] = u[2];
    if (want_grad)
      for (int k = 0; k < 9; ++k) Tg.gradient[9 * i + k] = g[k];
  }
  st.evaluate_s = seconds_since(t0);

  // the sampled check against direct summation
  double e2 = 0.0, r2 = 0.0, emax = 0.0;
  std::size_t checked = 0;
  if (opt_.check_samples > 0 && n > 0) {
    const std::size_t k = std::min(opt_.check_samples, n);
    std::vector<double> x(k), y(k), z(k), u(k), v(k), w(k);
    std::vector<std::size_t> idx(k);
    for (std::size_t s = 0; s < k; ++s) {
      idx[s] = std::min(n - 1, (s * n) / k + (n / k) / 2);
      x[s] = Tg.x[idx[s]];
      y[s] = Tg.y[idx[s]];
      z[s] = Tg.z[idx[s]];
    }
    DirectEvaluator().evaluate(S, TargetSpan{x, y, z, u, v, w, {}});
    for (std::size_t s = 0; s < k; ++s) {
      const double du = Tg.u[idx[s]] - u[s], dv = Tg.v[idx[s]] - v[s], dw = Tg.w[idx[s]] - w[s];
      const double e = du * du + dv * dv + dw * dw;
      e2 += e;
      r2 += u[s] * u[s] + v[s] * v[s] + w[s] * w[s];
      emax = std::max(emax, std::sqrt(e));
    }
    checked = k;
  }

  st.kept_tree_bytes = kept_tree_bytes(*cache_);
  std::lock_guard<std::mutex> lock(mu_);
  const std::size_t prev_checked = stats_.checked;
  const double pe = stats_.sum_err2, pr = stats_.sum_ref2, pm = stats_.max_err;
  stats_ = st;
  stats_.sources = S.particles.size();
  stats_.targets = n;
  stats_.leaf_size = opt_.leaf_size;
  stats_.order = opt_.order;
  stats_.checked = prev_checked + checked;
  stats_.sum_err2 = pe + e2;
  stats_.sum_ref2 = pr + r2;
  stats_.max_err = std::max(pm, emax);
}

}  // namespace swirl::aero
