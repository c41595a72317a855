#include "swirl/aero/wing.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <sstream>
#include <utility>

namespace swirl::aero {

std::vector<double> spacing(Spacing s, int n) {
  if (n < 1) throw std::invalid_argument("spacing: at least one interval");
  std::vector<double> e(static_cast<std::size_t>(n) + 1);
  for (int j = 0; j <= n; ++j) {
    const double t = static_cast<double>(j) / n;
    switch (s) {
      case Spacing::uniform: e[j] = t; break;
      case Spacing::cosine: e[j] = 0.5 * (1.0 - std::cos(std::numbers::pi * t)); break;
      case Spacing::half_cosine: e[j] = std::sin(0.5 * std::numbers::pi * t); break;
    }
  }
  e.front() = 0.0;
  e.back() = 1.0;
  return e;
}

namespace {

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

void finite(double v, const std::string& key) {
  if (!std::isfinite(v)) throw GeometryError(key, key + " is not a finite number");
}

}  // namespace

// Section properties at station y.
WingSection section_at(const WingSpec& w, double y) {
  WingSection s;
  s.y = y;
  if (!w.sections.empty()) {
    const auto& t = w.sections;
    std::size_t k = 0;
    while (k + 2 < t.size() && y > t[k + 1].y) ++k;
    const double f = (y - t[k].y) / (t[k + 1].y - t[k].y);
    auto lerp = [f](double a, double b) { return a + f * (b - a); };
    s.chord = lerp(t[k].chord, t[k + 1].chord);
    s.twist_rad = w.incidence_rad + lerp(t[k].twist_rad, t[k + 1].twist_rad);
    s.x_le = lerp(t[k].x_le, t[k + 1].x_le);
    s.z_le = lerp(t[k].z_le, t[k + 1].z_le) + y * std::tan(w.dihedral_rad);
    return s;
  }
  const double eta = y / w.semi_span;
  s.chord = w.elliptic ? w.chord * std::sqrt(std::max(0.0, 1.0 - eta * eta)) : w.chord;
  s.twist_rad = w.incidence_rad + w.twist_rad * eta;
  s.x_le = w.x_le + y * std::tan(w.sweep_rad) + (w.elliptic ? 0.25 * (w.chord - s.chord) : 0.0);
  s.z_le = y * std::tan(w.dihedral_rad);
  return s;
}

void check_grid(const SurfaceGrid& g) {
  if (g.nc < 1 || g.ns < 1 || g.node_count() != static_cast<std::size_t>((g.nc + 1) * (g.ns + 1)))
    throw GeometryError("nodes", "surface grid: wrong node count");
  for (std::size_t k = 0; k < g.nodes.size(); ++k)
    if (!g.nodes[k].allFinite())
      throw GeometryError("nodes", "surface node " + std::to_string(k) + " is not finite");
  double ref = 0.0;
  for (int j = 0; j <= g.ns; ++j) ref = std::max(ref, (g.node(g.nc, j) - g.node(0, j)).norm());
  for (int i = 0; i < g.nc; ++i)
    for (int j = 0; j < g.ns; ++j) {
      const Vec3 d1 = g.node(i + 1, j + 1) - g.node(i, j);
      const Vec3 d2 = g.node(i, j + 1) - g.node(i + 1, j);
      const double area = 0.5 * d1.cross(d2).norm();
      if (!(area > 1e-12 * ref * ref))
        throw GeometryError("nodes", "panel (chordwise " + std::to_string(i) + ", spanwise " +
                                         std::to_string(j) + ") is degenerate (area " + num(area) +
                                         " m^2)");
    }
}

namespace {

void check_spec(const WingSpec& w) {
  finite(w.semi_span, "wing.semi_span");
  if (!(w.semi_span > 0.0)) throw GeometryError("wing.semi_span", "the semi-span must be positive");
  for (auto [v, k] : {std::pair{w.incidence_rad, "wing.incidence"}, {w.twist_rad, "wing.twist"},
                      {w.sweep_rad, "wing.sweep"}, {w.dihedral_rad, "wing.dihedral"},
                      {w.x_le, "wing.x_le"}})
    finite(v, k);
  if (w.spanwise < 1) throw GeometryError("wing.aero_mesh.spanwise", "at least one strip");
  if (w.chordwise < 1) throw GeometryError("wing.aero_mesh.chordwise", "at least one panel");
  if (w.sections.empty()) {
    finite(w.chord, "wing.chord");
    if (!(w.chord > 0.0)) throw GeometryError("wing.chord", "the chord must be positive, got " + num(w.chord));
  } else {
    const auto& t = w.sections;
    if (t.size() < 2) throw GeometryError("wing.sections", "at least two sections (root and tip)");
    for (std::size_t k = 0; k < t.size(); ++k) {
      const std::string p = "wing.sections." + std::to_string(k);
      finite(t[k].y, p + ".y");
      finite(t[k].chord, p + ".chord");
      finite(t[k].twist_rad, p + ".twist");
      finite(t[k].x_le, p + ".x_le");
      finite(t[k].z_le, p + ".z_le");
      if (!(t[k].chord > 0.0))
        throw GeometryError(p + ".chord", "section chord must be positive, got " + num(t[k].chord));
      if (k > 0 && !(t[k].y > t[k - 1].y))
        throw GeometryError(p + ".y", "sections cross or repeat: y = " + num(t[k].y) +
                                          " is not greater than the previous y = " + num(t[k - 1].y));
    }
    if (std::fabs(t.front().y) > 1e-9 * w.semi_span)
      throw GeometryError("wing.sections.0.y", "the first section must be the root, y = 0");
    if (std::fabs(t.back().y - w.semi_span) > 1e-9 * w.semi_span)
      throw GeometryError("wing.sections." + std::to_string(t.size() - 1) + ".y",
                          "the last section must be the tip, y = semi_span = " + num(w.semi_span));
  }
}

}  // namespace

namespace {

// The grid of rows k = 0..rows of section points at every spanwise station: point(k) gives the
// point's chord fractions (x, z) before the section's chord, twist and leading edge place it.
template <class Point>
SurfaceGrid mesh_sections(const WingSpec& w, int rows, Point point) {
  SurfaceGrid g;
  g.nc = rows;
  g.ns = w.spanwise;
  g.symmetric = w.symmetric;
  g.nodes.resize(static_cast<std::size_t>((g.nc + 1) * (g.ns + 1)));
  const auto eta = spacing(w.span_spacing, w.spanwise);
  for (int j = 0; j <= g.ns; ++j) {
    const double y = eta[j] * w.semi_span;
    const WingSection s = section_at(w, y);
    const double ct = std::cos(s.twist_rad), st = std::sin(s.twist_rad);
    for (int k = 0; k <= g.nc; ++k) {
      const auto [xs, zs] = point(k);
      g.node(k, j) = Vec3(s.x_le + s.chord * (xs * ct + zs * st), y, s.z_le + s.chord * (-xs * st + zs * ct));
    }
  }
  try {
    check_grid(g);
  } catch (const GeometryError& e) {
    const std::string key = !w.sections.empty() ? "wing.sections" : "wing.aero_mesh";
    throw GeometryError(key, std::string("the wing cannot be meshed: ") + e.what());
  }
  return g;
}

}  // namespace

SurfaceGrid build_surface(const WingSpec& w) {
  check_spec(w);
  const auto xi = spacing(w.chord_spacing, w.chordwise);
  return mesh_sections(w, w.chordwise, [&](int i) { return std::pair{xi[i], w.airfoil.camber(xi[i])}; });
}

SurfaceGrid build_thick_surface(const WingSpec& w) {
  check_spec(w);
  if (!(w.airfoil.max_thickness() > 0.0))
    throw GeometryError("wing.airfoil", "surface panels need a thick airfoil (NACA 4-digit with "
                                        "thickness), got " + w.airfoil.name());
  // one panel a side is a flat upper and lower panel on the same chord line: no thickness
  if (w.chordwise < 2)
    throw GeometryError("wing.aero_mesh.chordwise", "surface panels need at least 2 panels a side (upper and lower), "
                                                    "got " + std::to_string(w.chordwise));
  if (w.sections.empty() && w.elliptic)
    throw GeometryError("wing.planform", "surface panels need a chord at every station, and the elliptic planform "
                                         "closes to zero chord at the tip (no closed thick body there): give "
                                         "wing.sections with a finite tip chord, or use vortex_lattice or lifting_line");
  const auto xi = spacing(w.chord_spacing, w.chordwise);
  const int n = w.chordwise;
  return mesh_sections(w, 2 * n, [&](int k) {
    const bool upper = k >= n;
    double xs = 0.0, zs = 0.0;
    w.airfoil.surface(xi[upper ? k - n : n - k], upper, xs, zs);
    return std::pair{xs, zs};
  });
}

}  // namespace swirl::aero
