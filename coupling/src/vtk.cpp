#include "swirl/coupling/vtk.hpp"
#include "swirl/coupling/output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>
#include <string>
#include <tuple>

namespace swirl::output {

namespace {

using aero::Vec3;

std::string header(const std::string& title) {
  return "# vtk DataFile Version 3.0\n" + title + "\nASCII\nDATASET POLYDATA\n";
}

void points(std::ostringstream& o, const std::vector<Vec3>& p) {
  o << "POINTS " << p.size() << " double\n";
  for (const Vec3& v : p) o << fmt::format("{:.10g} {:.10g} {:.10g}\n", v.x(), v.y(), v.z());
}

// rows x cols quads on a (rows + 1) x (cols + 1) grid of points, row-major
void quads(std::ostringstream& o, int rows, int cols) {
  const int n = rows * cols;
  o << "POLYGONS " << n << " " << 5 * n << "\n";
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) {
      const int a = i * (cols + 1) + j;
      o << "4 " << a << " " << a + 1 << " " << a + cols + 2 << " " << a + cols + 1 << "\n";
    }
}

// nb blades of ns quads, blade k on its own 2 x (ns + 1) points (leading edge row, then trailing)
void blade_strips(std::ostringstream& o, int nb, int ns) {
  const int n = nb * ns;
  o << "POLYGONS " << n << " " << 5 * n << "\n";
  for (int k = 0; k < nb; ++k)
    for (int j = 0; j < ns; ++j) {
      const int a = k * 2 * (ns + 1) + j;
      o << "4 " << a << " " << a + 1 << " " << a + ns + 2 << " " << a + ns + 1 << "\n";
    }
}

void write_particles(const std::filesystem::path& file, const aero::ParticleSet& P, long step, double t) {
  const std::size_t n = P.size();
  std::ostringstream o;
  o << header(fmt::format("swirl vortex particles, step {}, t = {:.10g} s", step, t));
  o << "POINTS " << n << " double\n";
  for (std::size_t i = 0; i < n; ++i) o << fmt::format("{:.10g} {:.10g} {:.10g}\n", P.x[i], P.y[i], P.z[i]);
  o << "VERTICES " << n << " " << 2 * n << "\n";
  for (std::size_t i = 0; i < n; ++i) o << "1 " << i << "\n";
  o << "POINT_DATA " << n << "\nVECTORS alpha_m3_per_s double\n";
  for (std::size_t i = 0; i < n; ++i) o << fmt::format("{:.10g} {:.10g} {:.10g}\n", P.ax[i], P.ay[i], P.az[i]);
  o << "SCALARS sigma_m double 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) o << fmt::format("{:.10g}\n", P.sigma[i]);
  write_file_atomic(file, o.str());
}

}  // namespace

void write_vtk(const std::filesystem::path& dir, const aero::UvlmState& s, int nc, int ns) {
  const auto out = dir / "vtk";
  const std::string step = fmt::format("{:06d}", s.step);
  {
    std::ostringstream o;
    o << header(fmt::format("swirl surface, step {}, t = {:.10g} s", s.step, s.t));
    points(o, s.nodes);
    quads(o, nc, ns);
    const int n = nc * ns;
    o << "CELL_DATA " << n << "\nSCALARS gamma_m2_per_s double 1\nLOOKUP_TABLE default\n";
    for (int p = 0; p < n; ++p) o << fmt::format("{:.10g}\n", s.gamma(p));
    std::ostringstream dp, f;
    for (int i = 0; i < nc; ++i)
      for (int j = 0; j < ns; ++j) {
        auto node = [&](int a, int b) { return s.nodes[static_cast<std::size_t>(a * (ns + 1) + b)]; };
        const Vec3 c = (node(i + 1, j + 1) - node(i, j)).cross(node(i, j + 1) - node(i + 1, j));
        const double area = 0.5 * c.norm();
        const Vec3& F = s.loads.panel_force[static_cast<std::size_t>(i * ns + j)];
        dp << fmt::format("{:.10g}\n", area > 0 ? F.dot(c.normalized()) / area : 0.0);
        f << fmt::format("{:.10g} {:.10g} {:.10g}\n", F.x(), F.y(), F.z());
      }
    o << "SCALARS delta_p_Pa double 1\nLOOKUP_TABLE default\n" << dp.str();
    if (s.loads.panel_cp.size() >= static_cast<std::size_t>(n)) {  // surface panels: the pressure coefficient
      o << "SCALARS cp double 1\nLOOKUP_TABLE default\n";
      for (int p = 0; p < n; ++p) o << fmt::format("{:.10g}\n", s.loads.panel_cp[static_cast<std::size_t>(p)]);
    }
    o << "VECTORS force_N double\n" << f.str();
    write_file_atomic(out / ("surface_" + step + ".vtk"), o.str());
  }
  {
    std::ostringstream o;
    o << header(fmt::format("swirl wake panels, step {}, t = {:.10g} s", s.step, s.t));
    points(o, s.wake_nodes);
    quads(o, s.wake_rows, ns);
    const int n = s.wake_rows * ns;
    o << "CELL_DATA " << n << "\nSCALARS gamma_m2_per_s double 1\nLOOKUP_TABLE default\n";
    for (int p = 0; p < n; ++p) o << fmt::format("{:.10g}\n", s.wake_gamma[static_cast<std::size_t>(p)]);
    write_file_atomic(out / ("wake_" + step + ".vtk"), o.str());
  }
  write_particles(out / ("particles_" + step + ".vtk"), s.particles, s.step, s.t);
}

void write_vtk(const std::filesystem::path& dir, const aero::LiftingLineRotor& m, const aero::RotorWakeState& s,
               const std::string& prefix, long step_number) {
  const auto out = dir / "vtk";
  const std::string number = fmt::format("{:06d}", step_number >= 0 ? step_number : s.step);
  const int nb = m.rotor().blades(), ns = m.rotor().spec().radial_elements;
  {
    // blade k: a 1 x ns strip of quads on its own 2 x (ns + 1) points, leading edge row first
    const aero::LiftingLineRotor::Outline ol = m.outline(s);
    std::vector<Vec3> p;
    for (int k = 0; k < nb; ++k)
      for (const auto* row : {&ol.leading_edge, &ol.trailing_edge})
        for (int i = 0; i <= ns; ++i) p.push_back((*row)[static_cast<std::size_t>(k * (ns + 1) + i)]);
    std::ostringstream o;
    o << header(fmt::format("swirl propeller blades, step {}, t = {:.10g} s", s.step, s.t));
    points(o, p);
    const int n = nb * ns;
    blade_strips(o, nb, ns);
    o << "CELL_DATA " << n << "\nSCALARS gamma_m2_per_s double 1\nLOOKUP_TABLE default\n";
    for (int q = 0; q < n; ++q) o << fmt::format("{:.10g}\n", s.gamma[static_cast<std::size_t>(q)]);
    const bool loads = static_cast<int>(s.loads.blades.size()) == nb;
    o << "SCALARS dT_dr_N_per_m double 1\nLOOKUP_TABLE default\n";
    for (int k = 0; k < nb; ++k)
      for (int j = 0; j < ns; ++j)
        o << fmt::format("{:.10g}\n", loads ? s.loads.blades[static_cast<std::size_t>(k)].dT_dr[static_cast<std::size_t>(j)] : 0.0);
    o << "SCALARS alpha_deg double 1\nLOOKUP_TABLE default\n";
    for (int k = 0; k < nb; ++k)
      for (int j = 0; j < ns; ++j)
        o << fmt::format("{:.10g}\n", loads ? s.loads.blades[static_cast<std::size_t>(k)].alpha[static_cast<std::size_t>(j)] *
                                                   180.0 / 3.14159265358979323846
                                             : 0.0);
    write_file_atomic(out / (prefix + "blades_" + number + ".vtk"), o.str());
  }
  {
    std::vector<Vec3> p;
    std::vector<double> g;
    std::ostringstream cells;
    int n = 0;
    for (const aero::BladeWake& w : s.wakes) {
      if (w.rows < 1) continue;
      const int base = static_cast<int>(p.size());
      p.insert(p.end(), w.nodes.begin(), w.nodes.end());
      g.insert(g.end(), w.gamma.begin(), w.gamma.end());
      for (int i = 0; i < w.rows; ++i)
        for (int j = 0; j < ns; ++j) {
          const int a = base + i * (ns + 1) + j;
          cells << "4 " << a << " " << a + 1 << " " << a + ns + 2 << " " << a + ns + 1 << "\n";
          ++n;
        }
    }
    std::ostringstream o;
    o << header(fmt::format("swirl propeller wake panels, step {}, t = {:.10g} s", s.step, s.t));
    points(o, p);
    o << "POLYGONS " << n << " " << 5 * n << "\n" << cells.str();
    o << "CELL_DATA " << n << "\nSCALARS gamma_m2_per_s double 1\nLOOKUP_TABLE default\n";
    for (double x : g) o << fmt::format("{:.10g}\n", x);
    write_file_atomic(out / (prefix + "wake_" + number + ".vtk"), o.str());
  }
  if (prefix.empty() || s.particles.size() > 0)
    write_particles(out / (prefix + "particles_" + number + ".vtk"), s.particles, s.step, s.t);
}

std::vector<Vec3> blade_element_outline(const aero::Rotor& rotor, const aero::RotorState& s,
                                        const aero::RotorLoads& loads, const BladeElementPose& pose) {
  const int nb = rotor.blades();
  const std::size_t nn = rotor.node_r().size();
  const bool own = static_cast<int>(loads.blades.size()) == nb;  // actual azimuth sampling
  const double pi = 3.14159265358979323846;
  std::vector<Vec3> p;
  p.reserve(static_cast<std::size_t>(2 * nb) * nn);
  for (int k = 0; k < nb; ++k) {
    const double az = own ? loads.blades[static_cast<std::size_t>(k)].azimuth
                          : s.azimuth + rotor.sense() * 2.0 * pi * k / nb;
    const Vec3 er(0.0, std::cos(az), std::sin(az));
    const Vec3 motion = rotor.sense() * Vec3(0.0, -std::sin(az), std::cos(az));  // the blade's way
    for (const double at : {-0.25, 0.75})  // the leading edge row, then the trailing edge row
      for (std::size_t j = 0; j < nn; ++j) {
        const double beta = pose.collective + rotor.node_twist_rel()[j];
        const Vec3 chord = -std::cos(beta) * motion + std::sin(beta) * Vec3::UnitX();  // LE -> TE
        const Vec3 q = rotor.node_r()[j] * er + at * rotor.node_chord()[j] * chord;
        p.push_back(pose.hub_G + pose.R_GH * q);
      }
  }
  return p;
}

void write_vtk(const std::filesystem::path& dir, const aero::Rotor& rotor, const aero::RotorState& s,
               const aero::RotorLoads& loads, const BladeElementPose& pose, const std::string& prefix, long step,
               double t) {
  const int nb = rotor.blades(), ns = static_cast<int>(rotor.r().size());
  const std::vector<Vec3> p = blade_element_outline(rotor, s, loads, pose);
  std::ostringstream o;
  o << header(fmt::format("swirl propeller blade elements, step {}, t = {:.10g} s", step, t));
  points(o, p);
  const int n = nb * ns;
  blade_strips(o, nb, ns);
  // per blade and element; a revolution-averaged sampling has one mean blade, drawn on every blade
  const auto value = [&](int k, int j, const std::vector<double> aero::BladeLoads::*field, double scale) {
    if (loads.blades.empty()) return 0.0;
    const auto& b = loads.blades[static_cast<std::size_t>(k) % loads.blades.size()];
    return (b.*field)[static_cast<std::size_t>(j)] * scale;
  };
  o << "CELL_DATA " << n << "\n";
  const double deg = 180.0 / 3.14159265358979323846;
  for (const auto& [name, field, scale] :
       {std::tuple{"dT_dr_N_per_m", &aero::BladeLoads::dT_dr, 1.0}, std::tuple{"dF_dr_N_per_m", &aero::BladeLoads::dF_dr, 1.0},
        std::tuple{"alpha_deg", &aero::BladeLoads::alpha, deg}}) {
    o << "SCALARS " << name << " double 1\nLOOKUP_TABLE default\n";
    for (int k = 0; k < nb; ++k)
      for (int j = 0; j < ns; ++j) o << fmt::format("{:.10g}\n", value(k, j, field, scale));
  }
  write_file_atomic(dir / "vtk" / fmt::format("{}blades_{:06d}.vtk", prefix, step), o.str());
}

void write_vtk(const std::filesystem::path& dir, const StructureSnapshot& s, long step, double t) {
  const std::size_t nb = s.beam.size(), np = s.hub.size();
  std::vector<Vec3> p = s.beam, d;
  for (std::size_t k = 0; k < nb; ++k) d.push_back(s.beam[k] - s.beam_rest[k]);
  for (std::size_t i = 0; i < np; ++i) {
    p.push_back(s.pivot[i]);
    p.push_back(s.hub[i]);
    d.push_back(s.pivot[i] - s.pivot_rest[i]);
    d.push_back(s.hub[i] - s.hub_rest[i]);
  }
  std::ostringstream o;
  o << header(fmt::format("swirl structure (beam and pylons), step {}, t = {:.10g} s", step, t));
  points(o, p);
  const std::size_t lines = (nb > 1 ? 1 : 0) + np;
  o << "LINES " << lines << " " << (nb > 1 ? nb + 1 : 0) + 3 * np << "\n";
  if (nb > 1) {
    o << nb;
    for (std::size_t k = 0; k < nb; ++k) o << " " << k;
    o << "\n";
  }
  for (std::size_t i = 0; i < np; ++i) o << "2 " << nb + 2 * i << " " << nb + 2 * i + 1 << "\n";
  o << "POINT_DATA " << p.size() << "\nVECTORS displacement_m double\n";
  for (const Vec3& v : d) o << fmt::format("{:.10g} {:.10g} {:.10g}\n", v.x(), v.y(), v.z());
  write_file_atomic(dir / "vtk" / fmt::format("structure_{:06d}.vtk", step), o.str());
}

}  // namespace swirl::output
