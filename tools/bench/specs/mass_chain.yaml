# Three carts in a chain (wall - k1 - m1 - k2 - m2 - k3 - m3), each spring hardening
# (F = k d + kn d^3) and each cart damped to the ground (c_i), one force on each cart: 12 physical
# parameters, the scaling benchmark's plant for 12 uncertain parameters (tools/bench/robust_time.sh;
# the bundled plants have at most 10, and only 8 of those enter the dynamics).
stabilis: 1
name: mass_chain
title: Three carts on hardening springs, full state feedback
parameters:
  m1: {value: 1.0, unit: kg}
  m2: {value: 0.8, unit: kg}
  m3: {value: 0.6, unit: kg}
  k1: {value: 4.0, unit: N/m}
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
