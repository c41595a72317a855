#include "swirl/aero/uvlm.hpp"
#include "swirl/aero/kernels.hpp"
#include "wake_detail.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace swirl::aero {

using namespace detail;

// ---- motion ----------------------------------------------------------------------------------------

FrameMotion PrescribedMotion::at(double t) const {
  const double wp = 2.0 * std::numbers::pi * pitch_frequency_hz;
  const double wh = 2.0 * std::numbers::pi * plunge_frequency_hz;
  const double th = pitch_amplitude_rad * std::sin(wp * t + pitch_phase_rad);
  const double thd = pitch_amplitude_rad * wp * std::cos(wp * t + pitch_phase_rad);
  const double h = plunge_amplitude_m * std::sin(wh * t + plunge_phase_rad);
  const double hd = plunge_amplitude_m * wh * std::cos(wh * t + plunge_phase_rad);
  FrameMotion m;
  m.R_GB = Eigen::AngleAxisd(th, Vec3::UnitY()).toRotationMatrix();
  const Vec3 axis(axis_x, 0.0, 0.0);
  m.p_GB = axis - m.R_GB * axis + Vec3(0.0, 0.0, h);
  m.w_GB = Vec3(0.0, thd, 0.0);
  m.v_GB = -m.w_GB.cross(m.R_GB * axis) + Vec3(0.0, 0.0, hd);
  return m;
}

// ---- model -----------------------------------------------------------------------------------------

struct UvlmModel::Kin {
  std::vector<Vec3> ring, ring_vel;                             // (nc+1)*(ns+1)
  std::vector<Vec3> colloc, colloc_vel, normal, centroid;       // nc*ns
  std::vector<double> area;
  std::vector<Vec3> nodes;                                      // surface nodes
};

UvlmModel::UvlmModel(SurfaceGrid g, UvlmOptions o, std::shared_ptr<const InducedVelocity> ev)
    : grid_(std::move(g)), opt_(o), eval_(std::move(ev)) {
  check_grid(grid_);
  if (!eval_) eval_ = std::make_shared<DirectEvaluator>();
  if (!(opt_.dt > 0.0)) throw std::invalid_argument("UVLM: dt must be positive");
  if (opt_.polar && grid_.nc != 1)
    throw std::invalid_argument("UVLM: lifting lines need a grid with one chordwise panel");
  if (opt_.panel_rows < 1) throw std::invalid_argument("UVLM: at least one wake panel row");
  if (!(opt_.max_stretch == 0.0 || opt_.max_stretch > 1.0))
    throw std::invalid_argument("UVLM: max_stretch must be 0 (no limit) or above 1");
  if (!(opt_.near_wake_length >= 0.0)) throw std::invalid_argument("UVLM: near_wake_length must be >= 0");
  const int nc = grid_.nc, ns = grid_.ns;
  double chord_sum = 0.0;
  for (int j = 0; j <= ns; ++j) chord_sum += (grid_.node(nc, j) - grid_.node(0, j)).norm();
  cref_ = chord_sum / (ns + 1);
  area_ = 0.0;
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j < ns; ++j) {
      const Vec3 d1 = grid_.node(i + 1, j + 1) - grid_.node(i, j);
      const Vec3 d2 = grid_.node(i, j + 1) - grid_.node(i + 1, j);
      area_ += 0.5 * std::fabs(d1.cross(d2).z());
    }
  guard_ = 1e-6 * cref_;
  rows_ = detail::near_wake_rows(opt_.panel_rows, opt_.near_wake_length, cref_, opt_.freestream_G.norm() * opt_.dt);
  double span = 0.0;  // leading-edge length, frame-invariant
  for (int j = 0; j < ns; ++j) span += (grid_.node(0, j + 1) - grid_.node(0, j)).norm();
  sigma_ = opt_.core_radius > 0.0 ? opt_.core_radius
                                  : std::max(opt_.freestream_G.norm() * opt_.dt, span / ns);
  // Katz & Plotkin's shedding (sec. 13.8): the newest wake vortex a quarter of the step's travel
  // behind the trailing edge (lattice only; lifting lines keep the quarter chord)
  shed_ = opt_.polar ? 0.0 : 0.25 * opt_.freestream_G.norm() * opt_.dt;
  const std::vector<Vec3> zero(grid_.nodes.size(), Vec3::Zero());
  const Kin k = kinematics(grid_.nodes, zero);
  lu_B_.compute(influence(k));
  const double rc = lu_B_.rcond();
  if (!(rc > 1e-14))
    throw GeometryError("wing.aero_mesh", "the vortex-lattice influence matrix is singular (rcond " +
                                              std::to_string(rc) + ")");
}

UvlmModel::Kin UvlmModel::kinematics(const std::vector<Vec3>& P, const std::vector<Vec3>& V) const {
  const int nc = grid_.nc, ns = grid_.ns;
  auto id = [ns](int i, int j) { return static_cast<std::size_t>(i * (ns + 1) + j); };
  Kin k;
  k.nodes = P;
  k.ring.resize(P.size());
  k.ring_vel.resize(P.size());
  for (int i = 0; i <= nc; ++i)
    for (int j = 0; j <= ns; ++j) {
      if (i < nc) {
        k.ring[id(i, j)] = P[id(i, j)] + 0.25 * (P[id(i + 1, j)] - P[id(i, j)]);
        k.ring_vel[id(i, j)] = V[id(i, j)] + 0.25 * (V[id(i + 1, j)] - V[id(i, j)]);
      } else {
        // the trailing-edge line (where the newest wake row starts): a quarter of the last panel
        // behind the trailing edge for lifting lines, a quarter of the step's travel for the lattice
        const Vec3 d = P[id(i, j)] - P[id(i - 1, j)];
        const double len = d.norm();
        const double f = shed_ > 0.0 && len > 0.0 ? shed_ / len : 0.25;
        k.ring[id(i, j)] = P[id(i, j)] + f * d;
        k.ring_vel[id(i, j)] = V[id(i, j)] + f * (V[id(i, j)] - V[id(i - 1, j)]);
      }
    }
  const std::size_t np = static_cast<std::size_t>(nc * ns);
  k.colloc.resize(np);
  k.colloc_vel.resize(np);
  k.normal.resize(np);
  k.centroid.resize(np);
  k.area.resize(np);
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j < ns; ++j) {
      const std::size_t p = static_cast<std::size_t>(i * ns + j);
      const Vec3 qa = P[id(i, j)] + 0.75 * (P[id(i + 1, j)] - P[id(i, j)]);
      const Vec3 qb = P[id(i, j + 1)] + 0.75 * (P[id(i + 1, j + 1)] - P[id(i, j + 1)]);
      const Vec3 va = V[id(i, j)] + 0.75 * (V[id(i + 1, j)] - V[id(i, j)]);
      const Vec3 vb = V[id(i, j + 1)] + 0.75 * (V[id(i + 1, j + 1)] - V[id(i, j + 1)]);
      k.colloc[p] = 0.5 * (qa + qb);
      k.colloc_vel[p] = 0.5 * (va + vb);
      const Vec3 c = (P[id(i + 1, j + 1)] - P[id(i, j)]).cross(P[id(i, j + 1)] - P[id(i + 1, j)]);
      k.area[p] = 0.5 * c.norm();
      k.normal[p] = c.normalized();
      k.centroid[p] = 0.25 * (P[id(i, j)] + P[id(i + 1, j)] + P[id(i, j + 1)] + P[id(i + 1, j + 1)]);
    }
  return k;
}

// The lattice's influence matrix: A(row, ring) = normal_row . (velocity of the unit ring at
// collocation point row, with its image). Each ring edge is one of the lattice's unique lines
// (spanwise lines (i, j)->(i, j+1), chordwise lines (i, j)->(i+1, j)); per collocation point the
// unit velocity of every line comes from one vectorised loop, and ring (i, j) is then
// spanwise(i, j) + chordwise(i, j+1) - spanwise(i+1, j) - chordwise(i, j).
Eigen::MatrixXd UvlmModel::influence(const Kin& k) const {
  const int nc = grid_.nc, ns = grid_.ns;
  const int n = nc * ns;
  auto id = [ns](int i, int j) { return static_cast<std::size_t>(i * (ns + 1) + j); };
  const std::size_t nsp = static_cast<std::size_t>((nc + 1) * ns);  // spanwise lines
  const std::size_t nl = nsp + static_cast<std::size_t>(nc * (ns + 1));
  std::vector<double> ax(nl), ay(nl), az(nl), bx(nl), by(nl), bz(nl);
  auto put = [&](std::size_t q, const Vec3& a, const Vec3& b) {
    ax[q] = a.x(); ay[q] = a.y(); az[q] = a.z();
    bx[q] = b.x(); by[q] = b.y(); bz[q] = b.z();
  };
  for (int i = 0; i <= nc; ++i)
    for (int j = 0; j < ns; ++j) put(static_cast<std::size_t>(i * ns + j), k.ring[id(i, j)], k.ring[id(i, j + 1)]);
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j <= ns; ++j)
      put(nsp + static_cast<std::size_t>(i * (ns + 1) + j), k.ring[id(i, j)], k.ring[id(i + 1, j)]);
  Eigen::MatrixXd A(n, n);
  const double eps = guard_;
  const bool sym = grid_.symmetric;
#pragma omp parallel
  {
    std::vector<double> vx(nl), vy(nl), vz(nl);
#pragma omp for schedule(static)
    for (int row = 0; row < n; ++row) {
      const Vec3& P = k.colloc[static_cast<std::size_t>(row)];
      kernels::segments_each(ax.data(), ay.data(), az.data(), bx.data(), by.data(), bz.data(), nl, eps,
                             sym, P.data(), vx.data(), vy.data(), vz.data());
      const Vec3& nr = k.normal[static_cast<std::size_t>(row)];
      auto w = [&](std::size_t q) { return nr.x() * vx[q] + nr.y() * vy[q] + nr.z() * vz[q]; };
      for (int i = 0; i < nc; ++i)
        for (int j = 0; j < ns; ++j) {
          const std::size_t s0 = static_cast<std::size_t>(i * ns + j), s1 = s0 + static_cast<std::size_t>(ns);
          const std::size_t c0 = nsp + static_cast<std::size_t>(i * (ns + 1) + j);
          A(row, i * ns + j) = w(s0) + w(c0 + 1) - w(s1) - w(c0);
        }
    }
  }
  return A;
}

bool UvlmModel::mirror_compatible(const FrameMotion& m) const {
  return detail::mirror_compatible(m, grid_.symmetric, cref_);
}

std::vector<Vec3> UvlmModel::frame_nodes(const FrameMotion& m, std::vector<Vec3>& vel) const {
  return detail::frame_nodes(grid_.nodes, m, vel);
}

void UvlmModel::place(UvlmState& s, const std::vector<Vec3>& nodes, const std::vector<Vec3>& vel) const {
  s.nodes = nodes;
  s.node_velocity = vel;
}

UvlmState UvlmModel::start(const FrameMotion& m, double t0, std::shared_ptr<const ExternalField> external) const {
  UvlmState s;
  s.external = std::move(external);
  s.t = t0;
  s.step = 0;
  s.particles = ParticleSet(opt_.particle_capacity);
  std::vector<Vec3> vel;
  const auto nodes = frame_nodes(m, vel);
  place(s, nodes, vel);
  const int ns = grid_.ns;
  s.gamma_converted.assign(static_cast<std::size_t>(ns), 0.0);
  s.wake_rows = 0;
  const Kin k = kinematics(s.nodes, s.node_velocity);
  s.gamma = Eigen::VectorXd::Zero(grid_.panel_count());
  if (opt_.polar) {
    solve_lines(s, k);
    s.gamma_history = 0;
    return s;
  }
  if (mirror_compatible(m)) {
    solve(s, k, lu_B_);
  } else {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(influence(k));
    solve(s, k, lu);
  }
  s.gamma_history = 0;
  compute_loads(s, k, opt_.dt);
  return s;
}

void UvlmModel::advance(UvlmState& s, const FrameMotion& m_next) const {
  std::vector<Vec3> vel;
  const auto nodes = frame_nodes(m_next, vel);
  if (mirror_compatible(m_next)) {
    step_impl(s, nodes, vel, &lu_B_, nullptr);
  } else {
    step_impl(s, nodes, vel, nullptr, nullptr);
  }
}

void UvlmModel::advance(UvlmState& s, const FrameMotion& m_next, const ConvectedWake& wake) const {
  std::vector<Vec3> vel;
  const auto nodes = frame_nodes(m_next, vel);
  step_impl(s, nodes, vel, mirror_compatible(m_next) ? &lu_B_ : nullptr, &wake);
}

void UvlmModel::advance(UvlmState& s, const std::vector<Vec3>& nodes_G,
                        const std::vector<Vec3>& vel_G) const {
  check_surface_motion(grid_, nodes_G, vel_G, s.step + 1, s.t + opt_.dt, "UVLM");
  step_impl(s, nodes_G, vel_G, nullptr, nullptr);
}

void UvlmModel::step_impl(UvlmState& s, const std::vector<Vec3>& nodes, const std::vector<Vec3>& vel,
                          const Eigen::PartialPivLU<Eigen::MatrixXd>* lu, const ConvectedWake* cw) const {
  const int nc = grid_.nc, ns = grid_.ns;
  const Kin k_old = kinematics(s.nodes, s.node_velocity);
  const Kin k_new = kinematics(nodes, vel);
  const long step = s.step + 1;
  const double t = s.t + opt_.dt;

  if (cw) {
    if (cw->step != s.step || cw->t != s.t)
      throw std::logic_error("UvlmModel::advance: the convected wake belongs to another step");
    s.wake_nodes = cw->wake_nodes;
    s.wake_u_prev = cw->wake_u_prev;
    s.wake_has_prev = cw->wake_has_prev;
    s.particles = cw->particles;
    protect(s, cw->old_positions, k_old, k_new);
  } else {
    convect(s, k_old, k_new);
  }

  // the body moves; the trailing edge sheds a new wake row carrying Gamma_TE(t_n)
  place(s, nodes, vel);
  const std::size_t w = static_cast<std::size_t>(ns + 1);
  std::vector<Vec3> te(w);
  for (int j = 0; j <= ns; ++j) te[static_cast<std::size_t>(j)] = k_new.ring[static_cast<std::size_t>(nc * (ns + 1) + j)];
  s.wake_nodes.insert(s.wake_nodes.begin(), te.begin(), te.end());
  s.wake_u_prev.insert(s.wake_u_prev.begin(), w, Vec3::Zero());
  s.wake_has_prev.insert(s.wake_has_prev.begin(), w, 0);
  std::vector<double> shed(static_cast<std::size_t>(ns));
  for (int j = 0; j < ns; ++j) shed[static_cast<std::size_t>(j)] = s.gamma((nc - 1) * ns + j);
  s.wake_gamma.insert(s.wake_gamma.begin(), shed.begin(), shed.end());
  s.wake_rows += 1;
  if (opt_.particles && s.wake_rows > rows_) convert_last_row(s);

  // deletion outside the box
  s.particles_deleted += delete_outside_box(s.particles, s.nodes, opt_.freestream_G, opt_.box_length);
  s.step = step;
  s.t = t;

  if (opt_.polar) {
    solve_lines(s, k_new);
    return;
  }
  if (lu) {
    solve(s, k_new, *lu);
  } else {
    Eigen::PartialPivLU<Eigen::MatrixXd> f(influence(k_new));
    if (!(f.rcond() > 1e-14))
      throw NonFiniteError("the vortex-lattice influence matrix became singular " + where(step, t));
    solve(s, k_new, f);
  }
  compute_loads(s, k_new, opt_.dt);
}

void UvlmModel::solve(UvlmState& s, const Kin& k, const Eigen::PartialPivLU<Eigen::MatrixXd>& lu) const {
  const int ns = grid_.ns;
  const int n = grid_.panel_count();
  Lines wake;
  if (s.wake_rows > 0)
    add_lattice(wake, s.wake_rows, ns, s.wake_nodes.data(), s.wake_gamma.data(),
                s.gamma_converted.data(), grid_.symmetric);
  const auto uw = induced(*eval_, wake, guard_, &s.particles, grid_.symmetric, k.colloc, s.external.get());
  Eigen::VectorXd rhs(n);
  for (int p = 0; p < n; ++p) {
    const std::size_t q = static_cast<std::size_t>(p);
    rhs(p) = -(opt_.freestream_G - k.colloc_vel[q] + uw[q]).dot(k.normal[q]);
  }
  const Eigen::VectorXd g = lu.solve(rhs);
  for (int p = 0; p < n; ++p)
    if (!std::isfinite(g(p)))
      throw NonFiniteError("non-finite ring circulation on panel " + std::to_string(p) +
                           " (chordwise " + std::to_string(p / ns) + ", spanwise " +
                           std::to_string(p % ns) + ") " + where(s.step, s.t) + " at " +
                           vec_str(k.colloc[static_cast<std::size_t>(p)]));
  if (s.gamma.size() == n) {
    s.gamma_prev2 = s.gamma_prev;
    s.gamma_prev = s.gamma;
    s.gamma_history = std::min(2, s.gamma_history + 1);
  }
  s.gamma = g;
}

void UvlmModel::solve_lines(UvlmState& s, const Kin& k) const {
  const int ns = grid_.ns;
  const std::size_t n = static_cast<std::size_t>(ns);
  const bool sym = grid_.symmetric;
  auto id = [ns](int i, int j) { return static_cast<std::size_t>(i * (ns + 1) + j); };
  std::vector<Vec3> P(n), vb(n), span(n), a(n), nrm(n);
  std::vector<double> chord(n), width(n);
  for (int j = 0; j < ns; ++j) {
    const std::size_t q = static_cast<std::size_t>(j);
    const Vec3 &A0 = k.ring[id(0, j)], &B0 = k.ring[id(0, j + 1)];
    P[q] = 0.5 * (A0 + B0);
    vb[q] = 0.5 * (k.ring_vel[id(0, j)] + k.ring_vel[id(0, j + 1)]);
    width[q] = (B0 - A0).norm();
    span[q] = (B0 - A0) / width[q];
    const Vec3 cv = 0.5 * ((k.nodes[id(1, j)] - k.nodes[id(0, j)]) + (k.nodes[id(1, j + 1)] - k.nodes[id(0, j + 1)]));
    chord[q] = cv.norm();
    a[q] = (cv - cv.dot(span[q]) * span[q]).normalized();
    nrm[q] = a[q].cross(span[q]);
  }
  // the fixed part: wake lines, particles, the external field
  Lines wake;
  if (s.wake_rows > 0)
    add_lattice(wake, s.wake_rows, ns, s.wake_nodes.data(), s.wake_gamma.data(), s.gamma_converted.data(), sym);
  const auto uw = induced(*eval_, wake, guard_, &s.particles, sym, P, s.external.get());
  std::vector<Vec3> u0(n);
  for (std::size_t q = 0; q < n; ++q) u0[q] = opt_.freestream_G - vb[q] + uw[q];
  // the rings at unit circulation (with their images), at every control point
  const std::vector<Vec3> A = ring_influence(n, P, guard_, sym, [&](std::size_t e, Lines& one) {
    const int j = static_cast<int>(e);
    one.add(k.ring[id(0, j)], k.ring[id(0, j + 1)], 1.0);
    one.add(k.ring[id(0, j + 1)], k.ring[id(1, j + 1)], 1.0);
    one.add(k.ring[id(1, j + 1)], k.ring[id(1, j)], 1.0);
    one.add(k.ring[id(1, j)], k.ring[id(0, j)], 1.0);
  });
  std::vector<double> G0(n, 0.0);
  if (s.gamma.size() == static_cast<Eigen::Index>(n))
    for (std::size_t q = 0; q < n; ++q) G0[q] = s.gamma(static_cast<Eigen::Index>(q));
  const Polar& polar = *opt_.polar;
  const double rho = opt_.density;
  const LineSolution sol = solve_polar_lines(
      u0, A, span, a, nrm, chord, polar, rho, 1.0, G0, 1e-7, 1e-3 * opt_.freestream_G.norm() * cref_, 50, s.step,
      s.t, P, [](std::size_t i) { return "strip " + std::to_string(i); }, "lifting-line wing");
  if (s.gamma.size() == static_cast<Eigen::Index>(n)) {
    s.gamma_prev2 = s.gamma_prev;
    s.gamma_prev = s.gamma;
    s.gamma_history = std::min(2, s.gamma_history + 1);
  }
  s.gamma.resize(static_cast<Eigen::Index>(n));
  for (std::size_t q = 0; q < n; ++q) s.gamma(static_cast<Eigen::Index>(q)) = sol.gamma[q];
  Loads L;
  L.panel_force.assign(n, Vec3::Zero());
  L.panel_moment0.assign(n, Vec3::Zero());
  for (std::size_t q = 0; q < n; ++q) {
    const Vec3& W = sol.w[q];
    const double Wn = W.norm(), c = chord[q];
    const double alpha = std::atan2(W.dot(nrm[q]), W.dot(a[q]));
    const PolarCoefficients cf = polar.at(alpha, rho * Wn * c / air_dynamic_viscosity);
    const Vec3 D = Wn > 0.0 ? Vec3(W / Wn) : Vec3::Zero();
    const Vec3 Lh = D.cross(span[q]);
    const double qd = 0.5 * rho * Wn * Wn * c * width[q];
    const Vec3 F = qd * (cf.cl * Lh + cf.cd * D);
    const Vec3 M = P[q].cross(F) + qd * c * cf.cm * span[q];
    if (!F.allFinite() || !M.allFinite())
      throw NonFiniteError("non-finite lifting-line load on strip " + std::to_string(q) + " " + where(s.step, s.t) +
                           " at " + vec_str(P[q]));
    L.panel_force[q] = F;
    L.panel_moment0[q] = M;
    L.force += F;
    L.moment0 += M;
  }
  s.loads = std::move(L);
}

void UvlmModel::compute_loads(UvlmState& s, const Kin& k, double dt) const {
  const int nc = grid_.nc, ns = grid_.ns;
  const bool sym = grid_.symmetric;
  auto id = [ns](int i, int j) { return static_cast<std::size_t>(i * (ns + 1) + j); };
  auto G = [&](int i, int j) -> double {
    if (i < 0 || j < 0 || j >= ns || i >= nc) return 0.0;
    return s.gamma(i * ns + j);
  };
  // all lattice lines (bound + wake), seen from the surface
  Lines all;
  add_lattice(all, nc, ns, k.ring.data(), s.gamma.data(), nullptr, sym);
  // the bound lattice's trailing-edge line above carries -Gamma_TE; the wake's front line adds
  // Gamma_w0, so the pair is the shed vorticity Gamma_w0 - Gamma_TE
  if (s.wake_rows > 0)
    add_lattice(all, s.wake_rows, ns, s.wake_nodes.data(), s.wake_gamma.data(),
                s.gamma_converted.data(), sym);
  struct Seg { Vec3 a, b; double g; int p1, p2; };
  std::vector<Seg> segs;
  for (int r = 0; r < nc; ++r)  // spanwise lines except the trailing edge
    for (int j = 0; j < ns; ++j)
      segs.push_back({k.ring[id(r, j)], k.ring[id(r, j + 1)], G(r, j) - G(r - 1, j), r * ns + j, -1});
  for (int r = 0; r < nc; ++r)
    for (int c = sym ? 1 : 0; c <= ns; ++c)
      segs.push_back({k.ring[id(r, c)], k.ring[id(r + 1, c)], G(r, c - 1) - G(r, c),
                      c > 0 ? r * ns + c - 1 : -1, c < ns ? r * ns + c : -1});
  std::vector<Vec3> mid(segs.size()), vb(segs.size());
  for (std::size_t q = 0; q < segs.size(); ++q) mid[q] = 0.5 * (segs[q].a + segs[q].b);
  {
    std::size_t q = 0;
    for (int r = 0; r < nc; ++r)
      for (int j = 0; j < ns; ++j, ++q) vb[q] = 0.5 * (k.ring_vel[id(r, j)] + k.ring_vel[id(r, j + 1)]);
    for (int r = 0; r < nc; ++r)
      for (int c = sym ? 1 : 0; c <= ns; ++c, ++q)
        vb[q] = 0.5 * (k.ring_vel[id(r, c)] + k.ring_vel[id(r + 1, c)]);
  }
  const auto u = induced(*eval_, all, guard_, &s.particles, sym, mid, s.external.get());
  const int n = nc * ns;
  Loads L;
  L.panel_force.assign(static_cast<std::size_t>(n), Vec3::Zero());
  L.panel_moment0.assign(static_cast<std::size_t>(n), Vec3::Zero());
  const double rho = opt_.density;
  for (std::size_t q = 0; q < segs.size(); ++q) {
    const Seg& sg = segs[q];
    if (sg.g == 0.0) continue;
    const Vec3 V = opt_.freestream_G + u[q] - vb[q];
    const Vec3 F = rho * sg.g * V.cross(sg.b - sg.a);
    const Vec3 M = mid[q].cross(F);
    const int both = (sg.p1 >= 0) + (sg.p2 >= 0);
    for (int p : {sg.p1, sg.p2})
      if (p >= 0) {
        L.panel_force[static_cast<std::size_t>(p)] += F / both;
        L.panel_moment0[static_cast<std::size_t>(p)] += M / both;
      }
  }
  if (s.gamma_history > 0) {
    Eigen::VectorXd rate = s.gamma_history >= 2
                               ? Eigen::VectorXd((3.0 * s.gamma - 4.0 * s.gamma_prev + s.gamma_prev2) / (2.0 * dt))
                               : Eigen::VectorXd((s.gamma - s.gamma_prev) / dt);
    for (int p = 0; p < n; ++p) {
      const std::size_t q = static_cast<std::size_t>(p);
      const Vec3 F = rho * rate(p) * k.area[q] * k.normal[q];
      L.panel_force[q] += F;
      L.panel_moment0[q] += k.centroid[q].cross(F);
    }
  }
  for (int p = 0; p < n; ++p) {
    const std::size_t q = static_cast<std::size_t>(p);
    if (!L.panel_force[q].allFinite() || !L.panel_moment0[q].allFinite())
      throw NonFiniteError("non-finite load on panel " + std::to_string(p) + " (chordwise " +
                           std::to_string(p / ns) + ", spanwise " + std::to_string(p % ns) + ") " +
                           where(s.step, s.t) + " at " + vec_str(k.centroid[q]));
    L.force += L.panel_force[q];
    L.moment0 += L.panel_moment0[q];
  }
  s.loads = std::move(L);
}

void UvlmModel::convect(UvlmState& s, const Kin& k_old, const Kin& k_new) const {
  std::vector<Vec3> old;
  convect_free(s, k_old, old);
  protect(s, old, k_old, k_new);
}

// The wake and the particles from t_n to t_n+1 by the velocities at t_n: depends on the state at
// t_n only (k_old), not on where the surface goes.
void UvlmModel::convect_free(UvlmState& s, const Kin& k_old, std::vector<Vec3>& old) const {
  const int nc = grid_.nc, ns = grid_.ns;
  const bool sym = grid_.symmetric;
  const double dt = opt_.dt;
  // every lattice line at t_n, seen from the wake (smoothed by the core radius)
  Lines all;
  add_lattice(all, nc, ns, k_old.ring.data(), s.gamma.data(), nullptr, sym);
  if (s.wake_rows > 0)
    add_lattice(all, s.wake_rows, ns, s.wake_nodes.data(), s.wake_gamma.data(),
                s.gamma_converted.data(), sym);
  // wake nodes: the old trailing-edge row (current ring row nc) is row 0 of the wake and leaves
  // the trailing edge; when the wake is empty it is created here
  const std::size_t w = static_cast<std::size_t>(ns + 1);
  if (s.wake_rows == 0) {
    s.wake_nodes.assign(w, Vec3::Zero());
    for (int j = 0; j <= ns; ++j) s.wake_nodes[static_cast<std::size_t>(j)] = k_old.ring[static_cast<std::size_t>(nc * (ns + 1) + j)];
    s.wake_u_prev.assign(w, Vec3::Zero());
    s.wake_has_prev.assign(w, 0);
  }
  const auto uw = induced(*eval_, all, sigma_, &s.particles, sym, s.wake_nodes, s.external.get());
  convect_nodes(s.wake_nodes, s.wake_u_prev, s.wake_has_prev, uw, opt_.freestream_G, dt, ns + 1,
                s.step + 1, s.t + dt);
  // particles
  ParticleSet& P = s.particles;
  const std::size_t np = P.size();
  old.clear();
  if (np == 0) return;
  std::vector<Vec3> up, da;
  particle_rates(*eval_, &all, sigma_, P, sym, opt_.freestream_G, up, da, s.external.get());
  old.resize(np);
  for (std::size_t i = 0; i < np; ++i) old[i] = Vec3(P.x[i], P.y[i], P.z[i]);
  update_particles(P, up, da, dt, opt_.kinematic_viscosity);
  check_particles(P, s.step + 1, s.t + dt, opt_.max_stretch);

}

// Surface protection for the step just convected: old are the particles' positions at t_n.
void UvlmModel::protect(UvlmState& s, const std::vector<Vec3>& old, const Kin& k_old, const Kin& k_new) const {
  const int nc = grid_.nc, ns = grid_.ns;
  ParticleSet& P = s.particles;
  const std::size_t np = P.size();
  if (np == 0) return;
  // reflect particles whose step crosses a surface panel
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  double hmax = 0.0;
  for (const Kin* k : {&k_old, &k_new})
    for (const auto& p : k->nodes) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j < ns; ++j) {
      const auto& N = k_new.nodes;
      hmax = std::max(hmax, (N[static_cast<std::size_t>((i + 1) * (ns + 1) + j + 1)] -
                             N[static_cast<std::size_t>(i * (ns + 1) + j)]).norm());
    }
  auto idn = [ns](int i, int j) { return static_cast<std::size_t>(i * (ns + 1) + j); };
  auto in_tri = [](const Vec3& f, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n) {
    return (b - a).cross(f - a).dot(n) >= 0 && (c - b).cross(f - b).dot(n) >= 0 &&
           (a - c).cross(f - c).dot(n) >= 0;
  };
  // each particle on its own (those near the body cost more: dynamic chunks); the count summed
  long reflected = 0;
  const long npl = static_cast<long>(np);
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : reflected) if (npl >= 256)
  for (long ql = 0; ql < npl; ++ql) {
    const std::size_t q = static_cast<std::size_t>(ql);
    Vec3 xn(P.x[q], P.y[q], P.z[q]);
    const Vec3& xo = old[q];
    const double pad = hmax + (xn - xo).norm();
    if ((xn.array() < lo.array() - pad).any() || (xn.array() > hi.array() + pad).any()) continue;
    for (int p = 0; p < nc * ns; ++p) {
      const std::size_t pp = static_cast<std::size_t>(p);
      const double d_old = (xo - k_old.centroid[pp]).dot(k_old.normal[pp]);
      const double d_new = (xn - k_new.centroid[pp]).dot(k_new.normal[pp]);
      if (!(d_old * d_new < 0.0)) continue;
      const int i = p / ns, j = p % ns;
      const Vec3& n = k_new.normal[pp];
      const Vec3 f = xn - d_new * n;
      const auto& N = k_new.nodes;
      const Vec3 &a = N[idn(i, j)], &b = N[idn(i + 1, j)], &c = N[idn(i + 1, j + 1)], &d = N[idn(i, j + 1)];
      // panel corners a(i,j) b(i+1,j) c(i+1,j+1) d(i,j+1) wind counter-clockwise about +n
      if (!(in_tri(f, a, b, c, n) || in_tri(f, a, c, d, n))) continue;
      xn -= 2.0 * d_new * n;
      P.x[q] = xn.x();
      P.y[q] = xn.y();
      P.z[q] = xn.z();
      ++reflected;
      break;
    }
  }
  s.particles_reflected += reflected;
}

void UvlmModel::convert_last_row(UvlmState& s) const {
  s.particles_created += convert_oldest_row(grid_.ns, grid_.symmetric, sigma_, s.wake_rows, s.wake_nodes,
                                            s.wake_u_prev, s.wake_has_prev, s.wake_gamma,
                                            s.gamma_converted, s.particles);
}

SteadySolution UvlmModel::solve_steady(const FrameMotion& m) const {
  if (opt_.polar)
    throw std::logic_error("UvlmModel::solve_steady: the vortex lattice's steady solution; lifting lines have "
                           "solve_lifting_line (lifting_line.hpp)");
  const int nc = grid_.nc, ns = grid_.ns;
  std::vector<Vec3> vel;
  const auto nodes = frame_nodes(m, vel);
  const Kin k = kinematics(nodes, vel);
  Eigen::MatrixXd A = influence(k);
  const Vec3 e = opt_.freestream_G.normalized();
  const double span = std::fabs(grid_.node(0, ns).y() - grid_.node(0, 0).y());
  const double Lw = 1000.0 * (span + cref_);
  UvlmState s;
  s.particles = ParticleSet(0);
  s.wake_rows = 1;
  s.wake_nodes.resize(static_cast<std::size_t>(2 * (ns + 1)));
  for (int j = 0; j <= ns; ++j) {
    const Vec3 te = k.ring[static_cast<std::size_t>(nc * (ns + 1) + j)];
    s.wake_nodes[static_cast<std::size_t>(j)] = te;
    s.wake_nodes[static_cast<std::size_t>(ns + 1 + j)] = te + Lw * e;
  }
  // the frozen wake row of strip j carries Gamma of the trailing-edge panel (nc-1, j)
  for (int j = 0; j < ns; ++j) {
    Lines one;
    std::vector<double> g(static_cast<std::size_t>(ns), 0.0);
    g[static_cast<std::size_t>(j)] = 1.0;
    add_lattice(one, 1, ns, s.wake_nodes.data(), g.data(), nullptr, grid_.symmetric);
    const auto u = induced(*eval_, one, guard_, nullptr, grid_.symmetric, k.colloc);
    for (int p = 0; p < nc * ns; ++p)
      A(p, (nc - 1) * ns + j) += u[static_cast<std::size_t>(p)].dot(k.normal[static_cast<std::size_t>(p)]);
  }
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
  if (!(lu.rcond() > 1e-14)) throw GeometryError("wing.aero_mesh", "steady influence matrix is singular");
  Eigen::VectorXd rhs(nc * ns);
  for (int p = 0; p < nc * ns; ++p) {
    const std::size_t q = static_cast<std::size_t>(p);
    rhs(p) = -(opt_.freestream_G - k.colloc_vel[q]).dot(k.normal[q]);
  }
  s.gamma = lu.solve(rhs);
  s.wake_gamma.resize(static_cast<std::size_t>(ns));
  for (int j = 0; j < ns; ++j) s.wake_gamma[static_cast<std::size_t>(j)] = s.gamma((nc - 1) * ns + j);
  s.gamma_converted.assign(static_cast<std::size_t>(ns), 0.0);
  s.gamma_history = 0;
  compute_loads(s, k, opt_.dt);
  return SteadySolution{s.gamma, s.loads};
}

std::vector<StripLoad> UvlmModel::strip_loads(const Loads& l) const {
  const int nc = grid_.nc, ns = grid_.ns;
  std::vector<StripLoad> out(static_cast<std::size_t>(ns));
  for (int j = 0; j < ns; ++j) {
    StripLoad& s = out[static_cast<std::size_t>(j)];
    const double y0 = grid_.node(0, j).y(), y1 = grid_.node(0, j + 1).y();
    s.y = 0.5 * (y0 + y1);
    s.width = std::fabs(y1 - y0);
    s.chord = 0.5 * ((grid_.node(nc, j) - grid_.node(0, j)).norm() +
                     (grid_.node(nc, j + 1) - grid_.node(0, j + 1)).norm());
    for (int i = 0; i < nc; ++i) {
      s.force_per_span += l.panel_force[static_cast<std::size_t>(i * ns + j)];
      s.moment0_per_span += l.panel_moment0[static_cast<std::size_t>(i * ns + j)];
    }
    s.force_per_span /= s.width;
    s.moment0_per_span /= s.width;
  }
  return out;
}

std::vector<Vec3> UvlmModel::velocity_at(const UvlmState& s, const std::vector<Vec3>& pts) const {
  const Kin k = kinematics(s.nodes, s.node_velocity);
  Lines all;
  add_lattice(all, grid_.nc, grid_.ns, k.ring.data(), s.gamma.data(), nullptr, grid_.symmetric);
  if (s.wake_rows > 0)
    add_lattice(all, s.wake_rows, grid_.ns, s.wake_nodes.data(), s.wake_gamma.data(),
                s.gamma_converted.data(), grid_.symmetric);
  auto u = induced(*eval_, all, sigma_, &s.particles, grid_.symmetric, pts);
  for (auto& v : u) v += opt_.freestream_G;
  return u;
}

void advance_particles(ParticleSet& p, const InducedVelocity& ev, const ParticleStep& o) {
  std::vector<Vec3> u, da;
  particle_rates(ev, nullptr, 0.0, p, o.mirror_y, o.freestream, u, da);
  update_particles(p, u, da, o.dt, o.kinematic_viscosity);
  check_particles(p, -1, 0.0, o.max_stretch);
}

}  // namespace swirl::aero

namespace swirl::aero {

ConvectedWake UvlmModel::convect_wake(const UvlmState& s) const {
  UvlmState tmp = s;
  std::vector<Vec3> old;
  convect_free(tmp, kinematics(s.nodes, s.node_velocity), old);
  return convected(tmp, s.step, s.t, std::move(old));
}

void UvlmModel::advance(UvlmState& s, const std::vector<Vec3>& nodes_G, const std::vector<Vec3>& vel_G,
                        const ConvectedWake& wake) const {
  step_impl(s, nodes_G, vel_G, nullptr, &wake);
}

}  // namespace swirl::aero
