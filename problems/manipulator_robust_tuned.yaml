# problems/manipulator_robust.yaml with the structured gains and psi picked for the largest
# robustness margin (issue 23: "the margin of the paper's gains, and of tuned gains"). Each
# candidate is certified as `design` certifies: about x*, then about each plant's own equilibrium
# x_e(p) (the trimmed u3* = -m3 g holds x5 only at the nominal m3), and scored by its margin.
# The margin alone picks soft vertical-joint gains: a 2.16x margin, but the heaviest m3 sags the
# joint by 62 mm. The pick is therefore held to |x5_e(p) - x5*| <= 5 mm over the box, proven for
# each candidate by Krawczyk's enclosure of x_e(p).
stabilis: 1
name: manipulator_robust_tuned
title: Three-link cylindrical manipulator, masses and inertias within 20 %, gains picked for the largest robustness margin with the vertical sag within 5 mm
source: "J. J. Rubio, ISA Trans. 74 (2018) 155-164, eqs. (49)-(52), Table 3"
notes: >
  x1 = link-1 angle, x2 = its rate, x3 = link-2 radial position, x4 = its rate, x5 = link-3
  vertical position, x6 = its rate. The rotational inertia about the first joint grows with
  the radial position x3, so the denominator is J13 + (m2 + 4 m3) x3^2. Eq. (52) as printed
  has x2^2 (the angular rate) there; that reading is problems/manipulator_paper.yaml. At
  x = 0 the linearization is the same for both. Gravity makes x = 0, u = 0 a non-equilibrium
  (x6' = g); this spec trims u instead, which gives u3* = -m3 g.
parameters:
  J1: {value: 0.04624, unit: kg m2, tolerance: 20%}
  J2: {value: 0.02545, unit: kg m2, tolerance: 20%}
  J3: {value: 0.03616, unit: kg m2, tolerance: 20%}
  m1: {value: 0.46, unit: kg, tolerance: 20%}
  m2: {value: 0.34, unit: kg, tolerance: 20%}
  m3: {value: 0.34, unit: kg, tolerance: 20%}
  l1: {value: 0.3, unit: m}
  l2: {value: 0.3, unit: m}
  l3: {value: 0.3, unit: m}
  g:  {value: 9.81, unit: m/s2}
  J13: J1 + J2 + J3
  M: m2 + 4*m3
states:
  - {name: x1, unit: rad, description: link-1 angle}
  - {name: x2, unit: rad/s, description: link-1 angular rate}
  - {name: x3, unit: m, description: link-2 radial position}
  - {name: x4, unit: m/s, description: link-2 radial rate}
  - {name: x5, unit: m, description: link-3 vertical position}
  - {name: x6, unit: m/s, description: link-3 vertical rate}
inputs:
  - {name: u1, unit: N m, description: joint-1 torque}
  - {name: u2, unit: N, description: joint-2 force}
  - {name: u3, unit: N, description: joint-3 force}
dynamics:
  x1: x2
  x2: -2*M*x2*x3*x4/(J13 + M*x3^2) + u1/(J13 + M*x3^2)
  x3: x4
  x4: x3*x2^2 + u2/M
  x5: x6
  x6: g + u3/m3
operating_point:
  trim:
    states: [0, 0, 0, 0, 0, 0]
# Sec. 5.2.4: u_i = -k_i x + 0.2 rand; x2', x4', x6' get + 5 rand (rand uniform on [0, 1]).
# Sec. 5.2.2-5.2.3: k1 = [200, 200, 0...], k2 = [0, 0, 500, 500, 0, 0], k3 = [0..., 600, 600].
controller:
  structure: {u1: [x1, x2], u2: [x3, x4], u3: [x5, x6]}
  pick:
    objective: max_robust_margin
    gain_bounds: [0, 1000]
    input_limits: [3000, 3000, 3000]
    state_radius: 5
    seed: 1
    equilibrium_shift_limits: {x5: 0.005}
certificate:
  psi: 0.1
  S: identity
