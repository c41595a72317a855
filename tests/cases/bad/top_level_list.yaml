- flow: {speed: 30.0}
- time: {dt: 0.001}
# expect: :1:
# expect: must be a map of keys
