case: bad
flow:
  sped: 130.0
time: {dt: 0.001, steps: 10}
wing: {semi_span: 4.0, chord: 1.0}
# expect: :3:
# expect: key 'flow.sped'
# expect: did you mean 'speed'
