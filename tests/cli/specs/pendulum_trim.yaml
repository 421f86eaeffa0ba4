# Test data (tests/cli): a damped pendulum held at 0.5 rad by a trimmed torque. sin and cos of a
# non-zero angle make A, B and u* irrational, so the verifier works on the stored A_C and carries
# the difference to the true linearisation in delta_bar; the torque is bounded.
stabilis: 1
name: pendulum_trim
title: Damped pendulum at 0.5 rad
parameters:
  m: {value: 0.5, unit: kg}
  l: {value: 0.3, unit: m}
  g: {value: 9.81, unit: m/s2}
  b: {value: 0.05, unit: N m s}
states:
  - {name: theta, unit: rad}
  - {name: omega, unit: rad/s}
inputs:
  - {name: tau, unit: N m, bounds: [-5, 5]}
dynamics:
  theta: omega
  omega: -g/l*sin(theta) - b/(m*l^2)*omega + tau/(m*l^2)
operating_point:
  trim:
    states: [0.5, 0]
uncertainty:
  input: 1e-5
  state: [0, 2e-5]
controller:
  structure: full
  eigenvalues: [-6, -8]
