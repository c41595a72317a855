case: bad
flow:
  speed: fast
time: {dt: 0.001, steps: 10}
wing: {semi_span: 4.0, chord: 1.0}
# expect: :3:
# expect: key 'flow.speed'
# expect: must be a number, got 'fast'
