#pragma once
// Internal to swirl_aero: the influence of constant source and doublet panels (panels.hpp states
// the forms) shared by the panel model's steady and time-marching solutions: point far fields,
// the body's influence matrices with the mirror image, wake doublet panels' potential, a panel's
// source velocity with its near, intermediate and far forms.
#include "swirl/aero/source_tree.hpp"
#include "swirl/aero/panels.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace swirl::aero::panel_detail {

inline constexpr double inv4pi = 0.25 / std::numbers::pi;

inline Vec3 mirror(const Vec3& v) { return Vec3(v.x(), -v.y(), v.z()); }

/// Doublet (d) and source (s) potential coefficients of one panel at a point.
struct Coeff {
  double d = 0.0, s = 0.0;
};

/// One quadrilateral (two triangles v1 v2 v3 and v1 v3 v4) at p, or its point far field beyond
/// the distance far (0: never).
Coeff quad_coeff(const Vec3& p, const Vec3& v1, const Vec3& v2, const Vec3& v3, const Vec3& v4,
                 const Vec3& centre, const Vec3& normal, double area, double far);

/// Potential coefficients of every body panel (and its image) at points; self[i] = k makes
/// panel k's own doublet term -1/2 at point i. Within the far field each panel is its two
/// triangles' closed forms (triangle_influence), with the node distances and edge logarithms of a
/// point shared by the triangles that meet them, in the vector kernels (kernels::distances,
/// edge_logs, triangles: the C library's vector atan2 and log where it has them, a few ulp from
/// the scalar ones); body_influence_reference, its twin for the tests, evaluates every triangle on
/// its own (quad_coeff, triangle_influence).
void body_influence_reference(const PanelMesh& mesh, const std::vector<Vec3>& x, const PanelGeometry& geo,
                              double far_ratio, const std::vector<Vec3>& pts, Eigen::MatrixXd& D,
                              Eigen::MatrixXd& S, const std::vector<int>* self);
void body_influence(const PanelMesh& mesh, const std::vector<Vec3>& x, const PanelGeometry& geo,
                    double far_ratio, const std::vector<Vec3>& pts, Eigen::MatrixXd& D, Eigen::MatrixXd& S,
                    const std::vector<int>* self);

/// The solid angle of triangle (a, b, c) seen from p (the doublet part of triangle_influence).
double solid_angle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);
/// The same from the corners relative to p, r_i = corner_i - p, and their lengths l_i (van
/// Oosterom & Strackee; 0 where p lies in the triangle's plane outside it).
/// Split for batched atan2s: solid_angle_args gives the two arguments of the atan2, solid_angle_of
/// the angle from them and their atan2.
struct SolidAngleArgs {
  double num, den;
};
inline SolidAngleArgs solid_angle_args(const Vec3& r1, const Vec3& r2, const Vec3& r3, double l1, double l2,
                                       double l3) {
  return {r1.dot(r2.cross(r3)), l1 * l2 * l3 + r1.dot(r2) * l3 + r1.dot(r3) * l2 + r2.dot(r3) * l1};
}
inline double solid_angle_of(double num, double den, double atan2_num_den) {
  return num == 0.0 && !(den < 0.0) ? 0.0 : -2.0 * atan2_num_den;
}
inline double solid_angle_from(const Vec3& r1, const Vec3& r2, const Vec3& r3, double l1, double l2, double l3) {
  const SolidAngleArgs g = solid_angle_args(r1, r2, r3, l1, l2, l3);
  return solid_angle_of(g.num, g.den, std::atan2(g.num, g.den));
}

/// wake_panel_potential (no far field) at p of the n panels of one row of strips: panel j has
/// front nodes a[j], a[j+1] and back nodes f[j], f[j+1]; out[j] gets its potential. The same
/// arithmetic, with the row's atan2s taken together (kernels::atan2_each: a few ulp from the
/// scalar one); num, den and at are scratch.
void wake_strip_potentials(const Vec3& p, const Vec3* a, const Vec3* f, int n, bool symmetric, double* out,
                           std::vector<double>& num, std::vector<double>& den, std::vector<double>& at);

/// Doublet potential at p of the wake panel a (front, strip j), b (front, j+1), fa, fb (their
/// back nodes; normal up: vertices a, fa, fb, b), with its image; a point doublet beyond
/// far_ratio diameters (0: never).
double wake_panel_potential(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& fa, const Vec3& fb,
                            bool symmetric, double far_ratio = 0.0);

/// rhs[i] -= sum over the wake panel rows r < rows, strips j < ns, of mu[r ns + j] times the
/// potential wake_panel_potential gives at pts[i] of the panel with front nodes (r, j), (r, j + 1)
/// and back nodes (r + 1, j), (r + 1, j + 1) (nodes: (rows + 1) (ns + 1), row-major), in the same
/// order and with the same arithmetic (panels with mu = 0 skipped), the node distances shared.
void wake_rows_potential(const std::vector<Vec3>& pts, const std::vector<Vec3>& nodes, int rows, int ns,
                         const std::vector<double>& mu, bool symmetric, double far_ratio, Eigen::VectorXd& rhs);

/// Velocity (and gradient, row-major, added when grad is not null) of unit source strength of a
/// panel at p: closed form (distances smoothed) within 0.3 far, the three-point Gauss rule on
/// each triangle out to far, a point source beyond.
void source_unit(const Vec3& p, const std::array<Vec3, 4>& v, const Vec3& c, double area, double far,
                 double smoothing, Vec3& u, double* grad);

/// The body's sources seen from wake points, with their strengths sigma (per panel, m/s): every
/// panel (and its image) a point source sigma A at its centroid, summed by the point sources'
/// treecode (source_tree.hpp; opening ratio theta, 0: the direct sum), and within far_ratio
/// diameters source_unit's closer forms in its place: its three-point Gauss rule on each triangle
/// (precomputed here, gathered per point and summed by the vectorised kernel) beyond 0.3 far_ratio
/// diameters, its closed forms (smoothing) within; the tree finds these panels. far_ratio = 0:
/// the closed forms for every panel (and theta 0). add_reference, the twin for the tests, sums
/// source_unit panel by panel. geo and sigma must outlive the object.
class SourcePanels {
public:
  SourcePanels(const PanelMesh& mesh, const std::vector<Vec3>& nodes, const PanelGeometry& geo,
               const std::vector<double>& sigma, double far_ratio, double smoothing,
               double theta = PointSourceTree::kTheta);
  struct Scratch {  // one per thread
    std::vector<double> x, y, z, q;
    std::vector<std::uint32_t> near;
  };
  /// adds the velocity at P to u and, when g is not null, its gradient (row-major) to g
  void add(const Vec3& P, double u[3], double* g, Scratch& work) const;
  void add_reference(const Vec3& P, double u[3], double* g) const;

private:
  int nb_ = 0;
  bool sym_ = false;
  double far_ratio_ = 0.0, smoothing_ = 0.0;
  const PanelGeometry* geo_ = nullptr;
  const std::vector<double>& sigma_;
  std::vector<std::array<Vec3, 4>> V_, MV_;
  static constexpr std::size_t kGauss = 7;  // the intermediate zone's points a panel
  std::vector<double> cx_, cy_, cz_, q_, gx_, gy_, gz_, gq_;
  Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();
  PointSourceTree tree_;
};

}  // namespace swirl::aero::panel_detail
