stabilis: 1
name: tank2
states: [x]
inputs: [u]
dynamics: {x: "sin(x) + u"}
outputs: {level: x}
operating_point:
  states: {x: 0}
  inputs: [0]
