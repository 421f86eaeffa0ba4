stabilis: 1
name: tank
parameters:
  a: 2
  b: a/4
  c: {value: 1.5e-2, unit: m, description: pipe}
states:
  - x
  - {name: y, unit: m, bounds: [-1, 2.5]}
inputs:
  - u
dynamics:
  - -a*x + b*u
  - x - c*y^2
outputs: [x, y/2]
operating_point:
  trim:
    states: {x: 0}
    inputs: {u: 0}
    guess: {y: 0.5}
uncertainty:
  input: 0.1
  state: [0, 1]
