# Test data (tests/pipeline/design_stage_test.cpp, DecreaseOnAChain): tools/bench/region_dimension.sh's
# chain of N = 3 carts on hardening springs (n = 6), whose Jacobian depends on the three positions
# only; the direct decrease proof subdivides those, and the verifier needs its centred form there
# to prove the designer's level (1.81; its ball and vertex forms alone stop at 1.27).
stabilis: 1
name: chain_3
title: 3 carts on hardening springs
parameters:
  m1: {value: 1.00, unit: kg}
  k1: {value: 4.00, unit: N/m}
  c1: {value: 0.3, unit: N s/m}
  kn1: {value: 0.5, unit: N/m3}
  m2: {value: 0.90, unit: kg}
  k2: {value: 3.50, unit: N/m}
  c2: {value: 0.3, unit: N s/m}
  kn2: {value: 0.5, unit: N/m3}
  m3: {value: 0.80, unit: kg}
  k3: {value: 3.00, unit: N/m}
  c3: {value: 0.3, unit: N s/m}
  kn3: {value: 0.5, unit: N/m3}
states:
  - {name: q1, unit: m}
  - {name: q2, unit: m}
  - {name: q3, unit: m}
  - {name: v1, unit: m/s}
  - {name: v2, unit: m/s}
  - {name: v3, unit: m/s}
inputs:
  - {name: F1, unit: N}
  - {name: F2, unit: N}
  - {name: F3, unit: N}
dynamics:
  q1: v1
  q2: v2
  q3: v3
  v1: (F1 - (k1*q1 + kn1*q1^3) - c1*v1 + (k2*(q2 - q1) + kn2*(q2 - q1)^3)) / m1
  v2: (F2 - (k2*(q2 - q1) + kn2*(q2 - q1)^3) - c2*v2 + (k3*(q3 - q2) + kn3*(q3 - q2)^3)) / m2
  v3: (F3 - (k3*(q3 - q2) + kn3*(q3 - q2)^3) - c3*v3) / m3
operating_point:
  trim:
    states: [0, 0, 0, 0, 0, 0]
controller:
  structure: full
  eigenvalues: [-1, -1.5, -2, -2.5, -3, -3.5]
certificate:
  psi: 0.5
