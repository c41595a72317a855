#include "swirl/aero/panels.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace swirl::aero {

namespace {

constexpr double inv4pi = 0.25 / std::numbers::pi;

Vec3 mirror(const Vec3& v) { return Vec3(v.x(), -v.y(), v.z()); }

// Doublet and source potential coefficients of one quadrilateral (two triangles v1 v2 v3 and
// v1 v3 v4) at p, or of its point far-field approximation.
struct Coeff {
  double d = 0.0, s = 0.0;
};

Coeff quad_coeff(const Vec3& p, const Vec3& v1, const Vec3& v2, const Vec3& v3, const Vec3& v4,
                 const Vec3& centre, const Vec3& normal, double area, double far) {
  const Vec3 r = p - centre;
  const double rr = r.norm();
  if (far > 0.0 && rr > far) return {area * normal.dot(r) * inv4pi / (rr * rr * rr), -area * inv4pi / rr};
  const TriangleInfluence a = triangle_influence(p, v1, v2, v3);
  const TriangleInfluence b = triangle_influence(p, v1, v3, v4);
  return {(a.solid_angle + b.solid_angle) * inv4pi, a.source_potential + b.source_potential};
}

}  // namespace

TriangleInfluence triangle_influence(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                     double smoothing) {
  TriangleInfluence out;
  const Vec3 nn = (b - a).cross(c - a);
  const double n2 = nn.norm();
  const double edge2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  if (!(n2 > 1e-14 * edge2)) return out;  // degenerate (a quadrilateral's collapsed edge)
  const Vec3 n = nn / n2;
  const Vec3 r1 = a - p, r2 = b - p, r3 = c - p;
  const double l1 = r1.norm(), l2 = r2.norm(), l3 = r3.norm();
  const double num = r1.dot(r2.cross(r3));
  const double den = l1 * l2 * l3 + r1.dot(r2) * l3 + r1.dot(r3) * l2 + r2.dot(r3) * l1;
  // van Oosterom & Strackee: tan(Omega/2) = num / den, with Omega > 0 where p sees the triangle
  // clockwise, i.e. on the side its right-handed normal points to.
  const double omega = -2.0 * std::atan2(num, den);
  out.solid_angle = omega;
  const double h = (p - a).dot(n);
  const double d2 = smoothing * smoothing;
  double edge_sum = 0.0;
  Vec3 edge_vec = Vec3::Zero();
  const Vec3* q[4] = {&a, &b, &c, &a};
  for (int e = 0; e < 3; ++e) {
    const Vec3 t = *q[e + 1] - *q[e];
    const double l = t.norm();
    if (!(l > 1e-12 * std::sqrt(edge2))) continue;
    const Vec3 m = (t / l).cross(n);  // outward in-plane normal of the edge
    const double Ra = std::sqrt((*q[e] - p).squaredNorm() + d2);
    const double Rb = std::sqrt((*q[e + 1] - p).squaredNorm() + d2);
    const double lo = std::max(Ra + Rb - l, 1e-14 * l);
    const double L = std::log((Ra + Rb + l) / lo);
    edge_sum += m.dot(*q[e] - p) * L;
    edge_vec += m * L;
  }
  out.source_potential = -inv4pi * (edge_sum - h * omega);
  out.source_velocity = inv4pi * (edge_vec + n * omega);
  return out;
}

PanelMesh panel_mesh(const SurfaceGrid& g) {
  if (g.nc < 2 || g.nc % 2 != 0 || g.ns < 1)
    throw GeometryError("nodes", "a thick surface grid needs an even number of chordwise panels around the section");
  PanelMesh m;
  m.nc2 = g.nc;
  m.ns = g.ns;
  m.symmetric = g.symmetric;
  const int nc = g.nc / 2;
  auto id = [&](int k, int j) { return k * (g.ns + 1) + j; };
  for (int j = 0; j < g.ns; ++j)
    for (int k = 0; k < g.nc; ++k) m.vertices.push_back({id(k, j), id(k + 1, j), id(k + 1, j + 1), id(k, j + 1)});
  for (int i = 0; i < nc; ++i) {  // tip cap, outward +y
    const int L0 = id(nc - i, g.ns), U0 = id(nc + i, g.ns), L1 = id(nc - i - 1, g.ns), U1 = id(nc + i + 1, g.ns);
    m.vertices.push_back({L0, U0, U1, L1});
  }
  if (!g.symmetric)
    for (int i = 0; i < nc; ++i) {  // root cap, outward -y
      const int L0 = id(nc - i, 0), U0 = id(nc + i, 0), L1 = id(nc - i - 1, 0), U1 = id(nc + i + 1, 0);
      m.vertices.push_back({L0, L1, U1, U0});
    }
  return m;
}

PanelGeometry panel_geometry(const PanelMesh& m, const std::vector<Vec3>& x) {
  PanelGeometry g;
  const std::size_t n = m.vertices.size();
  g.centre.resize(n);
  g.normal.resize(n);
  g.area.resize(n);
  g.diameter.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& v = m.vertices[k];
    const Vec3 &a = x[v[0]], &b = x[v[1]], &c = x[v[2]], &d = x[v[3]];
    const Vec3 nn = (c - a).cross(d - b);
    g.area[k] = 0.5 * nn.norm();
    g.normal[k] = nn.normalized();
    const double A1 = 0.5 * (b - a).cross(c - a).norm(), A2 = 0.5 * (c - a).cross(d - a).norm();
    g.centre[k] = (A1 * (a + b + c) + A2 * (a + c + d)) / (3.0 * (A1 + A2));
    double dia = 0.0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) dia = std::max(dia, (x[v[i]] - x[v[j]]).norm());
    g.diameter[k] = dia;
  }
  return g;
}

PanelModel::PanelModel(SurfaceGrid thick, PanelOptions options)
    : grid_(std::move(thick)), opt_(options) {
  check_grid(grid_);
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
  if (!(opt_.freestream_G.norm() > 0.0)) throw std::invalid_argument("panels: the free stream must not be zero");
}

void PanelModel::influence(const std::vector<Vec3>& pts, Eigen::MatrixXd& D, Eigen::MatrixXd& S,
                           const std::vector<int>* self) const {
  const int np = static_cast<int>(pts.size()), nb = mesh_.size();
  D.setZero(np, nb);
  S.setZero(np, nb);
  const auto& x = grid_.nodes;
  std::vector<std::array<Vec3, 4>> mv;
  if (mesh_.symmetric) {
    mv.resize(static_cast<std::size_t>(nb));
    for (int k = 0; k < nb; ++k) {
      const auto& v = mesh_.vertices[k];
      mv[k] = {mirror(x[v[0]]), mirror(x[v[3]]), mirror(x[v[2]]), mirror(x[v[1]])};
    }
  }
#pragma omp parallel for schedule(static)
  for (int i = 0; i < np; ++i) {
    const Vec3& p = pts[i];
    for (int k = 0; k < nb; ++k) {
      const auto& v = mesh_.vertices[k];
      const double far = opt_.far_field_ratio * geo_.diameter[k];
      Coeff c;
      if (self && (*self)[i] == k) {
        const TriangleInfluence a = triangle_influence(p, x[v[0]], x[v[1]], x[v[2]]);
        const TriangleInfluence b = triangle_influence(p, x[v[0]], x[v[2]], x[v[3]]);
        c = {-0.5, a.source_potential + b.source_potential};
      } else {
        c = quad_coeff(p, x[v[0]], x[v[1]], x[v[2]], x[v[3]], geo_.centre[k], geo_.normal[k], geo_.area[k], far);
      }
      if (mesh_.symmetric) {
        const auto& w = mv[k];
        const Coeff cm = quad_coeff(p, w[0], w[1], w[2], w[3], mirror(geo_.centre[k]), mirror(geo_.normal[k]),
                                    geo_.area[k], far);
        c.d += cm.d;
        c.s += cm.s;
      }
      D(i, k) = c.d;
      S(i, k) = c.s;
    }
  }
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
    const Vec3 fa = a + len * e, fb = b + len * e;
    const int up = mesh_.index(nc2 - 1, j), lo = mesh_.index(0, j);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < nb; ++i) {
      const Vec3& p = geo_.centre[i];
      double d = triangle_influence(p, a, fa, fb).solid_angle + triangle_influence(p, a, fb, b).solid_angle;
      if (mesh_.symmetric)
        d += triangle_influence(p, mirror(a), mirror(b), mirror(fb)).solid_angle +
             triangle_influence(p, mirror(a), mirror(fb), mirror(fa)).solid_angle;
      D(i, up) += d * inv4pi;
      D(i, lo) -= d * inv4pi;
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
  pressures(s, std::vector<Vec3>(static_cast<std::size_t>(nb), opt_.freestream_G));
  return s;
}

void PanelModel::pressures(PanelSolution& s, const std::vector<Vec3>& onset) const {
  const int nb = mesh_.size(), ns = mesh_.ns, nc2 = mesh_.nc2, nc = nc2 / 2;
  const auto& c = geo_.centre;
  const auto& mu = s.mu;
  s.surface_velocity.assign(static_cast<std::size_t>(nb), Vec3::Zero());
  s.cp.assign(static_cast<std::size_t>(nb), 0.0);
  s.panel_force.assign(static_cast<std::size_t>(nb), Vec3::Zero());

  // derivative of mu along a line of up to three points (minus, centre, plus)
  struct Dir {
    Vec3 a = Vec3::Zero();
    double d = 0.0;
    bool ok = false;
  };
  auto directional = [](const Vec3* cm, double mm, const Vec3& c0, double m0, const Vec3* cp, double mp) {
    Dir r;
    if (cm && cp) {
      const double h1 = (c0 - *cm).norm(), h2 = (*cp - c0).norm();
      r.d = (h1 * h1 * (mp - m0) - h2 * h2 * (mm - m0)) / (h1 * h2 * (h1 + h2));
      r.a = (*cp - *cm).normalized();
      r.ok = true;
    } else if (cp) {
      r.d = (mp - m0) / (*cp - c0).norm();
      r.a = (*cp - c0).normalized();
      r.ok = true;
    } else if (cm) {
      r.d = (m0 - mm) / (c0 - *cm).norm();
      r.a = (c0 - *cm).normalized();
      r.ok = true;
    }
    return r;
  };
  auto from_two = [](const Dir& u, const Dir& v, const Vec3& n) {
    Eigen::Matrix3d M;
    M.row(0) = u.a.transpose();
    M.row(1) = v.a.transpose();
    M.row(2) = n.transpose();
    return Vec3(M.partialPivLu().solve(Vec3(u.d, v.d, 0.0)));
  };
  auto least_squares = [&](int i, const std::vector<int>& nb_list) {
    const Vec3& n = geo_.normal[i];
    Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (int k : nb_list) {
      const Vec3 d = c[k] - c[i];
      const Eigen::Vector2d r(d.dot(t1), d.dot(t2));
      const double w = 1.0 / d.squaredNorm();
      A += w * r * r.transpose();
      b += w * r * (mu[k] - mu[i]);
    }
    const Eigen::Vector2d g = A.ldlt().solve(b);
    return Vec3(g[0] * t1 + g[1] * t2);
  };

  for (int i = 0; i < nb; ++i) {
    Vec3 g = Vec3::Zero();
    if (i < mesh_.surface_count()) {
      const int j = i / nc2, k = i % nc2;
      const Vec3 *km = nullptr, *kp = nullptr, *jm = nullptr, *jp = nullptr;
      double mkm = 0, mkp = 0, mjm = 0, mjp = 0;
      if (k > 0) km = &c[i - 1], mkm = mu[i - 1];
      if (k < nc2 - 1) kp = &c[i + 1], mkp = mu[i + 1];
      Vec3 mirror_c;
      if (j > 0) {
        jm = &c[i - nc2], mjm = mu[i - nc2];
      } else if (mesh_.symmetric) {
        mirror_c = mirror(c[i]);
        jm = &mirror_c, mjm = mu[i];
      }
      if (j < ns - 1) jp = &c[i + nc2], mjp = mu[i + nc2];
      const Dir dk = directional(km, mkm, c[i], mu[i], kp, mkp);
      const Dir dj = directional(jm, mjm, c[i], mu[i], jp, mjp);
      if (dk.ok && dj.ok) g = from_two(dk, dj, geo_.normal[i]);
    } else {
      const bool tip = i < mesh_.root_cap_begin();
      const int ci = i - (tip ? mesh_.tip_cap_begin() : mesh_.root_cap_begin());
      const int js = tip ? ns - 1 : 0;
      std::vector<int> nbl = {mesh_.index(nc + ci, js), mesh_.index(nc - 1 - ci, js)};
      if (ci > 0) nbl.push_back(i - 1);
      if (ci < nc - 1) nbl.push_back(i + 1);
      g = least_squares(i, nbl);
    }
    const Vec3& n = geo_.normal[i];
    const Vec3 vt = onset[i] - n * n.dot(onset[i]) + g;
    s.surface_velocity[i] = vt;
  }
  const double V2 = opt_.freestream_G.squaredNorm(), q = 0.5 * opt_.density * V2;
  s.force.setZero();
  s.moment0.setZero();
  for (int i = 0; i < nb; ++i) {
    s.cp[i] = 1.0 - s.surface_velocity[i].squaredNorm() / V2;
    s.panel_force[i] = -q * s.cp[i] * geo_.area[i] * geo_.normal[i];
    s.force += s.panel_force[i];
    s.moment0 += c[i].cross(s.panel_force[i]);
  }
}

}  // namespace swirl::aero
