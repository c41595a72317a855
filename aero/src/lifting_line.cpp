#include "swirl/aero/lifting_line.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace swirl::aero {
namespace {

struct Strip {
  Vec3 A, B, P, a, n;
  double chord = 0;
};

// Horseshoe influence per unit circulation at P (see the header); legs along u.
Vec3 horseshoe(const Vec3& P, const Vec3& A, const Vec3& B, const Vec3& u) {
  const Vec3 r1 = P - A, r2 = P - B;
  const double l1 = r1.norm(), l2 = r2.norm();
  Vec3 v = Vec3::Zero();
  const double d2 = l2 * (l2 - u.dot(r2)), d1 = l1 * (l1 - u.dot(r1));
  if (d2 > 1e-14 * l2 * l2) v += u.cross(r2) / d2;
  const double db = l1 * l2 * (l1 * l2 + r1.dot(r2));
  if (std::fabs(db) > 1e-14 * l1 * l1 * l2 * l2) v += (l1 + l2) * r1.cross(r2) / db;
  if (d1 > 1e-14 * l1 * l1) v -= u.cross(r1) / d1;
  return v / (4.0 * std::numbers::pi);
}

}  // namespace

LiftingLineResult solve_lifting_line(const SurfaceGrid& g, const SectionLift& cl, const LiftingLineOptions& o) {
  const int ns = g.ns, nc = g.nc;
  std::vector<Strip> st(static_cast<std::size_t>(ns));
  auto qc = [&](int j) { return g.node(0, j) + 0.25 * (g.node(nc, j) - g.node(0, j)); };
  double area = 0, cref = 0;
  for (int j = 0; j < ns; ++j) {
    Strip& s = st[static_cast<std::size_t>(j)];
    s.A = qc(j);
    s.B = qc(j + 1);
    s.P = 0.5 * (s.A + s.B);
    const Vec3 le = 0.5 * (g.node(0, j) + g.node(0, j + 1)), te = 0.5 * (g.node(nc, j) + g.node(nc, j + 1));
    s.chord = (te - le).norm();
    s.a = (te - le) / s.chord;
    // the section normal, perpendicular to the chord and the bound segment: a x dl (+z for a
    // flat right wing, a along +x and dl along +y)
    s.n = s.a.cross(s.B - s.A).normalized();
    area += s.chord * std::fabs(s.B.y() - s.A.y());
    cref = std::max(cref, s.chord);
  }
  const double U = o.freestream.norm();
  if (!(U > 0)) throw std::invalid_argument("lifting line: the freestream speed must be > 0");
  const Vec3 u = o.freestream / U;
  // influence matrix: velocity at P_j per unit Gamma_i (3 components)
  std::vector<Vec3> W(static_cast<std::size_t>(ns * ns));
  for (int j = 0; j < ns; ++j)
    for (int i = 0; i < ns; ++i) {
      const Strip &sj = st[static_cast<std::size_t>(j)], &si = st[static_cast<std::size_t>(i)];
      Vec3 v = horseshoe(sj.P, si.A, si.B, u);
      if (g.symmetric) {  // the mirror image: y -> -y, bound segment reversed (B' -> A')
        const Vec3 Am(si.A.x(), -si.A.y(), si.A.z()), Bm(si.B.x(), -si.B.y(), si.B.z());
        v += horseshoe(sj.P, Bm, Am, u);
      }
      W[static_cast<std::size_t>(j * ns + i)] = v;
    }
  auto residual = [&](const Eigen::VectorXd& G, Eigen::VectorXd& R, std::vector<double>* alpha, std::vector<double>* cls) {
    R.resize(ns);
    for (int j = 0; j < ns; ++j) {
      const Strip& s = st[static_cast<std::size_t>(j)];
      Vec3 V = o.freestream;
      for (int i = 0; i < ns; ++i) V += W[static_cast<std::size_t>(j * ns + i)] * G(i);
      const Vec3 dl = s.B - s.A;
      const double al = std::atan2(V.dot(s.n), V.dot(s.a));
      const double c = cl(al);
      R(j) = o.density * G(j) * V.cross(dl).norm() - 0.5 * o.density * V.squaredNorm() * s.chord * dl.norm() * c;
      if (alpha) (*alpha)[static_cast<std::size_t>(j)] = al;
      if (cls) (*cls)[static_cast<std::size_t>(j)] = c;
    }
  };
  // start from the linear 2D solution Gamma = 1/2 U c cl(alpha_geometric)
  Eigen::VectorXd G(ns), R;
  for (int j = 0; j < ns; ++j) {
    const Strip& s = st[static_cast<std::size_t>(j)];
    G(j) = 0.5 * U * s.chord * cl(std::atan2(o.freestream.dot(s.n), o.freestream.dot(s.a)));
  }
  const double scale = 0.5 * o.density * U * U * cref * cref;
  LiftingLineResult res;
  residual(G, R, nullptr, nullptr);
  int it = 0;
  while (R.cwiseAbs().maxCoeff() > o.tolerance * scale) {
    if (++it > o.max_iterations)
      throw std::runtime_error("lifting line: Newton's method did not converge in " + std::to_string(o.max_iterations) +
                               " iterations (largest residual " + std::to_string(R.cwiseAbs().maxCoeff() / scale) + ")");
    Eigen::MatrixXd J(ns, ns);
    for (int k = 0; k < ns; ++k) {
      Eigen::VectorXd Gp = G, Rp;
      const double h = 1e-7 * std::max(1.0, std::fabs(G(k)));
      Gp(k) += h;
      residual(Gp, Rp, nullptr, nullptr);
      J.col(k) = (Rp - R) / h;
    }
    const Eigen::VectorXd step = J.partialPivLu().solve(-R);
    double lambda = 1.0;
    const double r0 = R.norm();
    Eigen::VectorXd Gn, Rn;
    for (int h = 0; h < 30; ++h, lambda *= 0.5) {
      Gn = G + lambda * step;
      residual(Gn, Rn, nullptr, nullptr);
      if (Rn.allFinite() && Rn.norm() < r0) break;
    }
    G = Gn;
    R = Rn;
  }
  res.iterations = it;
  res.alpha.resize(static_cast<std::size_t>(ns));
  res.cl.resize(static_cast<std::size_t>(ns));
  residual(G, R, &res.alpha, &res.cl);
  for (int j = 0; j < ns; ++j) {
    const Strip& s = st[static_cast<std::size_t>(j)];
    Vec3 V = o.freestream;
    for (int i = 0; i < ns; ++i) V += W[static_cast<std::size_t>(j * ns + i)] * G(i);
    res.force += o.density * G(j) * V.cross(s.B - s.A);
    res.gamma.push_back(G(j));
    res.y.push_back(s.P.y());
  }
  res.area = area;
  return res;
}

}  // namespace swirl::aero
