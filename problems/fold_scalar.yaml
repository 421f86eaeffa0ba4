# Scalar fold of Borisevich & Schullerus, Sec. 2: x' = u, y = x(x^2 - 1) + 1, x(0) = 1, y -> 0.
# h'(x) = 3x^2 - 1 vanishes at x = +-1/sqrt(3): plain feedback linearization (eq. 5) divides by
# zero there, and y must rise between the two limit points (Figure 1) before it can reach 0 at
# the real root x = -1.3247... of x^3 - x + 1.
#
# `homotopy` section (read by lib/stabilis/homotopy/homotopy_spec.hpp):
#   alpha       alpha > 0 of eq. (13), the speed along the continuation curve (not given in
#               the paper for this example; 1 is our choice). With no drift max |u| = alpha
#               exactly and lambda = 1 at t = 2.694/alpha, so `stabilis tune --param alpha`
#               picks alpha = u_max = 10 (lambda = 1 at t = 0.269 s)
#   outer_gain  c_0..c_{r_max-1} of the outer loop v = -sum_k c_k H^(k); here r = 1 and
#               v = -y is the paper's "v = -y" of Sec. 2, so c_0 = 1
#   x0          the plant's initial state (Sec. 2: x(0) = 1)
#   y_ref       output set point (y -> 0)
#   u_max       |u| bound of the plain law (5): plain FL is used at lambda = 1 only while its
#               |u| <= u_max (lib/stabilis/homotopy/homotopy_simulation.hpp), and the alpha
#               tuning keeps max |u| <= u_max over the whole run (the paper gives none; 10 is
#               our choice)
stabilis: 1
name: fold_scalar
title: Scalar fold x' = u, y = x(x^2 - 1) + 1 (Borisevich & Schullerus, Sec. 2)
source: "A. Borisevich, G. Schullerus, Parameter homotopy continuation for feedback linearization of non-regular affine systems, Sec. 2 and Figure 1"
notes: >
  Relative degree 1 wherever 3x^2 - 1 != 0. Every state is an equilibrium with u = 0; the
  operating point is the target, the real root of x^3 - x + 1 (as a 16-digit decimal).
states:
  - {name: x, description: the integrator state}
inputs:
  - {name: u}
dynamics:
  x: u
outputs:
  y: x*(x^2 - 1) + 1
operating_point:
  states: [-1.324717957244746]
  inputs: [0]
homotopy:
  alpha: 1
  outer_gain: 1
  x0: [1]
  y_ref: [0]
  u_max: 10
# The experiments of `stabilis report` (lib/stabilis/homotopy/scenario_spec.hpp).
scenarios:
  plain_fl:
    controller: plain
    duration: 2
    caption: >-
      Plain FL follows y' = -y until h'(x) = 3x^2 - 1 = 0 at x = 1/sqrt(3) = 0.57735; predicted
      failure time -ln(1 - 2/(3 sqrt 3)) = 0.485971 s.
  homotopy:
    duration: 8
    plots: true
    must_arrive: true
  sampled:
    simulator: sampled
    duration: 8
    plots: true
    must_arrive: true
    compare_to: homotopy
