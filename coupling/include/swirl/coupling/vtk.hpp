#pragma once
// Snapshots of the lattice model for ParaView and VisIt: legacy VTK files (ASCII POLYDATA), written
// atomically every output.vtk_every steps into output.dir/vtk/, one set per step:
//   surface_SSSSSS.vtk    the modelled half's surface grid as quads, frame G, m; cell data
//                         gamma_m2_per_s (ring circulation; with surface panels the doublet
//                         strength), delta_p_Pa (normal load per area, positive along the panel
//                         normal), force_N (panel force vector) and, with surface panels, cp.
//                         Surface panels: the thick grid around the sections; the tip (and root)
//                         caps are not written.
//   wake_SSSSSS.vtk       the trailing-edge wake panel rows as quads; cell data gamma_m2_per_s
//   particles_SSSSSS.vtk  the vortex particles as vertices; point data alpha_m3_per_s (vector
//                         strength) and sigma_m (core radius)
// The mirror image of a root: symmetry wing is not written.
// An isolated propeller flown by lifting lines (interaction: fully_coupled, no wing) writes
//   blades_SSSSSS.vtk     every blade's strips as quads from the leading to the trailing edge of
//                         the chord line through the lifting line, frame G, m; cell data
//                         gamma_m2_per_s (strip circulation), dT_dr_N_per_m (thrust per length,
//                         along the thrust axis -x_H) and alpha_deg (the strip's angle of attack)
//   wake_SSSSSS.vtk       every blade's trailing-edge wake panel rows as quads; gamma_m2_per_s
//   particles_SSSSSS.vtk  as above
// A wing run with propellers flown by lifting lines (fully_coupled) writes beside the wing's files
// propellerP_blades_SSSSSS.vtk and propellerP_wake_SSSSSS.vtk for propeller P (from 0), and
// propellerP_particles_SSSSSS.vtk while that propeller keeps particles of its own
// (interaction_paths other than both; with both they join the wing's particles file).
// A propeller flown by blade elements (interaction: hybrid, or an isolated or pylon-mounted propeller
// without lifting lines) writes blades_SSSSSS.vtk alone, or propellerP_blades_SSSSSS.vtk beside a
// wing: every blade's elements as quads from the leading to the trailing edge of the chord line,
// pitched at collective + twist, the quarter chord on the blade's radial line through the hub
// centre (the lifting lines' geometry), frame G, m; cell data dT_dr_N_per_m (thrust per length,
// along -x_H), dF_dr_N_per_m (in-plane force per length, against the rotation) and alpha_deg. The
// elements have no wake to draw: their inflow is the Pitt-Peters state's.
// A coupled run (a wing with wing.structure) also writes
//   structure_SSSSSS.vtk  the beam's nodes on the elastic axis as one polyline, then each pylon as
//                         a line from its pivot to its hub centre, frame G, m; point data
//                         displacement_m (from the structure at rest)
#include "swirl/aero/rotor.hpp"
#include "swirl/aero/rotor_wake.hpp"
#include "swirl/aero/uvlm.hpp"

#include <filesystem>

namespace swirl::output {

void write_vtk(const std::filesystem::path& dir, const aero::UvlmState& s, int nc, int ns);
/// The structure as drawn: beam nodes root to tip and one (pivot, hub) pair per pylon, now and at rest.
struct StructureSnapshot {
  std::vector<aero::Vec3> beam, beam_rest, pivot, hub, pivot_rest, hub_rest;
  /// One pylon, now and at rest: the pivot hub_ahead behind the hub centre along the hub's axis x_H
  /// (the columns of R_GH, R_GH_rest are the hub axes in G).
  void add_pylon(const aero::Vec3& hub_G, const Eigen::Matrix3d& R_GH, const aero::Vec3& hub_rest_G,
                 const Eigen::Matrix3d& R_GH_rest, double hub_ahead) {
    hub.push_back(hub_G);
    pivot.push_back(hub_G + hub_ahead * R_GH.col(0));
    hub_rest.push_back(hub_rest_G);
    pivot_rest.push_back(hub_rest_G + hub_ahead * R_GH_rest.col(0));
  }
};
void write_vtk(const std::filesystem::path& dir, const StructureSnapshot& s, long step, double t);

/// prefix: "" for an isolated propeller (particles always written), "propellerP_" beside a wing;
/// step_number: the file's step (the state's own when negative).
void write_vtk(const std::filesystem::path& dir, const aero::LiftingLineRotor& m, const aero::RotorWakeState& s,
               const std::string& prefix = "", long step_number = -1);

/// Where a blade-element propeller is drawn: hub centre and hub axes in G, collective at 0.75 R (rad).
struct BladeElementPose {
  aero::Vec3 hub_G = aero::Vec3::Zero();
  Eigen::Matrix3d R_GH = Eigen::Matrix3d::Identity();
  double collective = 0;
};
/// The blade elements' outline: per blade the leading edge row, then the trailing edge row, at the
/// element edges (radial_elements + 1 points a row), as the lifting lines' Outline orders them.
std::vector<aero::Vec3> blade_element_outline(const aero::Rotor& rotor, const aero::RotorState& s,
                                              const aero::RotorLoads& loads, const BladeElementPose& pose);
/// prefix as for the lifting lines; loads: calc_rotor_loads or step_rotor's for the state s.
void write_vtk(const std::filesystem::path& dir, const aero::Rotor& rotor, const aero::RotorState& s,
               const aero::RotorLoads& loads, const BladeElementPose& pose, const std::string& prefix, long step,
               double t);

}  // namespace swirl::output
