# tools/bench/specs/mass_chain.yaml with 2 % on m1, m2, m3 and k1: the designer's bound of phi over
# the box is the minimum itself, at the vertex (m1, m2, m3, k1) = (1.02, 0.816, 0.612, 3.92), where
# S'(p) - phi R is singular; the verifier's centred form proves the claim 1e-6 below it, where its
# first-order forms could not (tests/cli/robust_claim_test.cpp).
stabilis: 1
name: mass_chain_vertex_minimum
title: Three carts on hardening springs, full state feedback
parameters:
  m1: {value: 1.0, unit: kg, tolerance: 2%}
  m2: {value: 0.8, unit: kg, tolerance: 2%}
  m3: {value: 0.6, unit: kg, tolerance: 2%}
  k1: {value: 4.0, unit: N/m, tolerance: 2%}
  k2: {value: 3.0, unit: N/m}
  k3: {value: 2.0, unit: N/m}
  c1: {value: 0.3, unit: N s/m}
  c2: {value: 0.2, unit: N s/m}
  c3: {value: 0.1, unit: N s/m}
  kn1: {value: 0.5, unit: N/m3}
  kn2: {value: 0.4, unit: N/m3}
  kn3: {value: 0.3, unit: N/m3}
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
  v1: (F1 - k1*q1 - kn1*q1^3 + k2*(q2 - q1) + kn2*(q2 - q1)^3 - c1*v1) / m1
  v2: (F2 - k2*(q2 - q1) - kn2*(q2 - q1)^3 + k3*(q3 - q2) + kn3*(q3 - q2)^3 - c2*v2) / m2
  v3: (F3 - k3*(q3 - q2) - kn3*(q3 - q2)^3 - c3*v3) / m3
operating_point:
  trim:
    states: [0, 0, 0, 0, 0, 0]
controller:
  structure: full
  eigenvalues: [-1, -1.5, -2, -2.5, -3, -3.5]
certificate:
  psi: 0.5
