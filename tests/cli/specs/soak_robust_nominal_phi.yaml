stabilis: 1
name: robust_nominal_phi
title: "robust soak (seed 1 round 58, reduced to a scalar): no_region over a parameter box with the nominal phi stored, which verify once refuted over the box (tests/cli/soak_cases_test.cpp)"
notes: >
  A_C(b) = 1 - 2b with K = 2 from the eigenvalue -1 at b = 1; at the box's vertex b = 0.5 the loop
  is not stable, so no phi > 0 holds for every b. The design says no_region, certified false, and
  keeps the nominal phi; the verifier read the stored phi over the box and refuted it. A document
  that claims no region claims nothing over the box: the verifier now checks its linear numbers at
  the nominal parameters only, and answers NOT CERTIFIED.
parameters:
  b: {value: 1, range: [0.5, 1.5]}
states: [x1]
inputs: [u1]
dynamics:
  x1: "x1 + b*u1 - 0.1*x1^2"
operating_point:
  states: [0]
  inputs: [0]
controller:
  structure: full
  eigenvalues: [-1]
