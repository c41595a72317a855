case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
wing:
  semi_span: 4.0
  chord: 1.0
  structure:
    elements: 20
    mass_per_length: 20
    elastic_axis: 0.3
    cg: 1.3
    inertia_per_length: 2
    EI_flap: 1e6
    EI_lag: 1e7
    GJ: 1e5
# expect: :11:
# expect: key 'wing.structure.cg'
# expect: must be 0 <= x <= 1
