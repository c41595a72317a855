# The seed wing-propeller system, reconstructed (shared/design/VALIDATION.md, "The seed
# wing-propeller system (reconstructed)"). The seed paper gives no structural data; the values
# below rebuild it so that the wind-off modes land on the paper's and the paper's flutter
# mechanism appears (two deviations from VALIDATION.md, said below: the c.g. and the pivot).
#
# Every value, where it comes from:
#   flow          155 m/s (the middle speed of the sweep below), sea-level density 1.225 kg/m^3,
#                 alpha 0 deg.
#   time          dt 1 ms (15 deg of the rotor a step), 1 s simulated (about 7 cycles of the first
#                 bending mode). Step study (docs/history.md, "The seed system's time step", on
#                 VALIDATION.md's reconstruction, before session 24), the 130 m/s
#                 windmilling point on the 24 x 12 lattice, 0.6 s, critical mode in-plane bending
#                 1: fully coupled 13.3546 Hz, damping 2.437 % at 1 ms against 13.3549 Hz,
#                 2.428 % at 0.5 ms (48 s against 135 s on two cores); hybrid 2.445 / 2.441 /
#                 2.448 % at 1 / 0.5 / 0.25 ms. The wing keeps a chord of wake panels before its
#                 particles (8 rows at 1 ms); with one row the damping drifted with the step.
#   wing          rectangular, semi-span 4.56 m, chord 1.0 m (full-span aspect ratio 9.12),
#                 NACA 0012, 0 deg incidence, leading edge at x = 0 (VALIDATION.md).
#     aero_mesh   surface panels, 24 spanwise x 12 chordwise a side, cosine (the seed: 30 x 20,
#                 half-cosine). Not converged chordwise: 24 a side raise the flutter speed by about
#                 2.6 m/s and double the cost (README, "The panels' chordwise resolution").
#   wing.structure
#     elements    20 rigid segments (S1: bending within -0.12 / -0.40 / -0.65 % at 20 elements).
#     elastic_axis 0.30 c (VALIDATION.md).
#     cg          0.40 c. DEVIATION from VALIDATION.md's 0.34 c, for two reasons (README, "The
#                 seed system's reconstruction"): (1) VALIDATION.md fitted its c.g. to strip
#                 theory (97 m/s), but the seed's standalone-wing flutter speeds (93 m/s SDBox with
#                 the doublet lattice, 95 m/s DUST + MBDyn) are 3D values, and in Swirl's 3D model
#                 VALIDATION.md's wing flutters at 114.6 m/s (time domain, lattice); (2) with the
#                 propeller mounted, flutter must stay clear of the fully coupled static divergence:
#                 with the pivot 0.1 m ahead (below) the c.g. at 0.38 c gave flutter at 179.1 m/s
#                 and divergence at 180.4 m/s (fully coupled, lattice). With 0.40 c the wing alone
#                 flutters at 73.3 m/s in strip theory, 81.3 m/s with the finite-span lift slope
#                 and 82.9 m/s at 8.85 Hz in the time domain (lattice; the seed: 95 m/s, 8.93 Hz).
#     mass        22.37 kg/m (102 kg over 4.56 m).
#     inertia     2.08369 kg m about the elastic axis: radius of gyration 0.288 c about the c.g.
#                 (VALIDATION.md: 0.28 c), 22.37 (0.28835^2 + 0.10^2) = 2.0837 kg m; with GJ kept,
#                 the inertia sets torsion 1 at 10.96 Hz.
#     EI_flap     1.52767e6 N m^2, GJ 6.9445e4 N m^2, EI_lag 6.0086e6 N m^2. DEVIATION: VALIDATION.md
#                 gives "approximately" 1.42e6, 6.9e4, 5.9e6; EI_flap, EI_lag and the inertia were
#                 scaled by (f_target / f)^2 (the inertia by its inverse) until this model (wing
#                 alone, swirl modes with the propellers removed) gives the paper's 6.75 / 10.96 /
#                 13.79 Hz: 6.7500 Hz flap bending 1, 10.9600 Hz torsion 1, 13.7901 Hz in-plane
#                 bending 1, then 29.19 Hz torsion 2 and 45.28 Hz flap bending 2.
#                 Note: the paper's fourth mode (30.33 Hz, "~32 Hz second bending" in VALIDATION.md)
#                 is matched here by the second torsion mode; a uniform beam cannot put its second
#                 bending mode near 32 Hz with the first at 6.75 Hz (ratio 6.27 -> 42.3 Hz).
#                 VALIDATION.md's wing: --set wing.structure.cg=0.34 --set
#                 wing.structure.inertia_per_length=1.7896 --set wing.structure.EI_flap=1.4276e6
#                 --set wing.structure.EI_lag=5.991e6 (then 6.7502 / 10.9611 / 13.7896 Hz); with
#                 --set propellers.0.pivot_ahead=0.8 too, the whole of VALIDATION.md's
#                 reconstruction (the example until session 24).
#     damping     "1 % stiffness-proportional": C = beta K with beta = 2 zeta / omega_1 =
#                 0.02 / (2 pi 6.75 Hz) = 4.716e-4 s, so zeta = 1 % at the first bending mode and
#                 beta omega / 2 at every other mode (1.62 % at torsion 1).
#   propellers    one, at 50 % semi-span (y = 2.28 m); pivot 0.1 m ahead of the elastic axis
#                 (x = 0.2 m), rotor plane 0.4 m further ahead (x = -0.2 m, a fifth of the chord
#                 ahead of the leading edge). DEVIATION: VALIDATION.md puts the pivot 0.8 m ahead;
#                 the seed gives only "a distance l in front of the elastic axis". With 0.8 m the
#                 propeller's 33.8 kg sits about 1.1 m ahead of the axis: it mass-balances the wing,
#                 and with its pitch inertia it pulls the first torsion mode down to 3.2 Hz; no
#                 model then finds the seed's bending-torsion flutter, and the system diverges
#                 statically first (README). A scan of the pivot (0 to 0.8 m) and the hub (0.1 to
#                 0.6 m) in p-k finds flutter before divergence only with the pivot within about
#                 0.1 m of the axis. With 0.1 m the seed's mechanism appears: wing bending and
#                 torsion coalesce near 10.6 Hz, the propeller whirling backward. 4 blades, R = 0.9 m,
#                 root at r/R = 0.2 (hub_radius 0.18 m), constant chord 0.12 m, NACA 0012,
#                 2500 rpm, the twist table of VALIDATION.md added to the collective 38.2 deg at
#                 0.75 R. Rotation: counterclockwise seen from the front (the schema default; the
#                 seed does not say; the Campbell diagram's whirl directions follow it).
#     mass        blades 8.8 kg, motor 25 kg on the hub, polar inertia 2.35 kg m^2, pylon inertia
#                 5.0 kg m^2 about the pivot (VALIDATION.md). DEVIATION (model, not data): 33.8 kg
#                 at the rotor plane 0.4 m from the pivot plus the rotor's own 1.175 kg m^2 would
#                 be 6.58 kg m^2 > 5.0, so the model places the motor's centre of gravity
#                 0.311 m from the pivot (on the shaft) to honour pylon_inertia = 5.0.
#     pylon       pitch and yaw stiffness 40 000 N m/rad (the paper's failure case), no hinge damping.
#   coupling      tolerance 1e-6, IQN-ILS keeping the columns of the last 8 steps (the default keeps
#                 2), the structure predicting each step's first iterate (the default). Measured
#                 (session 23 on VALIDATION.md's reconstruction, docs/history.md, "The panel point
#                 in session 23"): iterations a step 2.44
#                 against 2.93 at 130 m/s on the panels, 2.18 against 2.41 at 170 m/s on the
#                 lattice (diverging; the same growth rate, 2.153 /s), 1.32 hybrid at 178 m/s,
#                 2.35 thrusting at 133 m/s; 20 steps stalled a fast-diverging regression case.
#   interaction, trim, wake, excitation, sweep: fully coupled, windmilling (the seed's first
#                 case); the sweep at 150 / 155 / 160 m/s brackets this reconstruction's flutter
#                 (157.8 m/s fully coupled on these panels, README "The seed system's
#                 reconstruction"; the seed's 125 / 130 / 133 m/s bracket its own); the excitation is
#                 a 1000 N blended impulse of 2 ms at the tip, a quarter chord ahead of the elastic
#                 axis (bending and torsion both excited); the matrix pencil skips the first 0.1 s.
case: wing_propeller
flow: {speed: 155.0, density: 1.225, alpha: 0.0}
time: {dt: 0.001, duration: 1.0}
wing:
  semi_span: 4.56
  root: symmetry
  chord: 1.0
  airfoil: NACA0012
  incidence: 0.0
  x_le: 0.0
  aero_mesh: {model: panel, spanwise: 24, chordwise: 12, spacing: cosine}
  structure:
    elements: 20
    elastic_axis: 0.30
    cg: 0.40
    mass_per_length: 22.37
    inertia_per_length: 2.08369
    EI_flap: 1.52767e6
    EI_lag: 6.0086e6
    GJ: 6.9445e4
    damping: {stiffness_proportional: 4.716e-4}
propellers:
  - span_fraction: 0.5
    pivot_ahead: 0.1
    hub_ahead: 0.4
    blades: 4
    radius: 0.9
    hub_radius: 0.18
    rpm: 2500
    rotation: counterclockwise
    chord: 0.12
    twist: [[0.2, 33.52], [0.3, 25.04], [0.4, 17.71], [0.5, 11.50], [0.6, 6.28], [0.75, 0.0], [0.9, -4.87], [1.0, -7.53]]
    collective: 38.2
    airfoil: NACA0012
    mass: {blades: 8.8, motor: 25.0, polar_inertia: 2.35, pylon_inertia: 5.0}
    pylon: {pitch_stiffness: 40000, yaw_stiffness: 40000, pitch_damping: 0, yaw_damping: 0}
    aero_mesh: {radial: 16}
interaction: fully_coupled
trim: {condition: windmilling}
wake: {particles: true, panel_rows: 1, box_length: 10.0}
coupling: {tolerance: 1.0e-6, max_iterations: 20, acceleration: iqn-ils, reuse: 8}
excitation: {type: blended_impulse, station: tip, force: 1000.0, duration: 0.002, chord_offset: -0.25}
sweep: {speeds: [150, 155, 160], monitor: [tip_heave, tip_pitch], t_start: 0.1}
output: {dir: out/wing_propeller, vtk_every: 0}
