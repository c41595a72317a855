# The Goland wing (Goland 1945; Goland & Luke 1948), the classical flutter benchmark.
#
#   semi-span 6.096 m (20 ft), chord 1.8288 m (6 ft), rectangular, flat section for the strip
#   theory; elastic axis 33 % chord, centre of gravity 43 % chord; 35.71 kg/m; 8.64 kg m torsional
#   inertia per span about the elastic axis; EI 9.77e6 N m^2 (flap), GJ 0.99e6 N m^2; the in-plane
#   stiffness EI_lag = 100 EI keeps the lag modes out of the way (the benchmark has none); no
#   structural damping.
#   Air: rho = 1.02 kg/m^3, the density of the 3D time-marching comparison (VALIDATION.md F2, about
#   166 m/s with unsteady vortex lattices; strip theory gives about 147 m/s at this density).
#   The frequency-domain reference F1 is at sea level:
#       swirl pk examples/goland.yaml --speeds 100:200:5 --set flow.density=1.225
#   gives the strip-theory flutter speed 137.2-138.1 m/s at 70.0-70.7 rad/s (Goland & Luke;
#   Patil et al.) and divergence near 253 m/s (--speeds 100:300:5).
#   Time marching (swirl run / sweep; VALIDATION.md F2): 1.5 ms steps, 0.6 s; an impulse at the
#   tip a quarter chord ahead of the elastic axis excites bending and torsion. swirl sweep gives
#   flutter at 171.70 m/s, 70.12 rad/s (171.28 / 171.21 / 171.27 m/s at 1 / 0.75 / 0.5 ms steps;
#   README, validation status).
case: goland
flow: {speed: 150.0, density: 1.02, alpha: 0.0}
time: {dt: 0.0015, duration: 0.6}
wing:
  semi_span: 6.096
  root: symmetry
  chord: 1.8288
  airfoil: flat
  aero_mesh: {model: vortex_lattice, spanwise: 16, chordwise: 8, spacing: cosine}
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
excitation: {type: blended_impulse, station: tip, force: 1000, duration: 0.002, chord_offset: -0.25}
sweep: {speeds: [150, 160, 170, 180], monitor: [tip_heave, tip_pitch], t_start: 0.05}
