states: [x]
inputs: [u]
dynamics: {x: u}
operating_point: {states: [0], inputs: [0]}
stabilis: 1
name: t
parameters:
  p: exp(-1e4000)
