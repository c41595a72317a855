# Rectangular wing of aspect ratio 8 by surface panels with a vortex-particle wake.
#
# The performance case of issue 3: a rectangular NACA 0012 wing, semi-span 4 m modelled as a half
# wing with root: symmetry (the aerodynamics see the mirror image, so this is the full AR 8 wing;
# integrated loads in history.csv are the half wing's, coefficients are the full wing's), chord
# 1 m, U = 10 m/s, alpha = 5 deg, rho = 1.225 kg/m^3, dt = 0.01 s, 301 steps (3.01 s), impulsive
# start, particles deleted beyond 38 m downstream of the trailing edge.
#
# Thick surface panels (model: panel): 15 panels per side of the section (cosine), 16 strips over
# the half span (32 over the full span), a tip cap: 495 panels. The panel wake keeps one chord of
# doublet rows (10 rows at U dt = 0.1 m; wake.panel_rows: 4 is the smaller request) before the
# rows turn into particles. --set wing.aero_mesh.model=vortex_lattice runs the same wing as rings
# on the mean line (flat for NACA 0012, so without thickness).
# Run:  swirl run examples/wing_ar8.yaml --threads 2
case: wing_ar8
flow: {speed: 10.0, density: 1.225, alpha: 5.0}
time: {dt: 0.01, steps: 301}
wing:
  semi_span: 4.0
  root: symmetry
  chord: 1.0
  airfoil: NACA0012
  aero_mesh: {model: panel, spanwise: 16, chordwise: 15, spacing: cosine, chordwise_spacing: cosine}
wake: {particles: true, panel_rows: 4, box_length: 38.0}
output: {dir: out/wing_ar8}
