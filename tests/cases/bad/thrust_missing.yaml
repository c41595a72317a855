case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
trim: {condition: thrusting}
propellers:
  - hub: [0.0, 0.0, 0.0]
    blades: 2
    radius: 0.9
    hub_radius: 0.18
    rpm: 2500
    chord: 0.12
# expect: :4:
# expect: key 'trim'
# expect: trim.thrust
