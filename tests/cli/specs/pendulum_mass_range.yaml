# Test data (tests/pipeline/moving_equilibrium_test.cpp): pendulum_trim.yaml with the bob's mass
# known to 10 %. The torque trimmed for the nominal mass holds the pendulum at 0.5 rad only there:
# for another mass f(x*, u*; m) = tau* (1/(m l^2) - 1/(m0 l^2)) != 0 (up to 1.7 rad/s^2), which no
# certificate about x* absorbs, and the loop settles at its own equilibrium x_e(m) instead.
stabilis: 1
name: pendulum_mass_range
title: Damped pendulum at 0.5 rad, bob mass within 10 %
parameters:
  m: {value: 0.5, unit: kg, tolerance: 10%}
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
