case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10, duration: 1.0}
wing: {semi_span: 4.0, chord: 1.0}
# expect: :3:
# expect: key 'time'
# expect: exactly one of 'time.duration' and 'time.steps'
