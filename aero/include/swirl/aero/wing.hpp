#pragma once
// Lifting-surface geometry: a half wing (root at y = 0, tip at y = semi_span) described by its
// planform and sections, meshed into a structured grid of mean-surface (camber) nodes.
//
// Frame B (body = the wing's own frame, equal to the global frame G at rest): x downstream,
// y root -> tip, z up. Each section is a chord line from its leading edge (x_le, y, z_le) rotated
// nose up by its twist theta about the leading edge; a mean-surface point at chord fraction xi
// with camber height zc(xi) (airfoil.hpp) is
//   x = x_le + c (xi cos theta + zc sin theta),   z = z_le + c (-xi sin theta + zc cos theta).
// theta(y) = incidence + twist_tip * y / semi_span (linear) or the sections' twist + incidence.
// Rectangular: chord c; elliptic: c sqrt(1 - (y/s)^2) with a straight quarter-chord line
// (x_le = x_le_root + c_root/4 - c(y)/4); sweep moves the leading edge by y tan(sweep); dihedral
// lifts it by y tan(dihedral). Tabulated sections are interpolated linearly in y.
// Spacings on [0, 1]: uniform eta_j = j/n; cosine eta_j = (1 - cos(pi j/n))/2 (clusters at both
// ends); half-cosine eta_j = sin(pi j/(2 n)) (clusters at the tip).
#include "swirl/aero/airfoil.hpp"

#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <vector>

namespace swirl::aero {

using Vec3 = Eigen::Vector3d;

/// A geometry that cannot be meshed. key() names the input that is wrong, in the case-file
/// spelling ("wing.chord", "wing.sections.2.y"), so the caller can point at the line.
class GeometryError : public std::invalid_argument {
public:
  GeometryError(std::string key, const std::string& what)
      : std::invalid_argument(what), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

private:
  std::string key_;
};

enum class Spacing { uniform, cosine, half_cosine };

struct WingSection {
  double y = 0.0, chord = 0.0, twist_rad = 0.0, x_le = 0.0, z_le = 0.0;
};

struct WingSpec {
  double semi_span = 1.0;        ///< m
  bool symmetric = true;         ///< root: symmetry (mirror image seen by the aerodynamics)
  bool elliptic = false;         ///< planform when sections is empty
  double chord = 1.0;            ///< m (root chord for elliptic)
  double incidence_rad = 0.0;    ///< root section, nose up
  double twist_rad = 0.0;        ///< tip relative to root, linear
  double sweep_rad = 0.0;        ///< leading-edge sweep, tip aft positive
  double dihedral_rad = 0.0;     ///< tip up positive
  double x_le = 0.0;             ///< m, root leading edge
  std::vector<WingSection> sections;  ///< replaces chord, planform, twist and sweep
  Airfoil airfoil = Airfoil::flat();
  int spanwise = 8;              ///< strips on the half span
  int chordwise = 4;             ///< panels along the chord
  Spacing span_spacing = Spacing::cosine;
  Spacing chord_spacing = Spacing::uniform;
};

/// Structured grid of mean-surface nodes: node(i, j), i = 0..nc chordwise (0 = leading edge),
/// j = 0..ns spanwise (0 = root). Positions in frame B, m.
struct SurfaceGrid {
  int nc = 0, ns = 0;
  std::vector<Vec3> nodes;  ///< (nc+1)*(ns+1), index i*(ns+1)+j
  bool symmetric = false;
  const Vec3& node(int i, int j) const { return nodes[static_cast<std::size_t>(i * (ns + 1) + j)]; }
  Vec3& node(int i, int j) { return nodes[static_cast<std::size_t>(i * (ns + 1) + j)]; }
  std::size_t node_count() const { return nodes.size(); }
  int panel_count() const { return nc * ns; }
};

/// Spacing on [0, 1] with n intervals.
std::vector<double> spacing(Spacing s, int n);

/// Meshes the spec. Throws GeometryError (zero or negative chord, crossing or unordered sections,
/// non-finite values, degenerate panels).
SurfaceGrid build_surface(const WingSpec& spec);

/// The section at span station y (m) as build_surface places it: chord, leading edge (sweep,
/// dihedral, the elliptic planform's straight quarter-chord line) and twist (incidence included).
WingSection section_at(const WingSpec& spec, double y);

/// Meshes the closed thick surface of the spec for surface panels (panels.hpp): node(k, j),
/// k = 0..2 chordwise around the section, from the trailing edge along the lower surface
/// (k = 0) to the leading edge (k = chordwise) and back along the upper surface to the trailing
/// edge (k = 2 chordwise), at the mean-line stations of chord_spacing; j = 0..spanwise as in
/// build_surface. The lower and upper points of station xi are the airfoil's surface points
/// (airfoil.hpp), placed in the section by its chord, twist and leading edge like the mean line.
/// A flat airfoil has no thickness to mesh: GeometryError with key "wing.airfoil".
SurfaceGrid build_thick_surface(const WingSpec& spec);

/// Checks a grid set from outside (finite nodes, non-degenerate panels). Throws GeometryError
/// with key "nodes".
void check_grid(const SurfaceGrid& g);

}  // namespace swirl::aero
