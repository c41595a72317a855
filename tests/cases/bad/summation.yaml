case: bad
flow: {speed: 10.0}
time: {dt: 0.01, steps: 10}
wing: {semi_span: 4.0, chord: 1.0}
wake: {summation: treecode}
# expect: :5:
# expect: key 'wake.summation'
# expect: fmm, direct
