case: bad
flow: {speed: 10.0}
time: {dt: 0.01, steps: 10}
wing: {semi_span: 4.0, chord: 1.0}
wake: {summation: fmm, fmm_order: 1}
# expect: :5:
# expect: key 'wake.fmm_order'
# expect: 2 <= x <= 16
