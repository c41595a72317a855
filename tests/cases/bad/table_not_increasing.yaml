case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
propellers:
  - hub: [0.0, 0.0, 0.0]
    blades: 2
    radius: 0.9
    hub_radius: 0.18
    rpm: 2500
    chord: 0.12
    collective: 30
    twist:
      - [0.5, 10.0]
      - [0.3, 5.0]
# expect: :14:
# expect: key 'propellers.0.twist[1]'
# expect: strictly increasing
