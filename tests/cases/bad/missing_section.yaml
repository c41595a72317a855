case: bad
time: {dt: 0.001, steps: 10}
wing: {semi_span: 4.0, chord: 1.0}
# expect: :1:
# expect: key 'flow'
# expect: missing
