case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
wing: {semi_span: 4.0, chord: 1.0}
wake:
  max_stretch: 1.0
# expect: :6:
# expect: key 'wake.max_stretch'
# expect: must be > 1
