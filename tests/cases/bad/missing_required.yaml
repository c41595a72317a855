case: bad
flow: {speed: 30.0}
time:
  steps: 10
wing: {semi_span: 4.0, chord: 1.0}
# expect: :3:
# expect: key 'time.dt'
# expect: missing
