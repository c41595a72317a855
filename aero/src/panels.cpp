#include "swirl/aero/panels.hpp"
#include "swirl/aero/kernels.hpp"
#include "panel_detail.hpp"
#include "wake_detail.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <omp.h>
#include <stdexcept>

namespace swirl::aero {

using namespace panel_detail;

using namespace detail;

struct PanelModel::Pose {
  std::vector<Vec3> nodes, vel;  // thick grid nodes and their velocities
  PanelGeometry g;
  std::vector<Vec3> centre_vel;
  std::vector<Vec3> te, te_end;  // ns+1: trailing-edge nodes and the implicit panels' end nodes
};

}  // namespace swirl::aero
// A factorisation with the matrix it factorises, its 1-norm and its condition estimate (for the
// test that lets it solve a nearby system, PanelModel::solve_system).
struct swirl::aero::PanelFactor {
  Eigen::MatrixXd D;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  double norm1 = 0.0, rcond = 0.0;
};
namespace swirl::aero {

// The doublet system (body doublets + implicit wake panels) D mu = rhs and the source matrix S.
// factor: D's own factorisation (exact), or a kept one of an earlier D (then D is held for the
// refinement's residuals).
struct PanelModel::System {
  std::shared_ptr<const PanelFactor> factor;
  bool exact = false;
  Eigen::MatrixXd D;
  Eigen::MatrixXd S;
};

namespace {

double norm1(const Eigen::MatrixXd& A) { return A.cwiseAbs().colwise().sum().maxCoeff(); }

// The rows of an n-row matrix in blocks for the threads, each a whole number of 64-row chunks
// (the widest chunk of Eigen's matrix-vector kernel) but the last: every row then goes through
// the same code path as in one product of the whole matrix, so the blocks' results equal it bit
// for bit. f(r0, rows) for each block, on the threads; one block when small or already parallel.
template <class F>
void row_blocks(Eigen::Index n, F&& f) {
  constexpr Eigen::Index kChunk = 64;
  const Eigen::Index chunks = (n + kChunk - 1) / kChunk;
  const int T = omp_in_parallel() ? 1 : static_cast<int>(std::min<Eigen::Index>(omp_get_max_threads(), chunks / 2));
  if (T < 2) {
    f(Eigen::Index{0}, n);
    return;
  }
#pragma omp parallel for schedule(static) num_threads(T)
  for (int t = 0; t < T; ++t) {
    const Eigen::Index r0 = std::min(n, kChunk * (chunks * t / T)), r1 = std::min(n, kChunk * (chunks * (t + 1) / T));
    if (r1 > r0) f(r0, r1 - r0);
  }
}

// y = b - A x (A x when b is null), by row blocks on the threads
Eigen::VectorXd residual(const Eigen::VectorXd* b, const Eigen::MatrixXd& A, const Eigen::VectorXd& x) {
  Eigen::VectorXd y(A.rows());
  row_blocks(A.rows(), [&](Eigen::Index r0, Eigen::Index m) {
    if (b)
      y.segment(r0, m) = b->segment(r0, m) - A.middleRows(r0, m) * x;
    else
      y.segment(r0, m).noalias() = A.middleRows(r0, m) * x;
  });
  return y;
}

// |A - B|_1 and |A|_inf, the columns' and the rows' absolute sums by blocks on the threads
double norm1_difference(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::RowVectorXd col(A.cols());
  row_blocks(A.cols(), [&](Eigen::Index c0, Eigen::Index m) {
    col.segment(c0, m) = (A.middleCols(c0, m) - B.middleCols(c0, m)).cwiseAbs().colwise().sum();
  });
  return col.maxCoeff();
}
double norm_inf(const Eigen::MatrixXd& A) {
  Eigen::VectorXd row(A.rows());
  row_blocks(A.rows(), [&](Eigen::Index r0, Eigen::Index m) { row.segment(r0, m) = A.middleRows(r0, m).cwiseAbs().rowwise().sum(); });
  return row.maxCoeff();
}

std::shared_ptr<const PanelFactor> factorise(const Eigen::MatrixXd& D, double& rcond) {
  auto f = std::make_shared<PanelFactor>();
  f->D = D;
  f->lu.compute(D);
  f->norm1 = norm1(D);
  f->rcond = f->lu.rcond();
  rcond = f->rcond;
  return f;
}

}  // namespace
struct PanelModel::Lazy {
  std::once_flag once;
  System sys;
};

PanelModel::PanelModel(SurfaceGrid thick, PanelOptions options, std::shared_ptr<const InducedVelocity> ev)
    : grid_(std::move(thick)), opt_(options), eval_(std::move(ev)) {
  check_grid(grid_);
  if (!eval_) eval_ = std::make_shared<DirectEvaluator>();
  if (!(opt_.freestream_G.norm() > 0.0)) throw std::invalid_argument("panels: the free stream must not be zero");
  if (!(opt_.dt > 0.0)) throw std::invalid_argument("panels: dt must be positive");
  if (opt_.panel_rows < 1) throw std::invalid_argument("panels: at least one wake panel row");
  if (!(opt_.max_stretch == 0.0 || opt_.max_stretch > 1.0))
    throw std::invalid_argument("panels: max_stretch must be 0 (no limit) or above 1");
  if (!(opt_.near_wake_length >= 0.0)) throw std::invalid_argument("panels: near_wake_length must be >= 0");
  mesh_ = panel_mesh(grid_);
  geo_ = panel_geometry(mesh_, grid_.nodes);
  const int nc = grid_.nc / 2, ns = grid_.ns;
  double chord_sum = 0.0;
  for (int j = 0; j <= ns; ++j) chord_sum += (grid_.node(nc, j) - grid_.node(0, j)).norm();
  cref_ = chord_sum / (ns + 1);
  area_ = 0.0;
  for (int j = 0; j < ns; ++j) {  // planform of the mean line: leading edge to trailing edge
    const Vec3 d1 = grid_.node(0, j + 1) - grid_.node(nc, j);
    const Vec3 d2 = grid_.node(nc, j + 1) - grid_.node(0, j);
    area_ += 0.5 * std::fabs(d1.cross(d2).z());
  }
  guard_ = 1e-6 * cref_;
  double span = 0.0;
  for (int j = 0; j < ns; ++j) span += (grid_.node(nc, j + 1) - grid_.node(nc, j)).norm();
  sigma_ = opt_.core_radius > 0.0 ? opt_.core_radius : std::max(opt_.freestream_G.norm() * opt_.dt, span / ns);
  implicit_length_ = 0.25 * opt_.freestream_G.norm() * opt_.dt;
  rows_ = detail::near_wake_rows(opt_.panel_rows, opt_.near_wake_length, cref_, opt_.freestream_G.norm() * opt_.dt);
  sys_B_ = std::make_shared<Lazy>();
}

const PanelModel::System& PanelModel::system_B() const {
  std::call_once(sys_B_->once, [this] {
    const std::vector<Vec3> zero(grid_.nodes.size(), Vec3::Zero());
    build_system(pose(grid_.nodes, zero), sys_B_->sys);
  });
  return sys_B_->sys;
}

void PanelModel::influence(const std::vector<Vec3>& pts, Eigen::MatrixXd& D, Eigen::MatrixXd& S,
                           const std::vector<int>* self) const {
  body_influence(mesh_, grid_.nodes, geo_, opt_.far_field_ratio, pts, D, S, self);
}

PanelModel::Pose PanelModel::pose(const std::vector<Vec3>& x, const std::vector<Vec3>& v) const {
  Pose p;
  p.nodes = x;
  p.vel = v;
  p.g = panel_geometry(mesh_, x);
  const int nb = mesh_.size(), ns = grid_.ns, nc2 = grid_.nc;
  p.centre_vel.resize(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) {
    const auto& q = mesh_.vertices[k];
    const auto& w = p.g.centre_weights[static_cast<std::size_t>(k)];  // the centre's own weights
    p.centre_vel[k] = w[0] * v[q[0]] + w[1] * v[q[1]] + w[2] * v[q[2]] + w[3] * v[q[3]];
  }
  auto id = [ns](int k, int j) { return static_cast<std::size_t>(k * (ns + 1) + j); };
  p.te.resize(static_cast<std::size_t>(ns + 1));
  p.te_end.resize(static_cast<std::size_t>(ns + 1));
  for (int j = 0; j <= ns; ++j) {
    const Vec3& te = x[id(nc2, j)];
    const Vec3 dir = ((te - x[id(nc2 - 1, j)]).normalized() + (x[id(0, j)] - x[id(1, j)]).normalized()).normalized();
    p.te[j] = te;
    p.te_end[j] = te + implicit_length_ * dir;
  }
  return p;
}

void PanelModel::build_system(const Pose& p, System& sys, std::shared_ptr<const PanelFactor> kept) const {
  const int nb = mesh_.size(), ns = grid_.ns, nc2 = grid_.nc;
  std::vector<int> self(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) self[k] = k;
  Eigen::MatrixXd D;
  body_influence(mesh_, p.nodes, p.g, opt_.far_field_ratio, p.g.centre, D, sys.S, &self);
#pragma omp parallel
  {
    std::vector<double> d(static_cast<std::size_t>(ns)), num, den, at;
#pragma omp for schedule(static)
    for (int i = 0; i < nb; ++i) {
      wake_strip_potentials(p.g.centre[i], p.te.data(), p.te_end.data(), ns, mesh_.symmetric, d.data(), num, den, at);
      for (int j = 0; j < ns; ++j) {
        D(i, mesh_.index(nc2 - 1, j)) += d[static_cast<std::size_t>(j)];
        D(i, mesh_.index(0, j)) -= d[static_cast<std::size_t>(j)];
      }
    }
  }
  if (kept) {
    sys.factor = std::move(kept);
    sys.exact = false;
    sys.D = std::move(D);
    return;
  }
  double rc = 0.0;
  sys.factor = factorise(D, rc);
  sys.exact = true;
  if (!(rc > 1e-14))
    throw GeometryError("wing.aero_mesh", "the surface-panel influence matrix is singular (rcond " +
                                              std::to_string(rc) + ")");
}

// D mu = rhs with the system's factorisation: directly when it is D's own. Else, with the kept
// factorisation F of D_F, when D is close enough that it must be regular and F must serve,
//   delta = |D - D_F|_1 |D_F^-1|_1 <= 1/2,  |D_F^-1|_1 ~ 1 / (rcond_F |D_F|_1)
// (then |D^-1| <= 2 |D_F^-1|: D is as well conditioned as D_F within a factor of about 2, and the
// refinement contracts), by iterative refinement (mu += F^-1 (rhs - D mu)) until the backward
// error |rhs - D mu| / (|D| |mu| + |rhs|) (infinity norms) is at most 1e-13. D is factorised (and
// kept in the state) when delta is larger, when the refinement fails in 8 corrections, or after
// the solution when it took more than 4; a singular D is reported as before.
Eigen::VectorXd PanelModel::solve_system(UvlmState& s, const System& sys, const Eigen::VectorXd& rhs) const {
  if (sys.exact) return sys.factor->lu.solve(rhs);
  if (!rhs.allFinite()) return sys.factor->lu.solve(rhs);  // non-finite: solve() reports it
  constexpr int kMax = 8, kRefactor = 4;
  constexpr double kBackward = 1e-13;
  const PanelFactor& F = *sys.factor;
  const double delta = norm1_difference(sys.D, F.D) / (F.rcond * F.norm1);
  Eigen::VectorXd mu;
  int corrections = 0;
  bool converged = false;
  if (delta <= 0.5) {
    const double dn = norm_inf(sys.D), bn = rhs.lpNorm<Eigen::Infinity>();
    mu = F.lu.solve(rhs);
    for (;;) {
      const Eigen::VectorXd r = residual(&rhs, sys.D, mu);
      if (!r.allFinite()) break;
      if (r.lpNorm<Eigen::Infinity>() <= kBackward * (dn * mu.lpNorm<Eigen::Infinity>() + bn)) {
        converged = true;
        break;
      }
      if (corrections == kMax) break;
      mu += F.lu.solve(r);
      ++corrections;
    }
    if (converged && corrections <= kRefactor) return mu;
  }
  double rc = 0.0;
  auto f = factorise(sys.D, rc);
  if (!(rc > 1e-14))
    throw NonFiniteError("the surface-panel influence matrix became singular (rcond " + std::to_string(rc) + ") " +
                         where(s.step, s.t));
  s.panel_factor = f;
  ++s.panel_factorisations;
  return converged ? mu : Eigen::VectorXd(f->lu.solve(rhs));
}

PanelSolution PanelModel::solve_steady() const {
  const int nb = mesh_.size(), ns = mesh_.ns, nc2 = mesh_.nc2;
  std::vector<int> self(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) self[k] = k;
  Eigen::MatrixXd D, S;
  influence(geo_.centre, D, S, &self);
  // frozen flat wake: one doublet panel per strip, trailing edge to far downstream along V_inf
  const Vec3 e = opt_.freestream_G.normalized();
  const double len = opt_.steady_wake_length > 0.0 ? opt_.steady_wake_length : 100.0 * cref_;
  for (int j = 0; j < ns; ++j) {
    const Vec3 a = grid_.node(nc2, j), b = grid_.node(nc2, j + 1);
    const int up = mesh_.index(nc2 - 1, j), lo = mesh_.index(0, j);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < nb; ++i) {
      const double d = wake_panel_potential(geo_.centre[i], a, b, a + len * e, b + len * e, mesh_.symmetric);
      D(i, up) += d;
      D(i, lo) -= d;
    }
  }
  PanelSolution s;
  s.sigma.resize(nb);
  for (int k = 0; k < nb; ++k) s.sigma[k] = -opt_.freestream_G.dot(geo_.normal[k]);
  const Eigen::VectorXd rhs = -(S * s.sigma);
  s.mu = D.partialPivLu().solve(rhs);
  if (!s.mu.allFinite()) throw std::runtime_error("panels: the steady doublet solution is not finite");
  s.wake_mu.resize(static_cast<std::size_t>(ns));
  for (int j = 0; j < ns; ++j) s.wake_mu[j] = s.mu[mesh_.index(nc2 - 1, j)] - s.mu[mesh_.index(0, j)];
  std::vector<Vec3> g;
  surface_gradient(geo_, grid_.nodes, s.mu, g);
  const double V2 = opt_.freestream_G.squaredNorm(), q = 0.5 * opt_.density * V2;
  s.surface_velocity.resize(static_cast<std::size_t>(nb));
  s.cp.resize(static_cast<std::size_t>(nb));
  s.panel_force.resize(static_cast<std::size_t>(nb));
  for (int i = 0; i < nb; ++i) {
    const Vec3& n = geo_.normal[i];
    const Vec3& w = opt_.freestream_G;
    s.surface_velocity[i] = w - n * n.dot(w) + g[i];
    s.cp[i] = 1.0 - s.surface_velocity[i].squaredNorm() / V2;
    s.panel_force[i] = -q * s.cp[i] * geo_.area[i] * n;
    s.force += s.panel_force[i];
    s.moment0 += geo_.centre[i].cross(s.panel_force[i]);
  }
  return s;
}

void PanelModel::surface_gradient(const PanelGeometry& geo, const std::vector<Vec3>& nodes, const Eigen::VectorXd& mu,
                                  std::vector<Vec3>& out) const {
  const int nb = mesh_.size(), ns = mesh_.ns, nc2 = mesh_.nc2, nc = nc2 / 2;
  const auto& c = geo.centre;
  out.assign(static_cast<std::size_t>(nb), Vec3::Zero());
  // derivative of mu along the surface through up to three panels (minus, centre, plus), at
  // arc-length distances h1, h2 (centroid to the shared edge's midpoint to the next centroid,
  // so that the path bends round the leading edge as the surface does): second order with both
  // neighbours, one-sided with one
  auto directional = [](bool has_m, double h1, double mm, double m0, bool has_p, double h2, double mp) {
    if (has_m && has_p) return (h1 * h1 * (mp - m0) - h2 * h2 * (mm - m0)) / (h1 * h2 * (h1 + h2));
    if (has_p) return (mp - m0) / h2;
    if (has_m) return (m0 - mm) / h1;
    return 0.0;
  };
  auto node = [&](int k, int j) -> const Vec3& { return nodes[static_cast<std::size_t>(k * (ns + 1) + j)]; };
  for (int i = 0; i < nb; ++i) {
    const Vec3& n = geo.normal[i];
    Vec3 g = Vec3::Zero();
    if (i < mesh_.surface_count()) {
      const int k = i / ns, j = i % ns;
      const Vec3 Ekm = 0.5 * (node(k, j) + node(k, j + 1)), Ekp = 0.5 * (node(k + 1, j) + node(k + 1, j + 1));
      const Vec3 Ejm = 0.5 * (node(k, j) + node(k + 1, j)), Ejp = 0.5 * (node(k, j + 1) + node(k + 1, j + 1));
      const Vec3& c0 = c[i];
      const bool km = k > 0, kp = k < nc2 - 1;
      const double hkm = km ? (c0 - Ekm).norm() + (Ekm - c[i - ns]).norm() : 0.0;
      const double hkp = kp ? (Ekp - c0).norm() + (c[i + ns] - Ekp).norm() : 0.0;
      const double dk = directional(km, hkm, km ? mu[i - ns] : 0.0, mu[i], kp, hkp, kp ? mu[i + ns] : 0.0);
      bool jm = j > 0;
      double hjm = 0.0, mjm = 0.0;
      if (j > 0) {
        hjm = (c0 - Ejm).norm() + (Ejm - c[i - 1]).norm();
        mjm = mu[i - 1];
      } else if (mesh_.symmetric) {  // the mirror panel across y = 0, the same strength
        jm = true;
        hjm = 2.0 * (c0 - Ejm).norm();
        mjm = mu[i];
      }
      const bool jp = j < ns - 1;
      const double hjp = jp ? (Ejp - c0).norm() + (c[i + 1] - Ejp).norm() : 0.0;
      const double dj = directional(jm, hjm, mjm, mu[i], jp, hjp, jp ? mu[i + 1] : 0.0);
      Eigen::Matrix3d M;
      M.row(0) = (Ekp - Ekm).normalized().transpose();
      M.row(1) = (Ejp - Ejm).normalized().transpose();
      M.row(2) = n.transpose();
      g = M.partialPivLu().solve(Vec3(dk, dj, 0.0));
    } else {  // caps: least squares over the neighbours in the tangent plane
      const bool tip = i < mesh_.root_cap_begin();
      const int ci = i - (tip ? mesh_.tip_cap_begin() : mesh_.root_cap_begin());
      const int js = tip ? ns - 1 : 0;
      int nbl[4] = {mesh_.index(nc + ci, js), mesh_.index(nc - 1 - ci, js), ci > 0 ? i - 1 : -1,
                    ci < nc - 1 ? i + 1 : -1};
      const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
      Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
      Eigen::Vector2d b = Eigen::Vector2d::Zero();
      for (int kk : nbl) {
        if (kk < 0) continue;
        const Vec3 d = c[kk] - c[i];
        const Eigen::Vector2d r(d.dot(t1), d.dot(t2));
        const double w = 1.0 / d.squaredNorm();
        A += w * r * r.transpose();
        b += w * r * (mu[kk] - mu[i]);
      }
      const Eigen::Vector2d x = A.ldlt().solve(b);
      g = x[0] * t1 + x[1] * t2;
    }
    out[i] = g;
  }
}

bool PanelModel::mirror_compatible(const FrameMotion& m) const {
  return detail::mirror_compatible(m, grid_.symmetric, cref_);
}

std::vector<Vec3> PanelModel::frame_nodes(const FrameMotion& m, std::vector<Vec3>& vel) const {
  return detail::frame_nodes(grid_.nodes, m, vel);
}

// Everything induced (no free stream) at points: body doublets as rings and body sources, wake
// panels (implicit and free) as rings with the converted row's line, particles; smoothed by the
// wake core. gradient: 9 per point, or null.
std::vector<Vec3> PanelModel::induced_all(const UvlmState& s, const Pose& p, const std::vector<Vec3>& pts,
                                          std::vector<double>* gradient, std::span<const SegmentSpan> more) const {
  const int ns = grid_.ns, nc2 = grid_.nc, nb = mesh_.size();
  const bool sym = grid_.symmetric;
  Lines L;
  add_lattice(L, nc2, ns, p.nodes.data(), s.gamma.data(), nullptr, sym);
  for (int k = mesh_.surface_count(); k < nb; ++k) {
    const auto& v = mesh_.vertices[k];
    const double g = s.gamma[k];
    L.add(p.nodes[v[0]], p.nodes[v[3]], g);
    L.add(p.nodes[v[3]], p.nodes[v[2]], g);
    L.add(p.nodes[v[2]], p.nodes[v[1]], g);
    L.add(p.nodes[v[1]], p.nodes[v[0]], g);
  }
  // the wake: trailing-edge row, then the wake rows (row 0 the implicit panels' end)
  std::vector<Vec3> W(p.te);
  W.insert(W.end(), s.wake_nodes.begin(), s.wake_nodes.end());
  std::vector<double> G(static_cast<std::size_t>(ns));
  for (int j = 0; j < ns; ++j) G[j] = s.gamma[mesh_.index(nc2 - 1, j)] - s.gamma[mesh_.index(0, j)];
  G.insert(G.end(), s.wake_gamma.begin(), s.wake_gamma.end());
  add_lattice(L, s.wake_rows + 1, ns, W.data(), G.data(), s.gamma_converted.data(), sym);

  const std::size_t n = pts.size();
  SoA t(pts);
  std::vector<double> grad;
  if (gradient) grad.assign(9 * n, 0.0);
  SourceSpan S;
  S.segments = L.span(sigma_);
  S.particles = particle_span(s.particles);
  S.mirror_y = sym;
  S.more_segments = more;
  eval_->evaluate(S, TargetSpan{t.x, t.y, t.z, t.u, t.v, t.w, grad});
  std::vector<Vec3> u(n);
  // the body's sources: every panel as a point source (their treecode, source_tree.hpp), then,
  // for the panels within far_field_ratio diameters, the closer forms in place of the point
  const bool have_sources = s.source.size() == nb;
  std::vector<double> sigma_k(static_cast<std::size_t>(nb), 0.0);
  if (have_sources)
    for (int k = 0; k < nb; ++k) sigma_k[k] = s.source[k];
  const SourcePanels src(mesh_, p.nodes, p.g, sigma_k, opt_.far_field_ratio, sigma_);
#pragma omp parallel
  {
    SourcePanels::Scratch work;
#pragma omp for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
      Vec3 ui = t.vel(i);
      if (have_sources) {
        double* gi = gradient ? &grad[9 * i] : nullptr;
        double us[3] = {0, 0, 0};
        src.add(pts[i], us, gi, work);
        ui += Vec3(us[0], us[1], us[2]);
      }
      u[i] = ui;
    }
  }
  if (gradient) *gradient = std::move(grad);
  return u;
}

void PanelModel::solve(UvlmState& s, const Pose& p, const System& sys) const {
  const int nb = mesh_.size(), ns = grid_.ns;
  const bool sym = grid_.symmetric;
  // the rotational part seen by the surface: particles and the converted row's line
  Lines rot;
  if (s.wake_rows > 0)
    for (int j = 0; j < ns; ++j) {
      const std::size_t R = static_cast<std::size_t>(s.wake_rows) * static_cast<std::size_t>(ns + 1);
      rot.add(s.wake_nodes[R + j], s.wake_nodes[R + j + 1], s.gamma_converted[j]);
    }
  auto ue = induced(*eval_, rot, guard_, &s.particles, sym, p.g.centre);
  // the external field: part of the onset flow, and of Bernoulli's reference (loads)
  std::vector<Vec3> ux(ue.size(), Vec3::Zero());
  if (s.external) s.external->add_velocity(p.g.centre, ux);
  for (std::size_t k = 0; k < ue.size(); ++k) ue[k] += ux[k];
  Eigen::VectorXd sigma(nb);
  for (int k = 0; k < nb; ++k) sigma[k] = (p.centre_vel[k] - opt_.freestream_G - ue[k]).dot(p.g.normal[k]);
  Eigen::VectorXd rhs = -residual(nullptr, sys.S, sigma);
  // the free wake rows' doublets
  wake_rows_potential(p.g.centre, s.wake_nodes, s.wake_rows, ns, s.wake_gamma, sym, opt_.far_field_ratio, rhs);
  const Eigen::VectorXd mu = solve_system(s, sys, rhs);
  for (int k = 0; k < nb; ++k)
    if (!std::isfinite(mu[k]))
      throw NonFiniteError("non-finite doublet strength on surface panel " + std::to_string(k) + " " +
                           where(s.step, s.t) + " at " + vec_str(p.g.centre[k]));
  if (s.gamma.size() == nb) {
    s.gamma_prev2 = s.gamma_prev;
    s.gamma_prev = s.gamma;
    s.gamma_history = std::min(2, s.gamma_history + 1);
  }
  s.gamma = mu;
  s.source = sigma;
  loads(s, p, ue, ux);
}

void PanelModel::loads(UvlmState& s, const Pose& p, const std::vector<Vec3>& ue, const std::vector<Vec3>& ux) const {
  const int nb = mesh_.size();
  std::vector<Vec3> g;
  surface_gradient(p.g, p.nodes, s.gamma, g);
  Eigen::VectorXd rate = Eigen::VectorXd::Zero(nb);
  const double dt = opt_.dt;
  if (s.gamma_history >= 2) rate = (3.0 * s.gamma - 4.0 * s.gamma_prev + s.gamma_prev2) / (2.0 * dt);
  else if (s.gamma_history == 1) rate = (s.gamma - s.gamma_prev) / dt;
  const double rho = opt_.density, q = 0.5 * rho * opt_.freestream_G.squaredNorm();
  Loads L;
  L.panel_force.resize(static_cast<std::size_t>(nb));
  L.panel_moment0.resize(static_cast<std::size_t>(nb));
  L.panel_cp.resize(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) {
    const Vec3& n = p.g.normal[k];
    const Vec3 w = opt_.freestream_G + ue[k] - p.centre_vel[k];
    const Vec3 vt = w - n * n.dot(w) + g[k];
    const Vec3 kin = opt_.freestream_G + ux[k] - p.centre_vel[k];
    const double dp = rho * (0.5 * kin.squaredNorm() - 0.5 * vt.squaredNorm() - rate[k]);
    const Vec3 F = -dp * p.g.area[k] * n;
    if (!F.allFinite())
      throw NonFiniteError("non-finite pressure on surface panel " + std::to_string(k) + " " + where(s.step, s.t) +
                           " at " + vec_str(p.g.centre[k]));
    L.panel_cp[k] = dp / q;
    L.panel_force[k] = F;
    L.panel_moment0[k] = p.g.centre[k].cross(F);
    L.force += F;
    L.moment0 += L.panel_moment0[k];
  }
  s.loads = std::move(L);
}

UvlmState PanelModel::start(const FrameMotion& m, double t0, std::shared_ptr<const ExternalField> external) const {
  UvlmState s;
  s.external = std::move(external);
  s.t = t0;
  s.step = 0;
  s.particles = ParticleSet(opt_.particle_capacity);
  s.nodes = frame_nodes(m, s.node_velocity);
  const Pose p = pose(s.nodes, s.node_velocity);
  const int ns = grid_.ns;
  s.gamma_converted.assign(static_cast<std::size_t>(ns), 0.0);
  s.wake_rows = 0;
  s.wake_nodes = p.te_end;
  s.wake_u_prev.assign(p.te_end.size(), Vec3::Zero());
  s.wake_has_prev.assign(p.te_end.size(), 0);
  // no strengths yet: solve() keeps no history, and the loads have no d mu/dt (impulsive start)
  s.gamma_history = 0;
  if (mirror_compatible(m)) {
    solve(s, p, system_B());
  } else {
    System sys;
    build_system(p, sys);
    solve(s, p, sys);
    if (opt_.keep_factorisation) s.panel_factor = sys.factor;
    ++s.panel_factorisations;
  }
  return s;
}

void PanelModel::advance(UvlmState& s, const FrameMotion& m_next) const {
  std::vector<Vec3> vel;
  const auto nodes = frame_nodes(m_next, vel);
  step_impl(s, nodes, vel, mirror_compatible(m_next), nullptr);
}

void PanelModel::advance(UvlmState& s, const std::vector<Vec3>& nodes_G, const std::vector<Vec3>& vel_G) const {
  check_surface_motion(grid_, nodes_G, vel_G, s.step + 1, s.t + opt_.dt, "panels");
  step_impl(s, nodes_G, vel_G, false, nullptr);
}

void PanelModel::advance(UvlmState& s, const FrameMotion& m_next, const ConvectedWake& wake) const {
  std::vector<Vec3> vel;
  const auto nodes = frame_nodes(m_next, vel);
  step_impl(s, nodes, vel, mirror_compatible(m_next), &wake);
}

ConvectedWake PanelModel::convect_wake(const UvlmState& s) const {
  UvlmState tmp = s;
  std::vector<Vec3> old;
  convect_free(tmp, pose(s.nodes, s.node_velocity), old);
  return convected(tmp, s.step, s.t, std::move(old));
}

void PanelModel::advance(UvlmState& s, const std::vector<Vec3>& nodes_G, const std::vector<Vec3>& vel_G,
                         const ConvectedWake& wake) const {
  check_surface_motion(grid_, nodes_G, vel_G, s.step + 1, s.t + opt_.dt, "panels");
  step_impl(s, nodes_G, vel_G, false, &wake);
}

void PanelModel::step_impl(UvlmState& s, const std::vector<Vec3>& nodes, const std::vector<Vec3>& vel, bool rigid,
                           const ConvectedWake* cw) const {
  const int ns = grid_.ns, nc2 = grid_.nc;
  const Pose p_old = pose(s.nodes, s.node_velocity);
  const Pose p_new = pose(nodes, vel);
  const long step = s.step + 1;
  const double t = s.t + opt_.dt;
  std::vector<Vec3> old;
  if (cw) {
    if (cw->step != s.step || cw->t != s.t)
      throw std::logic_error("PanelModel::advance: the convected wake belongs to another step");
    s.wake_nodes = cw->wake_nodes;
    s.wake_u_prev = cw->wake_u_prev;
    s.wake_has_prev = cw->wake_has_prev;
    s.particles = cw->particles;
    old = cw->old_positions;
  } else {
    convect_free(s, p_old, old);
  }
  protect(s, old, p_old, p_new);

  // the body moves; the implicit panels' old end row is free now, carrying mu_w(t_n), and a new
  // end row is attached
  s.nodes = nodes;
  s.node_velocity = vel;
  const std::size_t w = static_cast<std::size_t>(ns + 1);
  s.wake_nodes.insert(s.wake_nodes.begin(), p_new.te_end.begin(), p_new.te_end.end());
  s.wake_u_prev.insert(s.wake_u_prev.begin(), w, Vec3::Zero());
  s.wake_has_prev.insert(s.wake_has_prev.begin(), w, 0);
  std::vector<double> shed(static_cast<std::size_t>(ns));
  for (int j = 0; j < ns; ++j) shed[j] = s.gamma[mesh_.index(nc2 - 1, j)] - s.gamma[mesh_.index(0, j)];
  s.wake_gamma.insert(s.wake_gamma.begin(), shed.begin(), shed.end());
  s.wake_rows += 1;
  if (opt_.particles && s.wake_rows > rows_)
    s.particles_created += convert_oldest_row(ns, grid_.symmetric, sigma_, s.wake_rows, s.wake_nodes, s.wake_u_prev,
                                              s.wake_has_prev, s.wake_gamma, s.gamma_converted, s.particles);
  s.particles_deleted += delete_outside_box(s.particles, s.nodes, opt_.freestream_G, opt_.box_length);
  s.step = step;
  s.t = t;
  if (rigid) {
    solve(s, p_new, system_B());
  } else {
    // a kept factorisation (the last one, or the body frame's at the start) solves the new system
    // by iterative refinement (solve_system); without one, or keep_factorisation false, D's own
    System sys;
    try {
      std::shared_ptr<const PanelFactor> kept;
      if (opt_.keep_factorisation) kept = s.panel_factor ? s.panel_factor : system_B().factor;
      if (kept && kept->lu.rows() != mesh_.size()) kept = nullptr;
      build_system(p_new, sys, kept);
    } catch (const GeometryError&) {
      throw NonFiniteError("the surface-panel influence matrix became singular " + where(step, t));
    }
    if (sys.exact) {
      if (opt_.keep_factorisation) s.panel_factor = sys.factor;
      ++s.panel_factorisations;
    }
    solve(s, p_new, sys);
  }
}

// The wake and the particles from t_n to t_n+1 by the velocities at t_n.
void PanelModel::convect_free(UvlmState& s, const Pose& p, std::vector<Vec3>& old) const {
  const double dt = opt_.dt;
  // the external field's segments, when it is segments alone, go into the same evaluations
  std::vector<SegmentSpan> more;
  const bool merged = s.external && s.external->segment_spans(more, grid_.symmetric);
  auto uw = induced_all(s, p, s.wake_nodes, nullptr, more);
  if (s.external && !merged) s.external->add_velocity(s.wake_nodes, uw);
  convect_nodes(s.wake_nodes, s.wake_u_prev, s.wake_has_prev, uw, opt_.freestream_G, dt, grid_.ns + 1, s.step + 1,
                s.t + dt);
  ParticleSet& P = s.particles;
  const std::size_t np = P.size();
  old.clear();
  if (np == 0) return;
  std::vector<Vec3> X(np);
  for (std::size_t i = 0; i < np; ++i) X[i] = Vec3(P.x[i], P.y[i], P.z[i]);
  std::vector<double> grad;
  auto ui = induced_all(s, p, X, &grad, more);
  if (s.external && !merged) s.external->add_rates(P, ui, grad);
  std::vector<Vec3> up(np), da(np);
  for (std::size_t i = 0; i < np; ++i) {
    up[i] = opt_.freestream_G + ui[i];
    const double* G = &grad[9 * i];
    const Vec3 a(P.ax[i], P.ay[i], P.az[i]);
    for (int r = 0; r < 3; ++r) da[i](r) = G[0 * 3 + r] * a(0) + G[1 * 3 + r] * a(1) + G[2 * 3 + r] * a(2);
  }
  old = X;
  update_particles(P, up, da, dt, opt_.kinematic_viscosity);
  check_particles(P, s.step + 1, s.t + dt, opt_.max_stretch);
}

void PanelModel::protect(UvlmState& s, const std::vector<Vec3>& old, const Pose& p_old, const Pose& p_new) const {
  ParticleSet& P = s.particles;
  const std::size_t np = std::min(P.size(), old.size());
  if (np == 0) return;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Pose* q : {&p_old, &p_new})
    for (const auto& x : q->nodes) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
  double hmax = 0.0;
  for (double d : p_new.g.diameter) hmax = std::max(hmax, d);
  auto in_tri = [](const Vec3& f, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n) {
    return (b - a).cross(f - a).dot(n) >= 0 && (c - b).cross(f - b).dot(n) >= 0 && (a - c).cross(f - c).dot(n) >= 0;
  };
  const int nb = mesh_.size();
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
    for (int k = 0; k < nb; ++k) {
      const double d_old = (xo - p_old.g.centre[k]).dot(p_old.g.normal[k]);
      const double d_new = (xn - p_new.g.centre[k]).dot(p_new.g.normal[k]);
      if (!(d_old > 0.0 && d_new < 0.0)) continue;  // from outside to inside
      const Vec3& n = p_new.g.normal[k];
      const Vec3 f = xn - d_new * n;
      const auto& v = mesh_.vertices[k];
      const auto& N = p_new.nodes;
      if (!(in_tri(f, N[v[0]], N[v[1]], N[v[2]], n) || in_tri(f, N[v[0]], N[v[2]], N[v[3]], n))) continue;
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

std::vector<StripLoad> PanelModel::strip_loads(const Loads& l) const {
  const int nc2 = grid_.nc, nc = nc2 / 2, ns = grid_.ns;
  std::vector<StripLoad> out(static_cast<std::size_t>(ns));
  for (int j = 0; j < ns; ++j) {
    StripLoad& s = out[static_cast<std::size_t>(j)];
    const double y0 = grid_.node(nc, j).y(), y1 = grid_.node(nc, j + 1).y();
    s.y = 0.5 * (y0 + y1);
    s.width = std::fabs(y1 - y0);
    s.chord = 0.5 * ((grid_.node(nc, j) - grid_.node(0, j)).norm() + (grid_.node(nc, j + 1) - grid_.node(0, j + 1)).norm());
    for (int k = 0; k < nc2; ++k) {
      s.force_per_span += l.panel_force[static_cast<std::size_t>(mesh_.index(k, j))];
      s.moment0_per_span += l.panel_moment0[static_cast<std::size_t>(mesh_.index(k, j))];
    }
  }
  for (int k = mesh_.surface_count(); k < mesh_.size(); ++k) {
    StripLoad& s = out[static_cast<std::size_t>(k < mesh_.root_cap_begin() ? ns - 1 : 0)];
    s.force_per_span += l.panel_force[static_cast<std::size_t>(k)];
    s.moment0_per_span += l.panel_moment0[static_cast<std::size_t>(k)];
  }
  for (auto& s : out) {
    s.force_per_span /= s.width;
    s.moment0_per_span /= s.width;
  }
  return out;
}

std::vector<Vec3> PanelModel::velocity_at(const UvlmState& s, const std::vector<Vec3>& pts) const {
  auto u = induced_all(s, pose(s.nodes, s.node_velocity), pts, nullptr);
  for (auto& v : u) v += opt_.freestream_G;
  return u;
}

}  // namespace swirl::aero
