stabilis: 1
name: residual_order
title: "an exact zero residual the verifier cannot always see (tools/soak/cases/README.md)"
parameters:
  o1: "-(0.03*cos((0)))"
states: [x1, x2, x3]
inputs: [u1]
dynamics:
  x1: "x2"
  x2: "-x1 - x2 + u1 + 0.03*cos(x1) + 0.5*x1*cos(x3) + o1"
  x3: "-x3 + u1 + 0.4"
operating_point:
  states: [0, 0, 0.4]
  inputs: [0]
controller:
  structure: {u1: [x1, x2]}
  gains: {u1: {x1: 1, x2: 1}}
