#include "swirl/coupling/structure_from_case.hpp"

#include "swirl/aero/wing.hpp"
#include "swirl/coupling/aero_run.hpp"
#include "swirl/coupling/case.hpp"
#include "swirl/coupling/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace swirl::coupling {

namespace {

constexpr double kPi = 3.14159265358979323846;

multibody::Profile profile(const caseio::Case& c, const std::string& path) {
  multibody::Profile p;
  for (const auto& row : c.table(path)) p.points.push_back({row.at(0), row.at(1)});
  return p;
}


}  // namespace

std::string case_key(const multibody::SpecError& e) {
  static const std::map<std::string, std::string> beam = {
      {"beam.length", "wing.semi_span"},
      {"beam.elements", "wing.structure.elements"},
      {"beam.chord", "wing.chord"},
      {"beam.elastic_axis", "wing.structure.elastic_axis"},
      {"beam.cg", "wing.structure.cg"},
      {"beam.EI_flap", "wing.structure.EI_flap"},
      {"beam.EI_lag", "wing.structure.EI_lag"},
      {"beam.GJ", "wing.structure.GJ"},
      {"beam.mass", "wing.structure.mass_per_length"},
      {"beam.inertia", "wing.structure.inertia_per_length"},
      {"beam.beta", "wing.structure.damping.stiffness_proportional"},
      {"beam.thickness_inertia_share", "wing.structure"}};
  static const std::map<std::string, std::string> pylon = {
      {"pylon.station_y", "span_fraction"},    {"pylon.pivot_G", "hub"},
      {"pylon.hub_ahead", "hub_ahead"},        {"pylon.mass", "mass"},
      {"pylon.hub_radius", "hub_radius"},      {"pylon.k_pitch", "pylon.pitch_stiffness"},
      {"pylon.k_yaw", "pylon.yaw_stiffness"},  {"pylon.damping", "pylon"},
      {"pylon.polar_inertia", "mass.polar_inertia"}, {"pylon.pylon_inertia", "mass.pylon_inertia"}};
  if (auto it = beam.find(e.field); it != beam.end()) return it->second;
  if (auto it = pylon.find(e.field); it != pylon.end())
    return fmt::format("propellers.{}.{}", std::max(e.index, 0), it->second);
  return e.field;
}

// Beam: the elastic axis at x = x_le + elastic_axis chord, straight along y from the root
// (clamped) to the semi-span. Pylon j: at y = span_fraction semi_span on the beam; on a rigid
// wing the pivot is pivot_ahead ahead of the quarter chord (welded to ground); without a wing,
// pivot = hub + (hub_ahead, 0, 0). Rotor angular velocity about +x: -2 pi rpm/60 for
// counterclockwise seen from the front (looking downstream, along +x), + for clockwise.
multibody::StructureSpec structure_spec(const caseio::Case& c, const StructureOptions& opt) {
  multibody::StructureSpec spec;
  const bool wing = c.has("wing");
  const double semi_span = wing ? c.real("wing.semi_span") : 0.0;
  if (wing && c.has("wing.structure")) {
    const std::string s = "wing.structure.";
    if (c.count("wing.sections") > 0 || c.text("wing.planform") != "rectangular")
      c.fail("wing.structure", "the beam model needs a rectangular planform with a constant chord (wing.chord)");
    if (c.real("wing.sweep") != 0.0) c.fail("wing.sweep", "the beam model is straight along y: sweep must be 0 with a structure");
    if (c.real("wing.dihedral") != 0.0) c.fail("wing.dihedral", "the beam model is straight along y: dihedral must be 0 with a structure");
    if (!c.has("wing.chord")) c.fail("wing.chord", "the beam model needs the chord");
    multibody::BeamSpec b;
    b.length = semi_span;
    b.elements = static_cast<int>(c.integer(s + "elements"));
    b.chord = c.real("wing.chord");
    b.x_le = c.real("wing.x_le");
    b.elastic_axis = c.real(s + "elastic_axis");
    b.cg = c.real(s + "cg");
    b.EI_flap = profile(c, s + "EI_flap");
    b.EI_lag = profile(c, s + "EI_lag");
    b.GJ = profile(c, s + "GJ");
    b.mass = profile(c, s + "mass_per_length");
    b.inertia = profile(c, s + "inertia_per_length");
    b.beta = c.real(s + "damping.stiffness_proportional");
    spec.beam = b;
  }
  if (!opt.propellers) return spec;
  for (std::size_t i = 0; i < c.count("propellers"); ++i) {
    const std::string p = fmt::format("propellers.{}.", i);
    multibody::PylonSpec y;
    y.pivot_ahead = c.real(p + "pivot_ahead");
    y.hub_ahead = c.real(p + "hub_ahead");
    if (wing) {
      if (!c.has(p + "span_fraction")) c.fail(p + "span_fraction", "a propeller on a wing needs its span station");
      y.station_y = c.real(p + "span_fraction") * semi_span;
      if (!spec.beam) {
        // the quarter chord of the section as the aerodynamic mesh places it (sweep, dihedral,
        // sections' z_le, twist about the leading edge)
        const aero::WingSection sec = aero::section_at(wing_spec(c), y.station_y);
        y.pivot_G = Eigen::Vector3d(sec.x_le + 0.25 * sec.chord * std::cos(sec.twist_rad) - y.pivot_ahead,
                                    y.station_y, sec.z_le - 0.25 * sec.chord * std::sin(sec.twist_rad));
      }
    } else {
      if (!c.has(p + "hub")) c.fail(p + "hub", "a propeller without a wing needs its hub position");
      const auto& h = c.reals(p + "hub");
      y.pivot_G = Eigen::Vector3d(h.at(0) + y.hub_ahead, h.at(1), h.at(2));
    }
    y.hinged = c.has(p + "pylon");
    if (y.hinged) {
      y.k_pitch = c.real(p + "pylon.pitch_stiffness");
      y.k_yaw = c.real(p + "pylon.yaw_stiffness");
      y.c_pitch = c.real(p + "pylon.pitch_damping");
      y.c_yaw = c.real(p + "pylon.yaw_damping");
    }
    y.blades = static_cast<int>(c.integer(p + "blades"));
    y.radius = c.real(p + "radius");
    y.hub_radius = c.real(p + "hub_radius");
    if (!(y.hub_radius < y.radius)) c.fail(p + "hub_radius", "must be less than the radius");
    y.blade_mass = c.real(p + "mass.blades");
    y.motor_mass = c.real(p + "mass.motor");
    if (c.has(p + "mass.polar_inertia")) y.polar_inertia = c.real(p + "mass.polar_inertia");
    if (c.has(p + "mass.pylon_inertia")) y.pylon_inertia = c.real(p + "mass.pylon_inertia");
    const double rpm = opt.rpm ? *opt.rpm : c.real(p + "rpm");
    const double W = rpm * 2.0 * kPi / 60.0;
    y.omega_x = c.text(p + "rotation") == "counterclockwise" ? -W : W;
    spec.pylons.push_back(y);
  }
  return spec;
}

std::unique_ptr<multibody::StructureModel> build_structure(const caseio::Case& c, const StructureOptions& opt) {
  const multibody::StructureSpec spec = structure_spec(c, opt);
  try {
    return std::make_unique<multibody::StructureModel>(spec);
  } catch (const multibody::SpecError& e) {
    c.fail(case_key(e), e.what());
  }
}

}  // namespace swirl::coupling
