case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
wing:
  semi_span: 4.0
  chord: 1.0
  structure:
# expect: :7:
# expect: key 'wing.structure'
# expect: has no value
