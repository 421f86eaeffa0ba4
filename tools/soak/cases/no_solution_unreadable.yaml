stabilis: 1
name: no_solution_unreadable
title: "psi beyond psi_max: design writes R = [], verify cannot read it (tools/soak/cases/README.md)"
states: [x1]
inputs: [u1]
dynamics:
  x1: "-x1 + u1 + 0.1*x1^2"
operating_point:
  states: [0]
  inputs: [0]
controller:
  structure: full
  eigenvalues: [-1]
certificate:
  psi: 3
