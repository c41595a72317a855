case: bad
flow: {speed: 30.0}
time: {dt: 0.001, steps: 10}
propellers: [1, 2]
# expect: :4:
# expect: key 'propellers.0'
# expect: must be a section
