// The one declaration of every case-file option. Validation, `swirl schema` and the README's
// key reference are generated from this table; nothing else lists the keys.
#include "swirl/coupling/schema.hpp"
#include "swirl/aero/particles.hpp"  // kDefaultMaxStretch

#include <fmt/format.h>

#include <cmath>
#include <sstream>

namespace swirl::caseio {
namespace {

// A small builder so each option reads as one line of the table.
struct Decl {
  Option o;
  Decl(std::string path, Kind kind, std::string unit, std::string meaning) {
    o.path = std::move(path);
    o.kind = kind;
    o.unit = std::move(unit);
    o.meaning = std::move(meaning);
  }
  Decl& def(std::string value) { o.default_value = std::move(value); return *this; }
  Decl& computed(std::string doc) { o.default_doc = std::move(doc); return *this; }
  Decl& req() { o.required = true; return *this; }
  Decl& implicit() { o.implicit = true; return *this; }
  Decl& gt(double v) { o.min = v; o.min_inclusive = false; return *this; }
  Decl& ge(double v) { o.min = v; o.min_inclusive = true; return *this; }
  Decl& lt(double v) { o.max = v; o.max_inclusive = false; return *this; }
  Decl& le(double v) { o.max = v; o.max_inclusive = true; return *this; }
  Decl& choices(std::vector<std::string> c) { o.choices = std::move(c); return *this; }
  Decl& columns(std::vector<std::string> c) { o.columns = std::move(c); return *this; }
  Decl& size(int n) { o.size = n; return *this; }
  Decl& increasing() { o.increasing = true; return *this; }
  operator Option() const { return o; }
};

Decl section(std::string path, std::string meaning) {
  return Decl(std::move(path), Kind::Section, "", std::move(meaning));
}
Decl real(std::string path, std::string unit, std::string meaning) {
  return Decl(std::move(path), Kind::Real, std::move(unit), std::move(meaning));
}
Decl integer(std::string path, std::string meaning) {
  return Decl(std::move(path), Kind::Integer, "-", std::move(meaning));
}
Decl choice(std::string path, std::vector<std::string> values, std::string meaning) {
  return Decl(std::move(path), Kind::Choice, "", std::move(meaning)).choices(std::move(values));
}
Decl profile(std::string path, std::string unit, std::string meaning) {
  Decl d(path, Kind::RealOrTable, unit, std::move(meaning));
  d.columns({"y/semi_span (-)", path.substr(path.rfind('.') + 1) + " (" + unit + ")"});
  return d;
}

std::vector<Option> build() {
  std::vector<Option> v;
  auto add = [&v](const Decl& d) { v.push_back(d); };

  add(Decl("case", Kind::Text, "", "name of the case, used for the output folder")
          .computed("the case file's name without its extension"));

  add(section("flow", "freestream").req());
  add(real("flow.speed", "m/s", "freestream speed; the air moves along +x").req().ge(0.0));
  add(real("flow.density", "kg/m^3", "air density").def("1.225").gt(0.0));
  add(real("flow.alpha", "deg", "angle of attack: the freestream is tilted up by alpha about +y")
          .def("0.0").ge(-90.0).le(90.0));
  add(real("flow.kinematic_viscosity", "m^2/s", "kinematic viscosity of the air (wake diffusion)")
          .def("1.5e-5").gt(0.0));

  add(section("time", "time marching; give exactly one of duration and steps").req());
  add(real("time.dt", "s", "time step").req().gt(0.0));
  add(real("time.duration", "s", "simulated time").gt(0.0));
  add(integer("time.steps", "number of time steps").ge(1));

  add(section("wing", "the half wing, root at y = 0 (absent: an isolated propeller)"));
  add(real("wing.semi_span", "m", "half-wing span from root to tip along +y").req().gt(0.0));
  add(choice("wing.root", {"symmetry", "free"},
             "symmetry: the aerodynamics see the mirror image (full wing, mirrored propellers "
             "turning the other way); free: the half wing alone")
          .def("symmetry"));
  add(choice("wing.planform", {"rectangular", "elliptic"},
             "planform when no sections are given; elliptic: chord is the root chord (zero at the tip: not with surface panels)")
          .def("rectangular"));
  add(real("wing.chord", "m", "chord (root chord for an elliptic planform); not with sections")
          .gt(0.0));
  add(real("wing.incidence", "deg", "incidence of the root section, nose up").def("0.0")
          .ge(-45.0).le(45.0));
  add(real("wing.twist", "deg", "tip twist relative to the root, linear along the span, nose up")
          .def("0.0").ge(-45.0).le(45.0));
  add(real("wing.sweep", "deg", "leading-edge sweep angle, tip aft positive").def("0.0")
          .ge(-60.0).le(60.0));
  add(real("wing.dihedral", "deg", "dihedral angle, tip up positive").def("0.0")
          .ge(-45.0).le(45.0));
  add(real("wing.x_le", "m", "x of the root leading edge").def("0.0"));
  add(Decl("wing.sections", Kind::List, "",
           "tabulated planform, root to tip (y strictly increasing, from 0 to semi_span); "
           "replaces chord, planform, twist and sweep"));
  add(real("wing.sections[].y", "m", "spanwise station").req().ge(0.0));
  add(real("wing.sections[].chord", "m", "chord").req().gt(0.0));
  add(real("wing.sections[].twist", "deg", "twist, nose up").def("0.0").ge(-45.0).le(45.0));
  add(real("wing.sections[].x_le", "m", "x of the leading edge").def("0.0"));
  add(real("wing.sections[].z_le", "m", "z of the leading edge, before wing.dihedral (which adds y tan(dihedral))").def("0.0"));
  add(Decl("wing.airfoil", Kind::Text, "", "section shape: NACA followed by 4 digits, or flat (lifting lines need a shipped polar: NACA0012)")
          .def("NACA0012"));
  add(section("wing.aero_mesh", "aerodynamic discretisation of the wing").implicit());
  add(choice("wing.aero_mesh.model", {"panel", "vortex_lattice", "lifting_line"},
             "panel: thick surface panels; vortex_lattice: rings on the mean surface; "
             "lifting_line: one vortex ring per strip, its circulation from the airfoil's shipped "
             "polar (NACA0012)")
          .def("panel"));
  add(integer("wing.aero_mesh.spanwise", "strips along the half span").def("24").ge(1).le(1000));
  add(integer("wing.aero_mesh.chordwise", "panels along the chord (per side for panels, at least 2; lifting lines have one)")
          .def("12").ge(1).le(500));
  add(choice("wing.aero_mesh.spacing", {"uniform", "cosine", "half-cosine"},
             "spanwise distribution; half-cosine clusters at the tip")
          .def("cosine"));
  add(choice("wing.aero_mesh.chordwise_spacing", {"uniform", "cosine"},
             "chordwise distribution; cosine clusters at both edges")
          .def("cosine"));
  add(section("wing.motion", "prescribed rigid motion, aero-only runs (not with structure)"));
  add(section("wing.motion.pitch", "harmonic pitch a sin(2 pi f t + phase) about a chord axis"));
  add(real("wing.motion.pitch.amplitude", "deg", "pitch amplitude").req().ge(0.0).le(30.0));
  add(real("wing.motion.pitch.frequency", "Hz", "pitch frequency").req().gt(0.0));
  add(real("wing.motion.pitch.axis", "-", "pitch axis as a chord fraction from the leading edge")
          .def("0.25").ge(-1.0).le(2.0));
  add(real("wing.motion.pitch.phase", "deg", "phase of the pitch motion").def("0.0"));
  add(section("wing.motion.plunge", "harmonic plunge h sin(2 pi f t + phase), positive up"));
  add(real("wing.motion.plunge.amplitude", "m", "plunge amplitude").req().ge(0.0));
  add(real("wing.motion.plunge.frequency", "Hz", "plunge frequency").req().gt(0.0));
  add(real("wing.motion.plunge.phase", "deg", "phase of the plunge motion").def("0.0"));

  add(section("wing.structure", "flexible wing beam (absent: rigid wing)"));
  add(integer("wing.structure.elements", "rigid beam segments from root to tip")
          .def("20").ge(1).le(500));
  add(real("wing.structure.elastic_axis", "-", "elastic axis, chord fraction from the leading edge")
          .req().ge(0.0).le(1.0));
  add(real("wing.structure.cg", "-", "section centre of gravity, chord fraction from the leading edge")
          .req().ge(0.0).le(1.0));
  add(profile("wing.structure.mass_per_length", "kg/m", "mass per unit span").req().gt(0.0));
  add(profile("wing.structure.inertia_per_length", "kg m",
              "torsional mass moment of inertia per unit span about the elastic axis")
          .req().gt(0.0));
  add(profile("wing.structure.EI_flap", "N m^2", "flapwise (out-of-plane) bending stiffness")
          .req().gt(0.0));
  add(profile("wing.structure.EI_lag", "N m^2", "lagwise (in-plane) bending stiffness")
          .req().gt(0.0));
  add(profile("wing.structure.GJ", "N m^2", "torsional stiffness").req().gt(0.0));
  add(profile("wing.structure.EA", "N", "axial stiffness (absent: axially rigid)").gt(0.0));
  add(profile("wing.structure.GA", "N", "shear stiffness (absent: shear rigid)").gt(0.0));
  add(section("wing.structure.damping", "structural damping").implicit());
  add(real("wing.structure.damping.stiffness_proportional", "s",
           "beta of the damping matrix C = beta K; mode n gets zeta_n = beta omega_n / 2")
          .def("0.0").ge(0.0));

  add(Decl("propellers", Kind::List, "", "propellers on the wing, or one isolated propeller"));
  add(real("propellers[].span_fraction", "-",
           "pylon station as a fraction of the semi-span (with a wing)")
          .ge(0.0).le(1.0));
  add(Decl("propellers[].hub", Kind::Vector, "m", "hub position [x, y, z] (without a wing)").size(3));
  add(real("propellers[].pivot_ahead", "m", "pylon pivot distance ahead of the elastic axis (a rigid wing: of the section's quarter chord)")
          .def("0.0").ge(0.0));
  add(real("propellers[].hub_ahead", "m", "rotor plane distance ahead of the pivot")
          .def("0.0").ge(0.0));
  add(integer("propellers[].blades", "number of blades").req().ge(1).le(16));
  add(real("propellers[].radius", "m", "tip radius").req().gt(0.0));
  add(real("propellers[].hub_radius", "m", "blade root radius (less than radius)").req().ge(0.0));
  add(real("propellers[].rpm", "rev/min", "rotor speed").req().ge(0.0));
  add(choice("propellers[].rotation", {"clockwise", "counterclockwise"},
             "sense of rotation seen from the front (looking downstream, along +x)")
          .def("counterclockwise"));
  add(Decl("propellers[].chord", Kind::RealOrTable, "m", "blade chord, constant or a table")
          .columns({"r/R (-)", "chord (m)"}).req().gt(0.0));
  add(Decl("propellers[].twist", Kind::Table, "deg", "blade twist added to the collective")
          .columns({"r/R (-)", "twist (deg)"}).def("[[0.0, 0.0], [1.0, 0.0]]").ge(-90.0).le(90.0));
  add(real("propellers[].collective", "deg",
           "blade pitch at 0.75 R (required unless trim sets it)")
          .ge(-90.0).le(90.0));
  add(Decl("propellers[].airfoil", Kind::Text, "", "blade section: NACA followed by 4 digits, or flat; the blades need a shipped polar: NACA0012 so far")
          .def("NACA0012"));
  add(section("propellers[].mass", "masses; absent keys: a massless propeller").implicit());
  add(real("propellers[].mass.blades", "kg", "mass of all blades together").def("0.0").ge(0.0));
  add(real("propellers[].mass.motor", "kg", "motor mass on the non-rotating hub").def("0.0").ge(0.0));
  add(real("propellers[].mass.polar_inertia", "kg m^2",
           "rotor polar moment about the shaft (overrides the value from the blade masses)")
          .gt(0.0));
  add(real("propellers[].mass.pylon_inertia", "kg m^2",
           "pitch (= yaw) moment of inertia of everything on the pylon about the pivot, rotor "
           "included (overrides the value from the masses and offsets)")
          .gt(0.0));
  add(section("propellers[].pylon", "pylon hinges (absent: the hub is rigidly mounted)"));
  add(real("propellers[].pylon.pitch_stiffness", "N m/rad", "pitch hinge spring").req().gt(0.0));
  add(real("propellers[].pylon.yaw_stiffness", "N m/rad", "yaw hinge spring").req().gt(0.0));
  add(real("propellers[].pylon.pitch_damping", "N m s/rad", "pitch hinge damper").def("0.0").ge(0.0));
  add(real("propellers[].pylon.yaw_damping", "N m s/rad", "yaw hinge damper").def("0.0").ge(0.0));
  add(section("propellers[].blade_elements", "the hybrid mode's blade-element rotor (Pitt-Peters inflow)").implicit());
  add(Decl("propellers[].blade_elements.tip_loss", Kind::Boolean, "",
           "Prandtl tip and hub loss on the inflow (false: the Pitt-Peters inflow as it is)").def("true"));
  add(Decl("propellers[].blade_elements.swirl", Kind::Boolean, "",
           "the wake's swirl by local angular momentum (false: no swirl)").def("true"));
  add(section("propellers[].aero_mesh", "aerodynamic discretisation of each blade").implicit());
  add(integer("propellers[].aero_mesh.radial", "blade elements from root to tip").def("16")
          .ge(2).le(200));

  add(choice("interaction", {"none", "hybrid", "fully_coupled"},
             "none: propeller aerodynamics off; hybrid: blade elements with dynamic inflow, no "
             "aerodynamic interaction; fully_coupled: lifting lines and wing in one particle wake "
             "(an isolated propeller: its lifting lines and their particle wake)")
          .def("none"));
  add(choice("interaction_paths", {"both", "propellers_to_wing", "none"},
             "fully_coupled only: which way the flow reaches across. both: one flow (the propellers' "
             "particles join the wing's wake); propellers_to_wing: the wing sees the propellers and "
             "their wakes, the propellers see neither the wing nor its wake nor each other (a one-way diagnostic: "
             "their particles pass through the wing); none: each propeller in its own particle wake "
             "alone, the wing in its own (the lifting-line propeller without interaction)")
          .def("both"));

  add(section("trim", "propeller trim at each run's speed").implicit());
  add(choice("trim.condition", {"none", "windmilling", "thrusting"},
             "windmilling: collective for zero mean torque; thrusting: for the given thrust")
          .def("none"));
  add(real("trim.thrust", "N", "target mean thrust per propeller (thrusting only)").gt(0.0));

  add(section("wake", "wake model").implicit());
  add(Decl("wake.particles", Kind::Boolean, "", "convert the wake panels into vortex particles")
          .def("true"));
  add(integer("wake.panel_rows", "rows of trailing-edge wake panels before particles (the wing: at "
                                 "least, and the rows that span one reference chord at flow.speed; "
                                 "propellers' lifting lines: exactly)")
          .def("1").ge(1).le(100));
  add(real("wake.box_length", "m", "particles farther downstream of the geometry are deleted")
          .def("10.0").gt(0.0));
  add(real("wake.core_radius", "m",
           "vortex-particle core radius (high-order algebraic kernel); also smooths the lattice "
           "lines seen from the wake")
          .computed("max(flow.speed * time.dt, semi_span / spanwise)").gt(0.0));
  add(real("wake.max_stretch", "-",
           "a particle whose strength grows by vortex stretching to more than this many times its "
           "strength when shed stops the run as blown up (exit 1; a huge value, 1e300, switches "
           "the check off)")
          .def(fmt::format("{:g}", aero::kDefaultMaxStretch)).gt(1.0));
  add(choice("wake.summation", {"fmm", "direct"},
             "induced velocity of the particles: fmm (fast multipole method; direct when that is "
             "cheaper) or direct summation")
          .def("fmm"));
  add(integer("wake.fmm_order", "expansion order of the fast multipole method: its one accuracy "
                                "setting (9: rms velocity error about 1e-4 or less)")
          .def("9").ge(2).le(16));
  add(integer("wake.fmm_check", "targets per evaluation also summed directly, to report the fast "
                                "summation's error (0: none; --check-fast sets 64)")
          .def("0").ge(0).le(100000));

  add(section("coupling", "strong aero-structure coupling per time step").implicit());
  add(real("coupling.tolerance", "-", "relative interface residual that ends the sub-iterations")
          .def("1.0e-6").gt(0.0).lt(1.0));
  add(integer("coupling.max_iterations", "sub-iterations per step before the run stops")
          .def("20").ge(1).le(1000));
  add(choice("coupling.acceleration", {"constant", "aitken", "iqn-ils"},
             "sub-iteration acceleration").def("iqn-ils"));
  add(real("coupling.relaxation", "-", "relaxation factor (constant; first step of the others)")
          .def("0.5").gt(0.0).le(1.0));
  add(integer("coupling.reuse", "iqn-ils: earlier time steps whose columns the least squares keep "
                                "(more can save iterations on a smooth response and stall on a fast-changing one)")
          .def("2").ge(0).le(100));
  add(choice("coupling.predictor", {"structure", "linear"},
             "first iterate of a step: structure (the structure stepped under loads extrapolated "
             "linearly from the last two steps) or linear (the node frames extrapolated linearly)")
          .def("structure"));

  add(section("excitation", "impulse that starts the response (absent: none)"));
  add(choice("excitation.type", {"blended_impulse"},
             "blended_impulse: force rising and falling smoothly (1 - cos) over the duration")
          .def("blended_impulse"));
  add(Decl("excitation.station", Kind::RealOrChoice, "m",
           "spanwise station y, or tip; hub for an isolated propeller on its pylon (the force at the hub centre)")
          .choices({"tip", "hub"}).req().gt(0.0));
  add(real("excitation.force", "N", "peak force, positive up").req());
  add(real("excitation.duration", "s", "impulse duration").req().gt(0.0));
  add(real("excitation.chord_offset", "-",
           "application point in chords from the elastic axis, positive aft")
          .def("0.0").ge(-1.0).le(1.0));
  add(real("excitation.start", "s", "time the impulse begins").def("0.0").ge(0.0));

  add(section("sweep", "flutter sweep over freestream speed (swirl sweep)"));
  add(Decl("sweep.speeds", Kind::RealList, "m/s", "freestream speeds, strictly increasing")
          .req().gt(0.0).increasing());
  add(Decl("sweep.monitor", Kind::ChoiceList, "", "channels given to the matrix pencil")
          .choices({"tip_heave", "tip_pitch", "pylon_pitch", "pylon_yaw"})
          .def("[tip_heave, tip_pitch]"));
  add(real("sweep.t_start", "s", "the matrix pencil skips the history before this time")
          .def("0.0").ge(0.0));
  add(Decl("sweep.band", Kind::Vector, "Hz", "frequency band [fmin, fmax] of the critical mode")
          .size(2).ge(0.0));

  add(section("output", "output files").implicit());
  add(Decl("output.dir", Kind::Text, "", "output folder").computed("out/<case>"));
  add(integer("output.vtk_every", "write VTK snapshots (surface, wake panels, particles, beam and pylons, "
                                  "propellers' blades; legacy ASCII in output.dir/vtk) every "
                                  "this many steps (0: never)").def("0")
          .ge(0));
  return v;
}

std::string fmt_num(double x) {
  if (x == std::floor(x) && std::fabs(x) < 1e15) return fmt::format("{}", static_cast<long long>(x));
  return fmt::format("{}", x);
}

}  // namespace

const std::vector<Option>& options() {
  static const std::vector<Option> table = build();
  return table;
}

const Option* find_option(std::string_view schema_path) {
  for (const auto& o : options())
    if (o.path == schema_path) return &o;
  return nullptr;
}

std::vector<const Option*> children_of(std::string_view parent) {
  std::vector<const Option*> out;
  for (const auto& o : options()) {
    const auto dot = o.path.rfind('.');
    const std::string_view up = dot == std::string::npos ? std::string_view{}
                                                         : std::string_view(o.path).substr(0, dot);
    if (up == parent) out.push_back(&o);
    // items of a list "a.b[]" live under "a.b[]": the list's own children
  }
  return out;
}

std::string kind_name(Kind k) {
  switch (k) {
    case Kind::Section: return "section";
    case Kind::List: return "list of sections";
    case Kind::Real: return "real";
    case Kind::Integer: return "integer";
    case Kind::Boolean: return "boolean";
    case Kind::Text: return "text";
    case Kind::Choice: return "choice";
    case Kind::Vector: return "list of reals";
    case Kind::Table: return "table";
    case Kind::RealOrTable: return "real or table";
    case Kind::RealList: return "list of reals";
    case Kind::ChoiceList: return "list of choices";
    case Kind::RealOrChoice: return "real or choice";
  }
  return "?";
}

std::string describe_range(const Option& o) {
  std::string out;
  if (o.min && o.max) {
    out = fmt::format("{} {} x {} {}", fmt_num(*o.min), o.min_inclusive ? "<=" : "<",
                      o.max_inclusive ? "<=" : "<", fmt_num(*o.max));
  } else if (o.min) {
    out = fmt::format("{} {}", o.min_inclusive ? ">=" : ">", fmt_num(*o.min));
  } else if (o.max) {
    out = fmt::format("{} {}", o.max_inclusive ? "<=" : "<", fmt_num(*o.max));
  }
  if (!o.choices.empty()) {
    std::string c;
    for (const auto& s : o.choices) c += (c.empty() ? "" : ", ") + s;
    out += (out.empty() ? "one of: " : "; or one of: ") + c;
  }
  if (o.kind == Kind::Vector) out += (out.empty() ? "" : "; ") + fmt::format("{} values", o.size);
  if (o.kind == Kind::RealList && o.increasing) out += (out.empty() ? "" : "; ") + std::string("increasing");
  if (!o.columns.empty()) {
    std::string c;
    for (const auto& s : o.columns) c += (c.empty() ? "" : ", ") + s;
    out += (out.empty() ? "" : "; ") + std::string("rows [") + c + "]";
  }
  return out;
}

namespace {
std::string default_text(const Option& o) {
  if (o.required) return "required";
  if (!o.default_value.empty()) return o.default_value;
  if (!o.default_doc.empty()) return o.default_doc;
  if (o.kind == Kind::Section) return o.implicit ? "(defaults)" : "(absent: off)";
  return "(none)";
}
}  // namespace

std::string schema_text() {
  std::ostringstream s;
  s << "Swirl case-file keys (YAML, SI units, angles in degrees). Unknown keys are errors.\n"
       "List items are written name[].key; '--set' addresses them by index (name.0.key).\n\n";
  for (const auto& o : options()) {
    s << o.path << "\n";
    s << "    type: " << kind_name(o.kind);
    if (!o.unit.empty() && o.unit != "-") s << "   unit: " << o.unit;
    if (o.unit == "-") s << "   unit: - (dimensionless)";
    s << "   default: " << default_text(o) << "\n";
    const std::string range = describe_range(o);
    if (!range.empty()) s << "    allowed: " << range << "\n";
    s << "    " << o.meaning << "\n";
  }
  return s.str();
}

std::string schema_markdown() {
  std::ostringstream s;
  s << "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& o : options()) {
    auto esc = [](std::string t) {
      std::string r;
      for (char c : t) r += (c == '|') ? std::string("\\|") : std::string(1, c);
      return r;
    };
    s << "| `" << o.path << "` | " << kind_name(o.kind) << " | " << esc(o.unit) << " | "
      << esc(default_text(o)) << " | " << esc(describe_range(o)) << " | " << esc(o.meaning)
      << " |\n";
  }
  return s.str();
}

}  // namespace swirl::caseio
