case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
propellers:
  - hub: [0.0, 0.0, 0.0]
    blades: 2
    radius: 0.9
    hub_radius: 1.2
    rpm: 2500
    chord: 0.12
    collective: 30
# expect: :8:
# expect: key 'propellers.0.hub_radius'
# expect: must be less than radius
