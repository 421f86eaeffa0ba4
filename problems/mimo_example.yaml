# The 2x2 MIMO example of Borisevich & Schullerus, Sec. 5.1, eq. (20):
#   x1' = u1 + x2^3, x2' = u2 + x1^3, y1 = x1^3 - x1 + 1, y2 = x2^4 cos(2 x2),
# x(0) = (1, 1), output zeroing y -> 0. Relative degrees (1, 1) (eq. 21) with
# a11 = 3 x1^2 - 1 and a22 = 4 x2^3 cos(2 x2) - 2 x2^4 sin(2 x2), both of which vanish
# inside [0, 1]^2, so A(x) = diag(a11, a22) is singular there.
#
# `homotopy` section (read by lib/stabilis/homotopy/homotopy_spec.hpp):
#   alpha       alpha > 0 of eq. (13): the paper's alpha = 20 (lambda = 1 at t = 0.42 s). With
#               alpha <= 13.0 lambda never arrives: the plant comes to rest near
#               x = (4.15, 3.53), y ~ (68, 110), while the companion eta grows and lambda -> 1
#               only as 1 - c/t; alpha = 13.2 arrives at t = 18.4 s (measured, rtol 1e-9)
#   outer_gain  c_0 of the outer loop v = -c_0 H (r_max = 1): the paper's P gain 100
#   x0          the plant's initial state x(0) = (1, 1)
#   y_ref       output set point (y -> 0)
#   u_max       |u_i| bound of the plain law (5) used at lambda = 1, and the constraint of
#               `stabilis tune --param alpha` (not in the paper; our choice)
# The paper's robustness test adds Delta y = (1, sin(20 t)) to the measured output; that is a
# simulation setting, not part of the plant.
stabilis: 1
name: mimo_example
title: 2x2 MIMO system with singular decoupling matrix (Borisevich & Schullerus, eq. 20)
source: "A. Borisevich, G. Schullerus, Parameter homotopy continuation for feedback linearization of non-regular affine systems, Sec. 5.1, eqs. (20)-(23)"
notes: >
  The operating point is an equilibrium on the target y = 0: x1 = the real root of
  x^3 - x + 1 (16-digit decimal), x2 = 0, with u1 = -x2^3 = 0 and u2 = -x1^3.
states:
  - x1
  - x2
inputs:
  - u1
  - u2
dynamics:
  x1: u1 + x2^3
  x2: u2 + x1^3
outputs:
  y1: x1^3 - x1 + 1
  y2: x2^4*cos(2*x2)
operating_point:
  states: [-1.324717957244746, 0]
  inputs: [0, 1.324717957244746^3]
homotopy:
  alpha: 20
  outer_gain: 100
  x0: [1, 1]
  y_ref: [0, 0]
  u_max: [100, 100]
# The experiments of `stabilis report` (lib/stabilis/homotopy/scenario_spec.hpp).
scenarios:
  plain_fl:
    controller: plain
    duration: 3
  homotopy:
    duration: 3
    plots: true
    must_arrive: true
    caption: "(Paper Figs. 3-5: outputs, inputs, lambda.)"
  perturbed:
    duration: 3
    output_offset: {y1: 1, y2: "sin(20*t)"}
    measured_error_after_arrival: 0.5
    plots: true
    caption: >-
      The output perturbation dy = (1, sin 20t) of Sec. 5.1. From 0.5 s after lambda = 1 on, the
      controller regulates the measured y + dy: the second output's error is expected to be
      20/sqrt(100^2 + 20^2) = 0.196116 for the first-order loop s/(s + 100) driven by sin 20t. The
      true y1 settles at -1: a constant measurement offset cannot be told from the output.
  sampled:
    simulator: sampled
    duration: 3
    plots: true
    must_arrive: true
    compare_to: homotopy
  sampled_output_perturbation:
    simulator: sampled
    duration: 3
    output_offset: {y1: 1, y2: "sin(20*t)"}
    caption: "Sec. 5.1's dy = (1, sin 20t), given to the runtime controller at every sample."
