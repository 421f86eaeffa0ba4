# Cart-pole (inverted pendulum on a cart), full nonlinear rigid-body model, balanced upright.
stabilis: 1
name: cart_pole
title: Cart-pole balanced upright, placed spectrum -2, -3, -4, -5
source: >-
  A. G. Barto, R. S. Sutton, C. W. Anderson, Neuronlike adaptive elements that can solve difficult
  learning control problems, IEEE Trans. SMC 13 (1983) 834-846 (model and parameters); R. V.
  Florian, Correct equations for the dynamics of the cart-pole system, Center for Cognitive and
  Neural Studies, Romania, 2007 (the derivation); both without friction
notes: >
  A cart of mass M on a horizontal track, pushed by the force F, carries a uniform pole of mass m
  and half-length l (pivot to centre of mass; inertia about the centre m l^2/3) on a frictionless
  pivot. theta is the pole's angle from upright, positive when the pole leans towards +x; x is the
  cart's position. Lagrange's equations with T = (M+m)/2 x'^2 + m l cos(theta) x' theta' +
  (2/3) m l^2 theta'^2 and V = m g l cos(theta) give
  (M+m) x'' + m l cos(theta) theta'' - m l sin(theta) theta'^2 = F and
  cos(theta) x'' + (4/3) l theta'' - g sin(theta) = 0; solved for x'' and theta'' (Cramer's rule,
  the determinant m l^2 ((4/3)(M+m) - m cos(theta)^2) > 0 for every theta) they are the dynamics
  below: Barto et al.'s and Florian's equations with the friction terms dropped, in their signs
  (theta'' = (g sin(theta) - cos(theta) (F + m l theta'^2 sin(theta))/(M+m)) /
  (l (4/3 - m cos(theta)^2/(M+m))), x'' = (F + m l (theta'^2 sin(theta) - theta'' cos(theta)))/(M+m),
  multiplied out).
  M = 1 kg, m = 0.1 kg and l = 0.5 m are Barto et al.'s (and OpenAI Gym's CartPole); g = 9.81 m/s2
  (they take 9.8).
  Upright at rest is an unstable equilibrium (open-loop eigenvalues 0, 0 and +-3.974 1/s), so the
  certified region is a region-of-attraction estimate of the stabilised upright position, not of a
  plant that was stable already. The state bounds are the track (+-2.4 m, Barto et al.'s), the
  pole above the horizontal (+-pi/2) and rates of 2 m/s and 4 rad/s, the scales of a balancing
  manoeuvre; only `S: scaled` reads them (S = diag(1/s_i^2), s_i half a bound's width). The
  certificate below searches the shape of V (`S: optimize`): S = I and the best-conditioned R of a
  semidefinite program at five decays, each proven, the largest certified ball kept. No disturbance class is given,
  so the ultimate bound is the point itself. The certified region is far smaller than what the law
  does (it balances a pole released at rest from 0.9 rad in simulation) and than the
  falsification level of its own R (the Tightness line): the losses are the proof's, not the
  plant's.
parameters:
  M: {value: 1.0, unit: kg, description: cart mass}
  m: {value: 0.1, unit: kg, description: pole mass}
  l: {value: 0.5, unit: m, description: "pole half-length (pivot to centre of mass)"}
  g: {value: 9.81, unit: m/s2}
states:
  - {name: x, unit: m, description: cart position, bounds: [-2.4, 2.4]}
  - {name: theta, unit: rad, description: pole angle from upright, bounds: [-1.5707963, 1.5707963]}
  - {name: x_dot, unit: m/s, description: cart velocity, bounds: [-2, 2]}
  - {name: theta_dot, unit: rad/s, description: pole angular rate, bounds: [-4, 4]}
inputs:
  - {name: F, unit: N, description: horizontal force on the cart}
dynamics:
  x: x_dot
  theta: theta_dot
  x_dot: (4/3*(F + m*l*theta_dot^2*sin(theta)) - m*g*sin(theta)*cos(theta)) / (4/3*(M + m) - m*cos(theta)^2)
  theta_dot: ((M + m)*g*sin(theta) - cos(theta)*(F + m*l*theta_dot^2*sin(theta))) / (l*(4/3*(M + m) - m*cos(theta)^2))
# Upright at rest: every state held at 0, the force trimmed (F* = 0).
operating_point:
  trim:
    states: [0, 0, 0, 0]
# One input, four states: the gain that places -2, -3, -4, -5 is unique (full state feedback).
controller:
  structure: full
  eigenvalues: [-2, -3, -4, -5]
# The shape: at psi = 0.5, S = I (R with kappa 449) certifies the ball 5.68e-3 and `S: scaled`
# 4.30e-3; `S: optimize` keeps S = I as its baseline and tries the best-conditioned R of a
# semidefinite program at decays 0.1..0.9 of psi_max - psi: at 0.3 (kappa(R) = 145) the ball is
# 3.09e-2, 5.4x S = I's, and the pole's reach 5.5e-2 rad (3.2 deg) against 1.9e-2. psi = 0.5 gives
# the largest ball here too (2.73e-2 at 0.2, 2.98e-2 at 1, 1.97e-2 at the default psi_max/2 = 2).
# Measured with this build; problems/README.md.
certificate:
  psi: 0.5
  S: optimize
# The classic release: the pole tilted, everything at rest, started on the boundary of the
# certified Omega_c = {e'Re <= c}: theta0 = sqrt(0.998 c/R_theta,theta) with the design's
# c = 0.13780 and R_theta,theta = 124.52, so that the report checks the certificate's level and
# envelope along a run that starts where the claim is weakest. No disturbance class: one run.
simulation:
  x0: [0, 0.033234, 0, 0]
  t_final: 6
  output_step: 1e-3
  monte_carlo: 1
