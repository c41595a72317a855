case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
wing: {semi_span: 4.0, chord: 1.0}
sweep:
  speeds: [130, 125, 133]
# expect: :6:
# expect: key 'sweep.speeds'
# expect: strictly increasing
