# The seed propeller alone on a pylon (VALIDATION.md S4 and the seed's standalone whirl study):
# the whirl stability of a windmilling propeller on pitch and yaw springs.
#
#   propeller   4 blades, R = 0.9 m, root at 0.2 R, constant chord 0.12 m, NACA 0012, 2500 rpm,
#               counterclockwise seen from the front, the seed's twist table (r/R, deg) added to
#               the collective at 0.75 R; windmilling (zero torque) at the case speed.
#   pylon       rotor plane 0.4 m ahead of the pivot; pitch and yaw stiffness 188 000 N m/rad,
#               the stiffness the seed found neutrally stable at 133 m/s; no hinge damping.
#   inertia     pylon (pitch = yaw) inertia about the pivot 4.99 kg m^2, rotor polar inertia
#               2.35 kg m^2 (the seed's Table 5 system: 22.6 Hz backward and 42.2 Hz forward whirl
#               at 2500 rpm wind-off).
#   flow        133 m/s, sea level.
#
#   swirl modes examples/propeller_whirl.yaml               # wind-off whirl modes
#   swirl pk examples/propeller_whirl.yaml --speeds 5:133:4 # whirl damping versus speed
#   swirl pk examples/propeller_whirl.yaml --whirl-map      # required stiffness vs yaw/pitch ratio
case: propeller_whirl
flow: {speed: 133.0, density: 1.225}
time: {dt: 0.0005, duration: 0.6}
propellers:
  - hub: [-0.9, 0.0, 0.0]
    hub_ahead: 0.4
    blades: 4
    radius: 0.9
    hub_radius: 0.18
    rpm: 2500
    rotation: counterclockwise
    chord: 0.12
    twist: [[0.2, 33.52], [0.3, 25.04], [0.4, 17.71], [0.5, 11.50], [0.6, 6.28], [0.75, 0.0], [0.9, -4.87], [1.0, -7.53]]
    airfoil: NACA0012
    mass: {blades: 8.8, motor: 25.0, polar_inertia: 2.35, pylon_inertia: 4.99}
    pylon: {pitch_stiffness: 188000, yaw_stiffness: 188000}
interaction: hybrid
trim: {condition: windmilling}
