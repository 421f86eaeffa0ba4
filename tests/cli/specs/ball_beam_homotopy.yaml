# Test data (tests/cli, issue 17 "Homotopy diagnosis"): the ball and beam of Hauser, Sastry &
# Kokotovic (1992) under the homotopy controller, as a user tried it. Ball position r on a beam
# at angle theta, the input the beam's angular acceleration:
#   r'' = B (r theta_dot^2 - g sin(theta)),  theta'' = u,  y = r.
# y''' = B (r_dot theta_dot^2 - g cos(theta) theta_dot) + 2 B r theta_dot u: relative degree 3
# (one zero-dynamics state) with the decoupling matrix A(x) = 2 B r theta_dot, which vanishes at
# every equilibrium (theta_dot = 0 there), so at the target too: no controller of the homotopy
# family can come to rest there (it must end at lambda = 1 in plain feedback linearization).
#
# `homotopy` section (lib/stabilis/homotopy/homotopy_spec.hpp):
#   alpha       1 (a user's choice; the run diverges at t = 4.2 s, and so does every alpha of the report's tuning)
#   outer_gain  c_0, c_1, c_2 of (s + 2)^3 = s^3 + 6 s^2 + 12 s + 8
#   x0          ball at 0.2 m, beam level, at rest
#   y_ref       the ball at r_ref = 0.5 m
#   u_max       |theta''| <= 50 rad/s^2 (the bound of the issue's exported controller)
stabilis: 1
name: ball_beam_homotopy
title: Ball and beam under homotopy control (test data)
notes: >
  The operating point is the target: the ball at rest at r_ref on a level beam, with u = 0.
parameters:
  B: {value: 0.7143, description: "m/(m + J_ball/R^2)"}
  g: {value: 9.81, unit: m/s2}
  r_ref: {value: 0.5, unit: m, description: ball position set point}
states:
  - {name: r, unit: m, description: ball position along the beam}
  - {name: r_dot, unit: m/s}
  - {name: theta, unit: rad, description: beam angle}
  - {name: theta_dot, unit: rad/s}
inputs:
  - {name: u, unit: rad/s2, description: beam angular acceleration}
dynamics:
  r: r_dot
  r_dot: B*(r*theta_dot^2 - g*sin(theta))
  theta: theta_dot
  theta_dot: u
outputs:
  y: r
operating_point:
  states: {r: r_ref, r_dot: 0, theta: 0, theta_dot: 0}
  inputs: {u: 0}
homotopy:
  alpha: 1
  outer_gain: [8, 12, 6]
  x0: {r: 0.2}
  y_ref: [r_ref]
  u_max: 50
scenarios:
  homotopy:
    duration: 10
    must_arrive: true
