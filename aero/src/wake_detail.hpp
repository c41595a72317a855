#pragma once
// Internal to swirl_aero: the pieces of a vortex wake that the vortex lattice (uvlm.cpp) and the
// lifting-line rotor (rotor_wake.cpp) share: networks of straight vortex lines, the induced
// velocity at points, the particles' rates (velocity and transpose-scheme stretching), their
// second-order Adams-Bashforth update with core spreading, the non-finite check, the wake nodes'
// convection and the conversion of a sheet's oldest panel row into particles.
// The schemes are stated in uvlm.hpp.
#include "swirl/aero/external.hpp"
#include "swirl/aero/induced.hpp"
#include "swirl/aero/particles.hpp"
#include "swirl/aero/polar.hpp"
#include "swirl/aero/rotor.hpp"  // air_dynamic_viscosity
#include "swirl/aero/uvlm.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace swirl::aero::detail {

inline std::string where(long step, double t) {
  std::ostringstream s;
  s << "at step " << step << " (t = " << t << " s)";
  return s.str();
}

inline std::string vec_str(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ") m";
  return s.str();
}

// A network of straight vortex lines, structure of arrays.
struct Lines {
  std::vector<double> ax, ay, az, bx, by, bz, g;
  void add(const Vec3& a, const Vec3& b, double gam) {
    if (gam == 0.0) return;
    ax.push_back(a.x()); ay.push_back(a.y()); az.push_back(a.z());
    bx.push_back(b.x()); by.push_back(b.y()); bz.push_back(b.z());
    g.push_back(gam);
  }
  SegmentSpan span(double eps) const { return SegmentSpan{ax, ay, az, bx, by, bz, g, eps}; }
};

// The lines of a grid of rings: node rows 0..R (ns+1 nodes each, row-major in `nodes`), ring
// circulations gam[r*ns + j] for r < R. Spanwise line at node row r, strip j, along +y:
// net = G(r, j) - G(r-1, j) with G(-1, .) = 0 and G(R, .) = after (or 0). Chordwise line at
// column c between rows r and r+1, along +x: net = G(r, c-1) - G(r, c), zero outside. With the
// mirror image the root column's lines cancel and are left out.
inline void add_lattice(Lines& L, int R, int ns, const Vec3* nodes, const double* gam, const double* after,
                 bool symmetric, int first_spanwise_row = 0) {
  auto N = [&](int r, int j) -> const Vec3& { return nodes[r * (ns + 1) + j]; };
  auto G = [&](int r, int j) -> double {
    if (j < 0 || j >= ns || r < 0) return 0.0;
    if (r >= R) return after ? after[j] : 0.0;
    return gam[r * ns + j];
  };
  for (int r = first_spanwise_row; r <= R; ++r)
    for (int j = 0; j < ns; ++j) L.add(N(r, j), N(r, j + 1), G(r, j) - G(r - 1, j));
  for (int r = 0; r < R; ++r)
    for (int c = symmetric ? 1 : 0; c <= ns; ++c) L.add(N(r, c), N(r + 1, c), G(r, c - 1) - G(r, c));
}

struct SoA {
  std::vector<double> x, y, z, u, v, w;
  explicit SoA(const std::vector<Vec3>& p)
      : x(p.size()), y(p.size()), z(p.size()), u(p.size()), v(p.size()), w(p.size()) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      x[i] = p[i].x();
      y[i] = p[i].y();
      z[i] = p[i].z();
    }
  }
  Vec3 vel(std::size_t i) const { return Vec3(u[i], v[i], w[i]); }
};

inline ParticleSpan particle_span(const ParticleSet& p) {
  const std::size_t n = p.size();
  auto s = [n](const std::vector<double>& a) { return std::span<const double>(a.data(), n); };
  return ParticleSpan{s(p.x), s(p.y), s(p.z), s(p.ax), s(p.ay), s(p.az), s(p.sigma)};
}

// Induced velocity (no free stream) at points from lines (core eps) and particles, and from an
// external field (external.hpp) when ext is not null: its segments in the same evaluation when it
// is segments alone (ExternalField::segment_spans), else its own velocities added.
inline std::vector<Vec3> induced(const InducedVelocity& ev, const Lines& L, double eps,
                          const ParticleSet* p, bool mirror, const std::vector<Vec3>& pts,
                          const ExternalField* ext = nullptr) {
  SoA t(pts);
  SourceSpan S;
  S.segments = L.span(eps);
  if (p) S.particles = particle_span(*p);
  S.mirror_y = mirror;
  std::vector<SegmentSpan> more;
  const bool merged = ext && ext->segment_spans(more, mirror);
  S.more_segments = more;
  ev.evaluate(S, TargetSpan{t.x, t.y, t.z, t.u, t.v, t.w, {}});
  std::vector<Vec3> out(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) out[i] = t.vel(i);
  if (ext && !merged) ext->add_velocity(pts, out);
  return out;
}

// The influence matrix of n rings at unit circulation: A[i*n + e] is the velocity at pts[i] of the
// lines that ring(e, L) adds to an empty L (with their images when mirror), by the closed form
// summed directly (add_segments: what the evaluators do with so few segments, so A is the same),
// the rings shared among the threads. Each entry is summed on its own: no order depends on them.
template <class Ring>
std::vector<Vec3> ring_influence(std::size_t n, const std::vector<Vec3>& pts, double eps, bool mirror,
                                 const Ring& ring) {
  const std::size_t m = pts.size();
  std::vector<Vec3> A(m * n);
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(dynamic, 4) if (static_cast<double>(n) * static_cast<double>(m) >= 256.0)
  for (long el = 0; el < nl; ++el) {
    const std::size_t e = static_cast<std::size_t>(el);
    Lines one;
    ring(e, one);
    const SegmentSpan sg = one.span(eps);
    for (std::size_t i = 0; i < m; ++i) {
      const double P[3] = {pts[i].x(), pts[i].y(), pts[i].z()};
      double u[3] = {0.0, 0.0, 0.0};
      add_segments(sg, mirror, P, u, nullptr);
      A[i * n + e] = Vec3(u[0], u[1], u[2]);
    }
  }
  return A;
}

// Rates of the particles: velocity (with free stream) and d alpha/dt by the transpose scheme,
// from the analytic velocity gradient of every source (particles and lattice lines), plus an
// external field's velocity and gradient when ext is not null (its segments in the same
// evaluation when it is segments alone, as induced()).
inline void particle_rates(const InducedVelocity& ev, const Lines* L, double eps, const ParticleSet& p,
                    bool mirror, const Vec3& vinf, std::vector<Vec3>& u, std::vector<Vec3>& da,
                    const ExternalField* ext = nullptr) {
  const std::size_t n = p.size();
  u.assign(n, Vec3::Zero());
  da.assign(n, Vec3::Zero());
  if (n == 0) return;
  std::vector<double> U(n), V(n), W(n), grad(9 * n);
  SourceSpan S;
  if (L) S.segments = L->span(eps);
  S.particles = particle_span(p);
  S.mirror_y = mirror;
  std::vector<SegmentSpan> more;
  const bool merged = ext && ext->segment_spans(more, mirror);
  S.more_segments = more;
  ev.evaluate(S, TargetSpan{std::span<const double>(p.x.data(), n), std::span<const double>(p.y.data(), n),
                            std::span<const double>(p.z.data(), n), U, V, W, grad});
  for (std::size_t i = 0; i < n; ++i) u[i] = Vec3(U[i], V[i], W[i]);
  if (ext && !merged) ext->add_rates(p, u, grad);
  for (std::size_t i = 0; i < n; ++i) {
    u[i] += vinf;
    const double* G = &grad[9 * i];
    const Vec3 a(p.ax[i], p.ay[i], p.az[i]);
    // transpose scheme: (d alpha/dt)_i = sum_j (du_j/dx_i) alpha_j
    for (int r = 0; r < 3; ++r) da[i](r) = G[0 * 3 + r] * a(0) + G[1 * 3 + r] * a(1) + G[2 * 3 + r] * a(2);
  }
}

// AB2 (Euler without history) for positions, strengths; core spreading.
inline void update_particles(ParticleSet& p, const std::vector<Vec3>& u, const std::vector<Vec3>& da,
                      double dt, double nu) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3 du = u[i], dA = da[i];
    if (p.has_prev[i]) {
      du = 1.5 * u[i] - 0.5 * Vec3(p.ux[i], p.uy[i], p.uz[i]);
      dA = 1.5 * da[i] - 0.5 * Vec3(p.dax[i], p.day[i], p.daz[i]);
    }
    p.x[i] += dt * du.x();
    p.y[i] += dt * du.y();
    p.z[i] += dt * du.z();
    p.ax[i] += dt * dA.x();
    p.ay[i] += dt * dA.y();
    p.az[i] += dt * dA.z();
    p.sigma[i] = std::sqrt(p.sigma[i] * p.sigma[i] + 2.0 * nu * dt);
    p.ux[i] = u[i].x(); p.uy[i] = u[i].y(); p.uz[i] = u[i].z();
    p.dax[i] = da[i].x(); p.day[i] = da[i].y(); p.daz[i] = da[i].z();
    p.has_prev[i] = 1;
  }
}

// Every particle finite (else NonFiniteError) and stretched at most max_stretch times (else
// BlowUpError naming the most stretched one; max_stretch <= 0: no limit).
inline void check_particles(const ParticleSet& p, long step, double t, double max_stretch) {
  std::size_t worst = 0;
  double worst_stretch = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool ok = std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.z[i]) &&
                    std::isfinite(p.ax[i]) && std::isfinite(p.ay[i]) && std::isfinite(p.az[i]) &&
                    std::isfinite(p.sigma[i]);
    if (!ok)
      throw NonFiniteError("non-finite particle " + std::to_string(i) + " " + where(step, t) +
                           ": position (" + std::to_string(p.x[i]) + ", " + std::to_string(p.y[i]) +
                           ", " + std::to_string(p.z[i]) + "), strength (" + std::to_string(p.ax[i]) +
                           ", " + std::to_string(p.ay[i]) + ", " + std::to_string(p.az[i]) + ")");
    const double st = p.stretch(i);
    if (st > worst_stretch) {
      worst_stretch = st;
      worst = i;
    }
  }
  if (max_stretch > 0.0 && worst_stretch > max_stretch) {
    const std::size_t i = worst;
    std::ostringstream m;
    m << std::setprecision(4) << "particle blow-up " << where(step, t) << ": particle " << i << " at "
      << vec_str(Vec3(p.x[i], p.y[i], p.z[i])) << " has strength " << p.alpha0[i] * worst_stretch
      << " m^3/s, " << worst_stretch << " times the " << p.alpha0[i] << " m^3/s it was shed with (the limit, "
      << "wake.max_stretch, is " << std::setprecision(10) << max_stretch
      << "): the stretching instability of the particle wake (a larger wake.core_radius delays it)";
    throw BlowUpError(m.str());
  }
}


// Nodes of a surface given in the body frame B, placed by the frame motion m, with their
// velocities (x_G = R_GB x_B + p_GB, v_G = v_GB + w_GB x (R_GB x_B)).
inline std::vector<Vec3> frame_nodes(const std::vector<Vec3>& nodes_B, const FrameMotion& m, std::vector<Vec3>& vel) {
  std::vector<Vec3> x(nodes_B.size());
  vel.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Vec3 r = m.R_GB * nodes_B[i];
    x[i] = r + m.p_GB;
    vel[i] = m.v_GB + m.w_GB.cross(r);
  }
  return x;
}

// Node positions and velocities set from outside for a surface grid: the right sizes, finite,
// non-degenerate panels (GeometryError), finite velocities (NonFiniteError at the coming step).
inline void check_surface_motion(const SurfaceGrid& grid, const std::vector<Vec3>& nodes_G,
                                 const std::vector<Vec3>& vel_G, long step, double t, const char* model) {
  if (nodes_G.size() != grid.nodes.size() || vel_G.size() != grid.nodes.size())
    throw std::invalid_argument(std::string(model) + ": node arrays do not match the surface grid");
  SurfaceGrid g = grid;
  g.nodes = nodes_G;
  check_grid(g);
  for (std::size_t i = 0; i < vel_G.size(); ++i)
    if (!vel_G[i].allFinite())
      throw NonFiniteError("non-finite surface node velocity " + std::to_string(i) + " " + where(step, t));
}

// A state's wake after convect_free (tmp, a copy that may be emptied) as a ConvectedWake of the
// step that starts from (step, t); old: the particles' positions at t_n.
inline ConvectedWake convected(UvlmState& tmp, long step, double t, std::vector<Vec3> old) {
  ConvectedWake w;
  w.step = step;
  w.t = t;
  w.old_positions = std::move(old);
  w.wake_nodes = std::move(tmp.wake_nodes);
  w.wake_u_prev = std::move(tmp.wake_u_prev);
  w.wake_has_prev = std::move(tmp.wake_has_prev);
  w.particles = std::move(tmp.particles);
  return w;
}

// The wake panel rows a surface keeps before the oldest turns into particles: at least
// panel_rows, and enough rows of the free stream's travel per step to span near_length behind the
// trailing edge (0: one reference chord; particles right behind the edge copy the shed sheet
// poorly, uvlm.hpp); with no free stream (travel 0: a body moving in still air) panel_rows. More
// than 1e6 rows is a GeometryError of time.dt.
inline int near_wake_rows(int panel_rows, double near_length, double reference_chord, double travel_per_step) {
  if (!(near_length > 0.0)) near_length = reference_chord;
  if (!(travel_per_step > 0.0) || !(near_length > 0.0)) return panel_rows;
  const double rows = std::ceil(near_length / travel_per_step - 1e-9);
  if (!(rows <= 1e6)) {
    std::ostringstream m;
    m << "the wake panels before the particles must span " << near_length << " m behind the trailing edge, "
      << "and at " << travel_per_step << " m of free-stream travel a step (flow.speed times time.dt) that is "
      << std::setprecision(rows < 1e15 ? 0 : 3) << (rows < 1e15 ? std::fixed : std::scientific) << rows
      << " rows, more than 1000000: take a larger time.dt";
    throw GeometryError("time.dt", m.str());
  }
  return std::max(panel_rows, static_cast<int>(rows));
}

// Whether a pose keeps the mirror plane y = 0 of a symmetric surface (so that the body frame's
// influence matrices, mirror image included, still hold): no roll, no yaw, no sideslip offset.
inline bool mirror_compatible(const FrameMotion& m, bool symmetric, double length) {
  if (!symmetric) return true;
  const auto& R = m.R_GB;
  const double tol = 1e-13;
  return std::fabs(R(0, 1)) < tol && std::fabs(R(1, 0)) < tol && std::fabs(R(1, 2)) < tol &&
         std::fabs(R(2, 1)) < tol && std::fabs(m.p_GB.y()) < tol * (1.0 + length);
}

// Deletes the particles farther than box downstream (along vinf) of the surface's most downstream
// node; returns how many.
inline long delete_outside_box(ParticleSet& p, const std::vector<Vec3>& surface, const Vec3& vinf, double box) {
  if (p.size() == 0) return 0;
  const Vec3 e = vinf.norm() > 0 ? vinf.normalized() : Vec3::UnitX();
  double xmax = -1e300;
  for (const auto& q : surface) xmax = std::max(xmax, q.dot(e));
  std::vector<char> rm(p.size(), 0);
  long nrm = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (Vec3(p.x[i], p.y[i], p.z[i]).dot(e) - xmax > box) {
      rm[i] = 1;
      ++nrm;
    }
  if (nrm) p.compact(rm);
  return nrm;
}

// Wake nodes (rows of w nodes) from t_n to t_n+1: AB2 on the total velocity vinf + uw (Euler on a
// node's first step); a non-finite node is an error at (step, t).
inline void convect_nodes(std::vector<Vec3>& nodes, std::vector<Vec3>& u_prev, std::vector<char>& has_prev,
                          const std::vector<Vec3>& uw, const Vec3& vinf, double dt, std::size_t w,
                          long step, double t) {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Vec3 u = vinf + uw[i];
    const Vec3 du = has_prev[i] ? Vec3(1.5 * u - 0.5 * u_prev[i]) : u;
    nodes[i] += dt * du;
    u_prev[i] = u;
    has_prev[i] = 1;
    if (!nodes[i].allFinite())
      throw NonFiniteError("non-finite wake node " + std::to_string(i) + " (row " +
                           std::to_string(i / w) + ", column " + std::to_string(i % w) + ") " +
                           where(step, t));
  }
}

// Turns the oldest panel row (rows-1) of a wake sheet (node rows 0..rows of ns+1 nodes, panel
// circulations gamma[r*ns + j], the row converted before: gamma_converted) into particles of core
// sigma: one per strip at the panel centroid carrying the back-edge line and half of each interior
// side line, one at each free edge's side-line midpoint (not the root with symmetric); the vector
// circulation sum Gamma_net l is conserved exactly. Returns the particles created.
inline long convert_oldest_row(int ns, bool symmetric, double sigma, int& rows, std::vector<Vec3>& nodes,
                               std::vector<Vec3>& u_prev, std::vector<char>& has_prev,
                               std::vector<double>& gamma, std::vector<double>& gamma_converted,
                               ParticleSet& particles) {
  long created = 0;
  const int m = rows;  // node rows 0..m, panel rows 0..m-1; convert row m-1
  auto N = [&](int r, int j) -> const Vec3& { return nodes[static_cast<std::size_t>(r * (ns + 1) + j)]; };
  auto G = [&](int j) -> double {
    return (j < 0 || j >= ns) ? 0.0 : gamma[static_cast<std::size_t>((m - 1) * ns + j)];
  };
  std::vector<Vec3> alpha(static_cast<std::size_t>(ns), Vec3::Zero());
  for (int j = 0; j < ns; ++j)  // back-edge line, along +j, net Gamma_conv - Gamma_last
    alpha[static_cast<std::size_t>(j)] += (gamma_converted[static_cast<std::size_t>(j)] - G(j)) * (N(m, j + 1) - N(m, j));
  for (int c = 0; c <= ns; ++c) {  // side lines, front to back, net G(c-1) - G(c)
    const Vec3 a = (G(c - 1) - G(c)) * (N(m, c) - N(m - 1, c));
    if (c == 0 || c == ns) {
      if (c == 0 && symmetric) continue;
      const Vec3 x = 0.5 * (N(m, c) + N(m - 1, c));
      particles.add(x.x(), x.y(), x.z(), a.x(), a.y(), a.z(), sigma);
      ++created;
      continue;
    }
    alpha[static_cast<std::size_t>(c - 1)] += 0.5 * a;
    alpha[static_cast<std::size_t>(c)] += 0.5 * a;
  }
  for (int j = 0; j < ns; ++j) {
    const Vec3 x = 0.25 * (N(m - 1, j) + N(m - 1, j + 1) + N(m, j) + N(m, j + 1));
    const Vec3& a = alpha[static_cast<std::size_t>(j)];
    particles.add(x.x(), x.y(), x.z(), a.x(), a.y(), a.z(), sigma);
    ++created;
  }
  for (int j = 0; j < ns; ++j) gamma_converted[static_cast<std::size_t>(j)] = G(j);
  const std::size_t w = static_cast<std::size_t>(ns + 1);
  nodes.resize(static_cast<std::size_t>(m) * w);
  u_prev.resize(static_cast<std::size_t>(m) * w);
  has_prev.resize(static_cast<std::size_t>(m) * w);
  gamma.resize(static_cast<std::size_t>((m - 1) * ns));
  rows = m - 1;
  return created;
}

// ---- lifting lines against sectional polars (the lifting-line rotor and the lifting-line wing) ----

// Per control point i (n of them): the velocity without the lines' own circulation u0 (free
// stream, minus the body's velocity, plus everything else induced), the section's spanwise,
// chordwise (leading to trailing edge) and upper-normal unit vectors, the chord; A[i*n + e] the
// velocity at i of line e at unit circulation. W_i = u0_i + sum_e A_ie G_e, W_s its part in the
// section plane, alpha_i = atan2(W_s.n, W_s.a), and the fixed point
//   G_i = sign 1/2 |W_s| c_i cl(alpha_i, Re_i),  Re_i = rho |W_s| c_i / air_dynamic_viscosity,
// is solved by Newton's method with the analytic Jacobian (dcl/dalpha by central differences of
// the polar, h = 1e-4 rad) and step halving, from G. Converged when max |G* - G| <= tol * max(max
// |G*|, floor); the result is G* with W_s (at the last G) and the iteration count. what(i) names
// line i in messages; errors say where (step, time) and throw NonFiniteError or ConvergenceError.
struct LineSolution {
  std::vector<double> gamma;
  std::vector<Vec3> w;  // W_s per control point
  int iterations = 0;
};

inline LineSolution solve_polar_lines(const std::vector<Vec3>& u0, const std::vector<Vec3>& A,
                                      const std::vector<Vec3>& span, const std::vector<Vec3>& chordwise,
                                      const std::vector<Vec3>& normal, const std::vector<double>& chord,
                                      const Polar& polar, double rho, double sign, std::vector<double> G,
                                      double tol, double floor, int max_iterations, long step, double t,
                                      const std::vector<Vec3>& at, const std::function<std::string(std::size_t)>& what,
                                      const std::string& model) {
  const std::size_t np = u0.size();
  std::vector<double> Gs(np), dcl(np);
  std::vector<Vec3> W(np);
  auto evaluate = [&](const std::vector<double>& Gin, bool slopes) {
    double res = 0.0;
    for (std::size_t i = 0; i < np; ++i) {
      Vec3 u = u0[i];
      for (std::size_t e = 0; e < np; ++e) u += A[i * np + e] * Gin[e];
      W[i] = u - u.dot(span[i]) * span[i];
      const double Wn = W[i].norm(), c = chord[i];
      const double alpha = std::atan2(W[i].dot(normal[i]), W[i].dot(chordwise[i]));
      if (!std::isfinite(alpha))
        throw NonFiniteError("non-finite velocity at the lifting line of " + what(i) + " " + where(step, t) + " at " +
                             vec_str(at[i]));
      const double Re = rho * Wn * c / air_dynamic_viscosity;
      Gs[i] = sign * 0.5 * Wn * c * polar.at(alpha, Re).cl;
      if (slopes) {
        const double h = 1e-4;
        dcl[i] = (polar.at(alpha + h, Re).cl - polar.at(alpha - h, Re).cl) / (2.0 * h);
      }
      if (!std::isfinite(Gs[i]))
        throw NonFiniteError("non-finite lifting-line circulation on " + what(i) + " " + where(step, t) + " at " +
                             vec_str(at[i]));
      res = std::max(res, std::fabs(Gs[i] - Gin[i]));
    }
    return res;
  };
  auto scale = [&] {
    double m = floor;
    for (double v : Gs) m = std::max(m, std::fabs(v));
    return m;
  };
  double res = evaluate(G, true);
  int it = 0;
  Eigen::MatrixXd J(static_cast<Eigen::Index>(np), static_cast<Eigen::Index>(np));
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(np));
  while (res > tol * scale()) {
    if (++it > max_iterations) {
      char b[32];
      std::snprintf(b, sizeof b, "%.3g", res);
      throw ConvergenceError(model + ": the circulation did not converge in " + std::to_string(max_iterations) +
                               " Newton iterations " + where(step, t) + " (residual " + b + " m^2/s)");
    }
    // Jacobian of G - G*(G): G*_i = sign/2 c |W_i| cl(alpha_i), W_i linear in G (projected A)
    for (std::size_t i = 0; i < np; ++i) {
      const double c = chord[i];
      const double Wa = W[i].dot(chordwise[i]), Wn_ = W[i].dot(normal[i]), Wn = W[i].norm();
      const double cl = Wn > 0.0 ? 2.0 * sign * Gs[i] / (Wn * c) : 0.0;
      for (std::size_t e = 0; e < np; ++e) {
        const Vec3 d = A[i * np + e] - A[i * np + e].dot(span[i]) * span[i];
        const double dW = Wn > 0.0 ? W[i].dot(d) / Wn : 0.0;
        const double q = Wa * Wa + Wn_ * Wn_;
        const double dal = q > 0.0 ? (Wa * d.dot(normal[i]) - Wn_ * d.dot(chordwise[i])) / q : 0.0;
        J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(e)) =
            (i == e ? 1.0 : 0.0) - sign * 0.5 * c * (dW * cl + Wn * dcl[i] * dal);
      }
      rhs(static_cast<Eigen::Index>(i)) = Gs[i] - G[i];
    }
    const Eigen::VectorXd dG = J.partialPivLu().solve(rhs);
    // step halving while the residual grows
    std::vector<double> Gn(np);
    double lam = 1.0, rn = 0.0;
    for (int h = 0; h < 8; ++h, lam *= 0.5) {
      for (std::size_t i = 0; i < np; ++i) Gn[i] = G[i] + lam * dG(static_cast<Eigen::Index>(i));
      rn = evaluate(Gn, true);
      if (rn < res) break;
    }
    G = Gn;
    res = rn;
  }
  return LineSolution{Gs, W, it};
}

}  // namespace swirl::aero::detail
