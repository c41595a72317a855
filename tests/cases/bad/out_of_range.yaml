case: bad
flow:
  speed: 30.0
  density: -1.0
time: {dt: 0.001, steps: 10}
wing: {semi_span: 4.0, chord: 1.0}
# expect: :4:
# expect: key 'flow.density'
# expect: must be > 0
