case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
wing: {semi_span: 4.0, chord: 1.0}
coupling: {tolerance: 0.0}
# expect: :5:
# expect: key 'coupling.tolerance'
# expect: must be 0 < x < 1
