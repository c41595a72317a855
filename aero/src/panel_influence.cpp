#include "panel_detail.hpp"

#include "swirl/aero/kernels.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace swirl::aero {

namespace panel_detail {

Coeff quad_coeff(const Vec3& p, const Vec3& v1, const Vec3& v2, const Vec3& v3, const Vec3& v4,
                 const Vec3& centre, const Vec3& normal, double area, double far) {
  const Vec3 r = p - centre;
  const double rr = r.norm();
  if (far > 0.0 && rr > far) return {area * normal.dot(r) * inv4pi / (rr * rr * rr), -area * inv4pi / rr};
  const TriangleInfluence a = triangle_influence(p, v1, v2, v3);
  const TriangleInfluence b = triangle_influence(p, v1, v3, v4);
  return {(a.solid_angle + b.solid_angle) * inv4pi, a.source_potential + b.source_potential};
}

namespace {

// One triangle of a panel (or of its mirror image) for body_influence: its nodes in the combined
// node array (the grid's nodes, then their mirror images), its unit normal, and per edge e (from
// node e to node e + 1 mod 3) the edge in the combined edge list, its length, its outward in-plane
// normal m and whether it counts (the tests of triangle_influence, made once per geometry).
struct Tri {
  int node[3] = {0, 0, 0}, edge[3] = {0, 0, 0};
  Vec3 n = Vec3::Zero(), m[3] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  double l[3] = {0.0, 0.0, 0.0};
  bool valid = false, edge_ok[3] = {false, false, false};
};

struct Shared {
  std::vector<Vec3> X;              // nodes, then (symmetric) their mirror images
  std::vector<std::array<int, 2>> edges;
  std::vector<Tri> tri;             // per panel: 2 triangles, then (symmetric) the image's 2
  int per_panel = 2;
};

Shared shared_geometry(const PanelMesh& mesh, const std::vector<Vec3>& x) {
  Shared g;
  const int nn = static_cast<int>(x.size()), nb = mesh.size();
  g.X = x;
  if (mesh.symmetric)
    for (const Vec3& v : x) g.X.push_back(mirror(v));
  g.per_panel = mesh.symmetric ? 4 : 2;
  std::vector<std::vector<std::pair<int, int>>> by_node(g.X.size());  // (other node, edge)
  auto edge_of = [&](int a, int b) {
    const int lo = std::min(a, b), hi = std::max(a, b);
    for (const auto& [o, e] : by_node[static_cast<std::size_t>(lo)])
      if (o == hi) return e;
    const int e = static_cast<int>(g.edges.size());
    g.edges.push_back({lo, hi});
    by_node[static_cast<std::size_t>(lo)].push_back({hi, e});
    return e;
  };
  auto make = [&](int a, int b, int c) {
    Tri t;
    t.node[0] = a; t.node[1] = b; t.node[2] = c;
    const Vec3 &A = g.X[static_cast<std::size_t>(a)], &B = g.X[static_cast<std::size_t>(b)],
               &C = g.X[static_cast<std::size_t>(c)];
    // the same arithmetic as triangle_influence
    const Vec3 nv = (B - A).cross(C - A);
    const double n2 = nv.norm();
    const double edge2 = std::max({(B - A).squaredNorm(), (C - B).squaredNorm(), (A - C).squaredNorm()});
    t.valid = n2 > 1e-14 * edge2;
    for (int e = 0; e < 3; ++e) t.edge[e] = edge_of(t.node[e], t.node[(e + 1) % 3]);
    if (!t.valid) return t;
    t.n = nv / n2;
    const Vec3* q[4] = {&A, &B, &C, &A};
    for (int e = 0; e < 3; ++e) {
      const Vec3 tv = *q[e + 1] - *q[e];
      t.l[e] = tv.norm();
      t.edge_ok[e] = t.l[e] > 1e-12 * std::sqrt(edge2);
      if (t.edge_ok[e]) t.m[e] = (tv / t.l[e]).cross(t.n);
    }
    return t;
  };
  g.tri.reserve(static_cast<std::size_t>(g.per_panel * nb));
  for (int k = 0; k < nb; ++k) {
    const auto& v = mesh.vertices[static_cast<std::size_t>(k)];
    g.tri.push_back(make(v[0], v[1], v[2]));
    g.tri.push_back(make(v[0], v[2], v[3]));
    if (mesh.symmetric) {  // the image (v0, v3, v2, v1) mirrored: triangles (w0 w1 w2), (w0 w2 w3)
      g.tri.push_back(make(nn + v[0], nn + v[3], nn + v[2]));
      g.tri.push_back(make(nn + v[0], nn + v[2], nn + v[1]));
    }
  }
  return g;
}

}  // namespace

namespace {

// Scratch arrays kept by each thread between calls: body_influence runs every coupling iteration,
// and fresh arrays of this size cost more in page faults and zeroing than the sums themselves.
template <class T>
T* scratch(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
  return v.data();
}

struct InfluenceScratch {
  std::vector<double> X, len, col, slots, R, L, om, sp, is_far, fd, fs;
  std::vector<int> ea, eb, idx;
  std::vector<unsigned char> need, need_edge;
};

}  // namespace

// kernels::kPanelLanes points at a time, one a SIMD lane, in the kernels' three passes
// (kernels::distances_lanes, edge_logs_lanes, triangles_lanes: the C library's vector atan2 and log
// where it has them): every node's distance and every edge's logarithm once a point, shared by the
// triangles that meet them, then every triangle that some lane needs within its far field; per
// panel its point far field beyond far_ratio diameters, else its two triangles, summed in the order
// of body_influence_reference.
void body_influence(const PanelMesh& mesh, const std::vector<Vec3>& x, const PanelGeometry& geo,
                    double far_ratio, const std::vector<Vec3>& pts, Eigen::MatrixXd& D, Eigen::MatrixXd& S,
                    const std::vector<int>* self) {
  constexpr int W = kernels::kPanelLanes;
  const int np = static_cast<int>(pts.size()), nb = mesh.size();
  D.resize(np, nb);  // every entry is written below
  S.resize(np, nb);
  if (np == 0 || nb == 0) return;
  const Shared g = shared_geometry(mesh, x);
  const std::size_t nx = g.X.size(), ne = g.edges.size(), nt = g.tri.size();
  // nodes, edges and triangles as arrays (structure of arrays)
  static thread_local InfluenceScratch setup;
  double* X = scratch(setup.X, 3 * nx);
  double* len = scratch(setup.len, ne);
  for (std::size_t u = 0; u < nx; ++u)
    for (int d = 0; d < 3; ++d) X[static_cast<std::size_t>(d) * nx + u] = g.X[u](d);
  int* ea = scratch(setup.ea, ne);
  int* eb = scratch(setup.eb, ne);
  for (std::size_t e = 0; e < ne; ++e) {
    ea[e] = g.edges[e][0];
    eb[e] = g.edges[e][1];
    len[e] = (g.X[static_cast<std::size_t>(eb[e])] - g.X[static_cast<std::size_t>(ea[e])]).norm();
  }
  double* col = scratch(setup.col, static_cast<std::size_t>(25) * nt);  // every entry set below
  int* idx = scratch(setup.idx, static_cast<std::size_t>(6) * nt);
  auto column = [&](int c) { return col + static_cast<std::size_t>(c) * nt; };
  auto index = [&](int c) { return idx + static_cast<std::size_t>(c) * nt; };
  for (std::size_t q = 0; q < nt; ++q) {
    const Tri& t = g.tri[q];
    for (int v = 0; v < 3; ++v) {
      for (int d = 0; d < 3; ++d) column(3 * v + d)[q] = g.X[static_cast<std::size_t>(t.node[v])](d);
      index(v)[q] = t.node[v];
      index(3 + v)[q] = t.edge[v];
    }
    for (int d = 0; d < 3; ++d) column(9 + d)[q] = t.n(d);
    for (int e = 0; e < 3; ++e) {
      for (int d = 0; d < 3; ++d) column(12 + 3 * e + d)[q] = t.m[e](d);
      column(21 + e)[q] = t.edge_ok[e] ? 1.0 : 0.0;
    }
    column(24)[q] = t.valid ? 1.0 : 0.0;
  }
  const std::size_t per = static_cast<std::size_t>(g.per_panel);
  // the panel slots 2k + image (without an image the odd slots have no far radius: never far,
  // never read): centre, normal, area, the far field's radius
  const std::size_t ns = 2 * static_cast<std::size_t>(nb);
  double* slots = scratch(setup.slots, 8 * ns);
  auto slot_col = [&](int c) { return slots + static_cast<std::size_t>(c) * ns; };
  for (std::size_t k = 0; k < static_cast<std::size_t>(nb); ++k)
    for (std::size_t m = 0; m < 2; ++m) {
      const Vec3 c = m ? mirror(geo.centre[k]) : geo.centre[k], n = m ? mirror(geo.normal[k]) : geo.normal[k];
      const std::size_t q = 2 * k + m;
      for (int d = 0; d < 3; ++d) {
        slot_col(d)[q] = c(d);
        slot_col(3 + d)[q] = n(d);
      }
      slot_col(6)[q] = geo.area[k];
      slot_col(7)[q] = (m == 0 || mesh.symmetric) ? far_ratio * geo.diameter[k] : 0.0;
    }
  const int blocks = (np + W - 1) / W;
#pragma omp parallel
  {
    static thread_local InfluenceScratch w;
    double* R = scratch(w.R, W * nx);
    double* L = scratch(w.L, W * ne);
    double* om = scratch(w.om, W * nt);
    double* sp = scratch(w.sp, W * nt);
    unsigned char* need = scratch(w.need, nt);
    unsigned char* need_edge = scratch(w.need_edge, ne);
    // per slot and lane: far (1) or not, and the far field's coefficients
    double* is_far = scratch(w.is_far, W * ns);
    double* fd = scratch(w.fd, W * ns);
    double* fs = scratch(w.fs, W * ns);
    kernels::TriangleArrays T;
    T.ax = column(0); T.ay = column(1); T.az = column(2);
    T.bx = column(3); T.by = column(4); T.bz = column(5);
    T.cx = column(6); T.cy = column(7); T.cz = column(8);
    T.nx = column(9); T.ny = column(10); T.nz = column(11);
    for (int e = 0; e < 3; ++e) {
      T.mx[e] = column(12 + 3 * e); T.my[e] = column(13 + 3 * e); T.mz[e] = column(14 + 3 * e);
      T.edge_ok[e] = column(21 + e);
      T.node[e] = index(e);
      T.edge[e] = index(3 + e);
    }
    T.valid = column(24);
    T.need = need;
#pragma omp for schedule(dynamic, 1)
    for (int blk = 0; blk < blocks; ++blk) {
      const int i0 = blk * W, lanes = std::min(W, np - i0);
      double px[W], py[W], pz[W];
      int own[W];
      for (int j = 0; j < W; ++j) {
        const int i = i0 + std::min(j, lanes - 1);  // padding repeats the last point
        const Vec3& p = pts[static_cast<std::size_t>(i)];
        px[j] = p.x();
        py[j] = p.y();
        pz[j] = p.z();
        own[j] = self ? (*self)[static_cast<std::size_t>(i)] : -1;
      }
      // the far fields (as quad_coeff; a point's own panel is near), and which triangles and
      // edges some lane needs
      kernels::panel_far_lanes(slot_col(0), slot_col(1), slot_col(2), slot_col(3), slot_col(4), slot_col(5),
                               slot_col(6), slot_col(7), ns, px, py, pz, is_far, fd, fs);
      for (int j = 0; j < lanes; ++j)
        if (own[j] >= 0 && own[j] < nb) is_far[W * 2 * static_cast<std::size_t>(own[j]) + static_cast<std::size_t>(j)] = 0.0;
      std::fill(need, need + nt, 0);
      std::fill(need_edge, need_edge + ne, 0);
      for (std::size_t slot = 0; slot < ns; ++slot) {
        if (!mesh.symmetric && slot % 2 == 1) continue;
        bool any = false;
        for (int j = 0; j < lanes; ++j) any = any || !(is_far[W * slot + static_cast<std::size_t>(j)] > 0.5);
        if (!any) continue;
        const std::size_t q = per * (slot / 2) + 2 * (slot % 2);
        need[q] = need[q + 1] = 1;
        for (std::size_t t = q; t < q + 2; ++t)
          for (int e = 0; e < 3; ++e) need_edge[static_cast<std::size_t>(g.tri[t].edge[e])] = 1;
      }
      kernels::distances_lanes(X, X + nx, X + 2 * nx, nx, px, py, pz, R);
      kernels::edge_logs_lanes(ea, eb, len, need_edge, ne, R, L);
      kernels::triangles_lanes(T, nt, px, py, pz, R, L, om, sp);
      // per panel and lane: the main slot (own: -1/2 and its source), then the image
      for (int k = 0; k < nb; ++k) {
        const std::size_t ku = static_cast<std::size_t>(k), q = per * ku, m0 = W * 2 * ku, m1 = m0 + W;
        for (int j = 0; j < lanes; ++j) {
          const std::size_t jj = static_cast<std::size_t>(j);
          double d, s;
          if (own[j] == k) {
            d = -0.5;
            s = sp[W * q + jj] + sp[W * (q + 1) + jj];
          } else if (is_far[m0 + jj] > 0.5) {
            d = fd[m0 + jj];
            s = fs[m0 + jj];
          } else {
            d = (om[W * q + jj] + om[W * (q + 1) + jj]) * inv4pi;
            s = sp[W * q + jj] + sp[W * (q + 1) + jj];
          }
          if (mesh.symmetric) {
            if (is_far[m1 + jj] > 0.5) {
              d += fd[m1 + jj];
              s += fs[m1 + jj];
            } else {
              d += (om[W * (q + 2) + jj] + om[W * (q + 3) + jj]) * inv4pi;
              s += sp[W * (q + 2) + jj] + sp[W * (q + 3) + jj];
            }
          }
          D(i0 + j, k) = d;
          S(i0 + j, k) = s;
        }
      }
    }
  }
}

// The twin: each panel's triangles on their own (quad_coeff, triangle_influence).
void body_influence_reference(const PanelMesh& mesh, const std::vector<Vec3>& x, const PanelGeometry& geo,
                              double far_ratio, const std::vector<Vec3>& pts, Eigen::MatrixXd& D,
                              Eigen::MatrixXd& S, const std::vector<int>* self) {
  const int np = static_cast<int>(pts.size()), nb = mesh.size();
  D.setZero(np, nb);
  S.setZero(np, nb);
  std::vector<std::array<Vec3, 4>> mv;
  if (mesh.symmetric) {
    mv.resize(static_cast<std::size_t>(nb));
    for (int k = 0; k < nb; ++k) {
      const auto& v = mesh.vertices[k];
      mv[k] = {mirror(x[v[0]]), mirror(x[v[3]]), mirror(x[v[2]]), mirror(x[v[1]])};
    }
  }
#pragma omp parallel for schedule(static)
  for (int i = 0; i < np; ++i) {
    const Vec3& p = pts[i];
    for (int k = 0; k < nb; ++k) {
      const auto& v = mesh.vertices[k];
      const double far = far_ratio * geo.diameter[k];
      Coeff c;
      if (self && (*self)[i] == k) {
        const TriangleInfluence a = triangle_influence(p, x[v[0]], x[v[1]], x[v[2]]);
        const TriangleInfluence b = triangle_influence(p, x[v[0]], x[v[2]], x[v[3]]);
        c = {-0.5, a.source_potential + b.source_potential};
      } else {
        c = quad_coeff(p, x[v[0]], x[v[1]], x[v[2]], x[v[3]], geo.centre[k], geo.normal[k], geo.area[k], far);
      }
      if (mesh.symmetric) {
        const auto& w = mv[k];
        const Coeff cm = quad_coeff(p, w[0], w[1], w[2], w[3], mirror(geo.centre[k]), mirror(geo.normal[k]),
                                    geo.area[k], far);
        c.d += cm.d;
        c.s += cm.s;
      }
      D(i, k) = c.d;
      S(i, k) = c.s;
    }
  }
}

double solid_angle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 r1 = a - p, r2 = b - p, r3 = c - p;
  return solid_angle_from(r1, r2, r3, r1.norm(), r2.norm(), r3.norm());
}

double wake_panel_potential(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& fa, const Vec3& fb,
                            bool symmetric, double far_ratio) {
  if (far_ratio > 0.0) {  // the point doublet beyond far_ratio diameters (as for the body)
    const Vec3 nn = (fb - a).cross(b - fa);  // diagonals of (a, fa, fb, b): area 2 and normal
    const Vec3 c = 0.25 * (a + b + fa + fb);
    const double dia = std::max((fb - a).norm(), (b - fa).norm());
    double d = 0.0;
    bool all_far = true;
    for (int img = 0; img < (symmetric ? 2 : 1) && all_far; ++img) {
      const Vec3 r = p - (img ? mirror(c) : c);
      const double rr = r.norm();
      if (!(rr > far_ratio * dia)) all_far = false;
      const Vec3 n = img ? mirror(nn) : nn;  // the image (reflected, order reversed) keeps its side
      d += 0.5 * n.dot(r) / (rr * rr * rr);
    }
    if (all_far) return d * inv4pi;
  }
  double d = solid_angle(p, a, fa, fb) + solid_angle(p, a, fb, b);
  if (symmetric) d += solid_angle(p, mirror(a), mirror(b), mirror(fb)) + solid_angle(p, mirror(a), mirror(fb), mirror(fa));
  return d * inv4pi;
}

void wake_strip_potentials(const Vec3& p, const Vec3* a, const Vec3* f, int n, bool symmetric, double* out,
                           std::vector<double>& num, std::vector<double>& den, std::vector<double>& at) {
  num.clear();
  den.clear();
  // solid_angle's arguments
  auto arg = [&](const Vec3& A, const Vec3& B, const Vec3& C) {
    const Vec3 r1 = A - p, r2 = B - p, r3 = C - p;
    const SolidAngleArgs g = solid_angle_args(r1, r2, r3, r1.norm(), r2.norm(), r3.norm());
    num.push_back(g.num);
    den.push_back(g.den);
  };
  for (int j = 0; j < n; ++j) {
    const Vec3 &A = a[j], &B = a[j + 1], &FA = f[j], &FB = f[j + 1];
    arg(A, FA, FB);
    arg(A, FB, B);
    if (symmetric) {
      arg(mirror(A), mirror(B), mirror(FB));
      arg(mirror(A), mirror(FB), mirror(FA));
    }
  }
  at.resize(num.size());
  kernels::atan2_each(num.data(), den.data(), at.data(), num.size());
  auto sa = [&](std::size_t t) { return solid_angle_of(num[t], den[t], at[t]); };
  const std::size_t per = symmetric ? 4 : 2;
  for (int j = 0; j < n; ++j) {
    const std::size_t t = per * static_cast<std::size_t>(j);
    double d = sa(t) + sa(t + 1);
    if (symmetric) d += sa(t + 2) + sa(t + 3);
    out[j] = d * inv4pi;
  }
}

// wake_panel_potential's arithmetic, with each panel's far-field data made once and each node's
// distance once per point (so the sums equal the panel-by-panel ones)
void wake_rows_potential(const std::vector<Vec3>& pts, const std::vector<Vec3>& nodes, int rows, int ns,
                         const std::vector<double>& mu, bool symmetric, double far_ratio, Eigen::VectorXd& rhs) {
  const std::size_t w = static_cast<std::size_t>(ns + 1), nn_nodes = static_cast<std::size_t>(rows + 1) * w;
  std::vector<Vec3> mx(symmetric ? nn_nodes : 0);
  for (std::size_t q = 0; q < mx.size(); ++q) mx[q] = mirror(nodes[q]);
  const std::size_t np = static_cast<std::size_t>(rows) * static_cast<std::size_t>(ns);
  std::vector<Vec3> pn(np), pc(np);
  std::vector<double> pd(np);
  for (int r = 0; r < rows; ++r)
    for (int j = 0; j < ns; ++j) {
      const std::size_t k = static_cast<std::size_t>(r * ns + j), q = static_cast<std::size_t>(r) * w + static_cast<std::size_t>(j);
      const Vec3 &a = nodes[q], &b = nodes[q + 1], &fa = nodes[q + w], &fb = nodes[q + w + 1];
      pn[k] = (fb - a).cross(b - fa);
      pc[k] = 0.25 * (a + b + fa + fb);
      pd[k] = std::max((fb - a).norm(), (b - fa).norm());
    }
  const long n = static_cast<long>(pts.size());
#pragma omp parallel
  {
    std::vector<double> R(nn_nodes), MR(mx.size());
    std::vector<char> have(nn_nodes), mhave(mx.size());
    // per point: each panel's far-field value, or (first < 0 marks far) the first of its 2 or 4
    // triangles' atan2 arguments, taken together (kernels::atan2_each) before the sum
    std::vector<double> value(np), num, den, at;
    std::vector<int> first(np);
#pragma omp for schedule(dynamic, 8)
    for (long i = 0; i < n; ++i) {
      const Vec3& p = pts[static_cast<std::size_t>(i)];
      std::fill(have.begin(), have.end(), 0);
      std::fill(mhave.begin(), mhave.end(), 0);
      auto dist = [&](std::size_t q, bool img) {
        std::vector<double>& D = img ? MR : R;
        std::vector<char>& h = img ? mhave : have;
        if (!h[q]) {
          D[q] = ((img ? mx[q] : nodes[q]) - p).norm();
          h[q] = 1;
        }
        return D[q];
      };
      // solid_angle_from's arguments with the corners' distances shared
      auto arg = [&](std::size_t qa, std::size_t qb, std::size_t qc, bool img) {
        const std::vector<Vec3>& X = img ? mx : nodes;
        const Vec3 r1 = X[qa] - p, r2 = X[qb] - p, r3 = X[qc] - p;
        const SolidAngleArgs g = solid_angle_args(r1, r2, r3, dist(qa, img), dist(qb, img), dist(qc, img));
        num.push_back(g.num);
        den.push_back(g.den);
      };
      num.clear();
      den.clear();
      for (int r = 0; r < rows; ++r)
        for (int j = 0; j < ns; ++j) {
          const std::size_t k = static_cast<std::size_t>(r * ns + j);
          first[k] = -1;
          if (mu[k] == 0.0) continue;
          const std::size_t q = static_cast<std::size_t>(r) * w + static_cast<std::size_t>(j);
          bool all_far = far_ratio > 0.0;
          if (all_far) {
            double d = 0.0;
            for (int img = 0; img < (symmetric ? 2 : 1) && all_far; ++img) {
              const Vec3 rv = p - (img ? mirror(pc[k]) : pc[k]);
              const double rr = rv.norm();
              if (!(rr > far_ratio * pd[k])) all_far = false;
              const Vec3 nv = img ? mirror(pn[k]) : pn[k];
              d += 0.5 * nv.dot(rv) / (rr * rr * rr);
            }
            if (all_far) {
              value[k] = d * inv4pi;
              continue;
            }
          }
          // (a, fa, fb) and (a, fb, b); the image's (a', b', fb') and (a', fb', fa')
          first[k] = static_cast<int>(num.size());
          arg(q, q + w, q + w + 1, false);
          arg(q, q + w + 1, q + 1, false);
          if (symmetric) {
            arg(q, q + 1, q + w + 1, true);
            arg(q, q + w + 1, q + w, true);
          }
        }
      at.resize(num.size());
      kernels::atan2_each(num.data(), den.data(), at.data(), num.size());
      auto sa = [&](std::size_t t) { return solid_angle_of(num[t], den[t], at[t]); };
      double acc = rhs[i];
      for (std::size_t k = 0; k < np; ++k) {
        const double m = mu[k];
        if (m == 0.0) continue;
        double v = value[k];
        if (first[k] >= 0) {
          const std::size_t t = static_cast<std::size_t>(first[k]);
          double d = sa(t) + sa(t + 1);
          if (symmetric) d += sa(t + 2) + sa(t + 3);
          v = d * inv4pi;
        }
        acc -= m * v;
      }
      rhs[i] = acc;
    }
  }
}

void source_unit(const Vec3& p, const std::array<Vec3, 4>& v, const Vec3& c, double area, double far,
                 double smoothing, Vec3& u, double* grad) {
  const Vec3 r = p - c;
  const double rr = r.norm();
  if (far > 0.0 && rr > far) {
    const double r3 = rr * rr * rr;
    u += area * inv4pi * r / r3;
    if (grad) {
      const double k = area * inv4pi / r3;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) grad[3 * i + j] += k * ((i == j ? 1.0 : 0.0) - 3.0 * r[i] * r[j] / (rr * rr));
    }
    return;
  }
  auto point = [&](const Vec3& x, double A) {
    const Vec3 d = p - x;
    const double r2 = d.squaredNorm(), r1 = std::sqrt(r2), r3 = r2 * r1;
    u += A * inv4pi * d / r3;
    if (grad) {
      const double k = A * inv4pi / r3;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) grad[3 * i + j] += k * ((i == j ? 1.0 : 0.0) - 3.0 * d[i] * d[j] / r2);
    }
  };
  if (far > 0.0 && rr > 0.3 * far) {
    // intermediate range: the three-point (degree 2) Gauss rule on each of the two triangles
    for (int t = 0; t < 2; ++t) {
      const Vec3 &a = v[0], &b = v[t + 1], &c2 = v[t + 2];
      const double At = 0.5 * (b - a).cross(c2 - a).norm();
      if (At == 0.0) continue;
      point((4.0 * a + b + c2) / 6.0, At / 3.0);
      point((a + 4.0 * b + c2) / 6.0, At / 3.0);
      point((a + b + 4.0 * c2) / 6.0, At / 3.0);
    }
    return;
  }
  // the closed forms, with their analytic gradient
  u += Vec3(triangle_influence(p, v[0], v[1], v[2], smoothing, grad).source_velocity +
            triangle_influence(p, v[0], v[2], v[3], smoothing, grad).source_velocity);
}

SourcePanels::SourcePanels(const PanelMesh& mesh, const std::vector<Vec3>& x, const PanelGeometry& geo,
                           const std::vector<double>& sigma, double far_ratio, double smoothing, double theta)
    : nb_(mesh.size()), sym_(mesh.symmetric), far_ratio_(far_ratio), smoothing_(smoothing), geo_(&geo),
      sigma_(sigma) {
  const std::size_t nb = static_cast<std::size_t>(nb_);
  V_.resize(nb);
  cx_.resize(nb);
  cy_.resize(nb);
  cz_.resize(nb);
  q_.resize(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const auto& v = mesh.vertices[k];
    V_[k] = {x[v[0]], x[v[1]], x[v[2]], x[v[3]]};
    cx_[k] = geo.centre[k].x();
    cy_[k] = geo.centre[k].y();
    cz_[k] = geo.centre[k].z();
    q_[k] = sigma[k] * geo.area[k];
  }
  if (sym_) {
    MV_.resize(nb);
    for (std::size_t k = 0; k < nb; ++k) MV_[k] = {mirror(V_[k][0]), mirror(V_[k][3]), mirror(V_[k][2]), mirror(V_[k][1])};
  }
  // the intermediate zone's rule (source_unit's): three Gauss points on each of a panel's two
  // triangles, strength sigma area/3, then the centroid's point source with -sigma area (the one
  // the tree adds), seven points a panel in a row; the image's are their mirror images (the
  // kernel's mirror flag)
  gx_.resize(kGauss * nb);
  gy_.resize(kGauss * nb);
  gz_.resize(kGauss * nb);
  gq_.resize(kGauss * nb);
  for (std::size_t k = 0; k < nb; ++k) {
    for (int tri = 0; tri < 2; ++tri) {
      const Vec3 &a = V_[k][0], &b = V_[k][tri + 1], &c2 = V_[k][tri + 2];
      const double At = 0.5 * (b - a).cross(c2 - a).norm();
      const Vec3 g3[3] = {(4.0 * a + b + c2) / 6.0, (a + 4.0 * b + c2) / 6.0, (a + b + 4.0 * c2) / 6.0};
      for (int q = 0; q < 3; ++q) {
        const std::size_t j = kGauss * k + 3 * static_cast<std::size_t>(tri) + static_cast<std::size_t>(q);
        gx_[j] = g3[q].x();
        gy_[j] = g3[q].y();
        gz_[j] = g3[q].z();
        gq_[j] = sigma[k] * (At / 3.0);
      }
    }
    const std::size_t j = kGauss * k + 6;
    gx_[j] = cx_[k];
    gy_[j] = cy_[k];
    gz_[j] = cz_[k];
    gq_[j] = -q_[k];
  }
  // the point sources' tree, with each panel's near zone (far_ratio = 0: every panel is near, and
  // the far sum is the direct one that the closed forms' corrections then cancel to round-off)
  const bool exact = !(far_ratio > 0.0);
  std::vector<double> reach;
  if (!exact) {
    reach.resize(nb);
    for (std::size_t k = 0; k < nb; ++k) reach[k] = far_ratio * geo.diameter[k];
  }
  tree_ = PointSourceTree(cx_.data(), cy_.data(), cz_.data(), q_.data(), nb, reach, exact ? 0.0 : theta);
  // the box within which a point can be near a panel (or its image)
  lo_ = Vec3::Constant(1e300);
  hi_ = Vec3::Constant(-1e300);
  for (std::size_t k = 0; k < nb; ++k) {
    const double far = far_ratio * geo.diameter[k];
    for (int img = 0; img < (sym_ ? 2 : 1); ++img) {
      const Vec3 c = img ? mirror(geo.centre[k]) : geo.centre[k];
      lo_ = lo_.cwiseMin(c - Vec3::Constant(far));
      hi_ = hi_.cwiseMax(c + Vec3::Constant(far));
    }
  }
}

void SourcePanels::add(const Vec3& P, double u[3], double* g, Scratch& w) const {
  const std::size_t nb = static_cast<std::size_t>(nb_);
  tree_.add(P.data(), false, u, g);
  if (sym_) tree_.add(P.data(), true, u, g);
  // far_ratio = 0: the exact forms everywhere (every panel is near)
  const bool exact = !(far_ratio_ > 0.0);
  if (!exact && !((P.array() >= lo_.array()).all() && (P.array() <= hi_.array()).all())) return;
  for (int img = 0; img < (sym_ ? 2 : 1); ++img) {
    w.x.clear();
    w.y.clear();
    w.z.clear();
    w.q.clear();
    // the panels that may be near P (the image's: near the reflected point)
    w.near.clear();
    if (exact) {
      for (std::size_t k = 0; k < nb; ++k) w.near.push_back(static_cast<std::uint32_t>(k));
    } else {
      const double Q[3] = {P.x(), img ? -P.y() : P.y(), P.z()};
      tree_.for_each_near(Q, [&](std::uint32_t k) { w.near.push_back(k); });
    }
    for (const std::uint32_t k : w.near) {
      const double sk = sigma_[k];
      if (sk == 0.0) continue;
      const double far = far_ratio_ * geo_->diameter[k];
      const Vec3 c = img ? mirror(geo_->centre[k]) : geo_->centre[k];
      const double rr = (P - c).norm();  // source_unit's zones
      if (!exact && rr > far) continue;
      if (!exact && rr > 0.3 * far) {
        // the Gauss points minus the point source already added (image: mirrored by the kernel)
        const std::size_t o = kGauss * k;
        w.x.insert(w.x.end(), gx_.data() + o, gx_.data() + o + kGauss);
        w.y.insert(w.y.end(), gy_.data() + o, gy_.data() + o + kGauss);
        w.z.insert(w.z.end(), gz_.data() + o, gz_.data() + o + kGauss);
        w.q.insert(w.q.end(), gq_.data() + o, gq_.data() + o + kGauss);
        continue;
      }
      // the closed form minus the point source already added
      Vec3 uk = Vec3::Zero();
      double gk[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      source_unit(P, img ? MV_[k] : V_[k], c, geo_->area[k], far, smoothing_, uk, g ? gk : nullptr);
      Vec3 up = Vec3::Zero();
      double gp[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      const double cc[3] = {c.x(), c.y(), c.z()}, one = geo_->area[k];
      kernels::point_sources(&cc[0], &cc[1], &cc[2], &one, 1, false, P.data(), up.data(), g ? gp : nullptr);
      for (int a = 0; a < 3; ++a) u[a] += sk * (uk[a] - up[a]);
      if (g)
        for (int r = 0; r < 9; ++r) g[r] += sk * (gk[r] - gp[r]);
    }
    if (!w.q.empty()) kernels::point_sources(w.x.data(), w.y.data(), w.z.data(), w.q.data(), w.q.size(), img == 1, P.data(), u, g);
  }
}

void SourcePanels::add_reference(const Vec3& P, double u[3], double* g) const {
  for (std::size_t k = 0; k < static_cast<std::size_t>(nb_); ++k) {
    const double sk = sigma_[k];
    if (sk == 0.0) continue;
    const double far = far_ratio_ * geo_->diameter[k];
    for (int img = 0; img < (sym_ ? 2 : 1); ++img) {
      const Vec3 c = img ? mirror(geo_->centre[k]) : geo_->centre[k];
      Vec3 uk = Vec3::Zero();
      double gk[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      source_unit(P, img ? MV_[k] : V_[k], c, geo_->area[k], far, smoothing_, uk, g ? gk : nullptr);
      for (int a = 0; a < 3; ++a) u[a] += sk * uk[a];
      if (g)
        for (int r = 0; r < 9; ++r) g[r] += sk * gk[r];
    }
  }
}

}  // namespace panel_detail

using namespace panel_detail;

TriangleInfluence triangle_influence(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                                     double smoothing, double* source_gradient) {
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
    if (source_gradient) {
      // dL/dS times dS/dp = -((q_a - p)/R_a + (q_b - p)/R_b); the guarded branch has dL/dS = 1/(S + l)
      const double S = Ra + Rb;
      const double dLdS = S - l > 1e-14 * l ? -2.0 * l / ((S + l) * (S - l)) : 1.0 / (S + l);
      // (a vertex at p with no smoothing: R = 0, and that end contributes nothing finite)
      const Vec3 ga = Ra > 0.0 ? Vec3((*q[e] - p) / Ra) : Vec3::Zero();
      const Vec3 gb = Rb > 0.0 ? Vec3((*q[e + 1] - p) / Rb) : Vec3::Zero();
      const Vec3 gL = -dLdS * (ga + gb);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) source_gradient[3 * i + j] += inv4pi * m[i] * gL[j];
    }
  }
  out.source_potential = -inv4pi * (edge_sum - h * omega);
  out.source_velocity = inv4pi * (edge_vec + n * omega);
  if (source_gradient) {
    // grad Omega = minus the velocity of the triangle's edges as a closed vortex line of
    // circulation 4 pi: the unsmoothed segment kernel, with its on-the-line rule (induced.hpp)
    double w[3] = {0.0, 0.0, 0.0};
    for (int e = 0; e < 3; ++e)
      segment_velocity(p.data(), q[e]->data(), q[e + 1]->data(), -4.0 * std::numbers::pi, 0.0, w);
    const Vec3 gO(w[0], w[1], w[2]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) source_gradient[3 * i + j] += inv4pi * n[i] * gO[j];
  }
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
  for (int k = 0; k < g.nc; ++k)
    for (int j = 0; j < g.ns; ++j)
      if (k < nc)
        m.vertices.push_back({id(k + 1, j), id(k + 1, j + 1), id(k, j + 1), id(k, j)});
      else
        m.vertices.push_back({id(k, j), id(k + 1, j), id(k + 1, j + 1), id(k, j + 1)});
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

std::array<double, 4> quad_centre_weights(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  // split along a-c: triangles (a, b, c), (a, c, d); along b-d: (a, b, d), (b, c, d)
  const double A1 = (b - a).cross(c - a).norm(), A2 = (c - a).cross(d - a).norm();
  const double B1 = (b - a).cross(d - a).norm(), B2 = (c - b).cross(d - b).norm();
  const double A = A1 + A2, B = B1 + B2;
  std::array<double, 4> w = {0.0, 0.0, 0.0, 0.0};
  if (A > 0.0) {
    w[0] += 1.0 / 6.0;
    w[1] += A1 / (6.0 * A);
    w[2] += 1.0 / 6.0;
    w[3] += A2 / (6.0 * A);
  }
  if (B > 0.0) {
    w[0] += B1 / (6.0 * B);
    w[1] += 1.0 / 6.0;
    w[2] += B2 / (6.0 * B);
    w[3] += 1.0 / 6.0;
  }
  if (!(A > 0.0) || !(B > 0.0))
    for (double& x : w) x *= 2.0;  // one split degenerate: the other alone
  return w;
}

PanelGeometry panel_geometry(const PanelMesh& m, const std::vector<Vec3>& x) {
  PanelGeometry g;
  const std::size_t n = m.vertices.size();
  g.centre.resize(n);
  g.normal.resize(n);
  g.area.resize(n);
  g.diameter.resize(n);
  g.centre_weights.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& v = m.vertices[k];
    const Vec3 &a = x[v[0]], &b = x[v[1]], &c = x[v[2]], &d = x[v[3]];
    const Vec3 nn = (c - a).cross(d - b);
    g.area[k] = 0.5 * nn.norm();
    g.normal[k] = nn.normalized();
    const auto w = quad_centre_weights(a, b, c, d);
    g.centre_weights[k] = w;
    g.centre[k] = w[0] * a + w[1] * b + w[2] * c + w[3] * d;
    double dia = 0.0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) dia = std::max(dia, (x[v[i]] - x[v[j]]).norm());
    g.diameter[k] = dia;
  }
  return g;
}

}  // namespace swirl::aero
