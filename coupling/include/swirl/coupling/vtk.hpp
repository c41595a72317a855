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
#include "swirl/aero/uvlm.hpp"

#include <filesystem>

namespace swirl::output {

void write_vtk(const std::filesystem::path& dir, const aero::UvlmState& s, int nc, int ns);

}  // namespace swirl::output
