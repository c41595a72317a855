# A valid case using most sections (the ARCHITECTURE.md example); the bad cases are variations.
case: goland_like
flow:    {speed: 130.0, density: 1.225, alpha: 0.0}
time:    {dt: 0.0005, duration: 1.0}
wing:
  semi_span: 6.096
  root: symmetry
  chord: 1.8288
  airfoil: NACA0012
  aero_mesh: {model: panel, spanwise: 24, chordwise: 12, spacing: cosine}
  structure:
    elements: 20
    elastic_axis: 0.33
    cg: 0.43
    mass_per_length: 35.71
    inertia_per_length: 8.64
    EI_flap: 9.77e6
    EI_lag: 9.77e8
    GJ: 0.99e6
    damping: {stiffness_proportional: 0.0}
propellers:
  - span_fraction: 0.5
    pivot_ahead: 0.8
    hub_ahead: 0.4
    blades: 4
    radius: 0.9
    hub_radius: 0.12
    rpm: 2500
    rotation: counterclockwise
    chord: 0.15
    twist: [[0.2, 20.0], [1.0, 0.0]]
    collective: 38.2
    airfoil: NACA0012
    mass: {blades: 8.8, motor: 25.0}
    pylon: {pitch_stiffness: 40000, yaw_stiffness: 40000, pitch_damping: 0, yaw_damping: 0}
    aero_mesh: {radial: 16}
interaction: fully_coupled
trim: {condition: windmilling}
wake: {particles: true, panel_rows: 1, box_length: 10.0}
coupling: {tolerance: 1.0e-6, max_iterations: 20, acceleration: iqn-ils}
excitation: {type: blended_impulse, station: tip, force: 12000, duration: 0.002, chord_offset: -0.25}
sweep: {speeds: [125, 130, 133], monitor: [tip_heave, tip_pitch], t_start: 0.1}
output: {dir: out/goland, vtk_every: 0}
