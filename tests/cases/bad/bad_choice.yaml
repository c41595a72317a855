case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
wing:
  root: symetry
  semi_span: 4.0
  chord: 1.0
# expect: :5:
# expect: key 'wing.root'
# expect: did you mean 'symmetry'
