# Cylindrical manipulator of Rubio 2018, Sec. 4: model eq. (52), parameters Table 3.
stabilis: 1
name: manipulator_paper
title: Three-link cylindrical manipulator (Rubio 2018, eq. 52 as printed)
source: "J. J. Rubio, ISA Trans. 74 (2018) 155-164, eqs. (49)-(52), Table 3"
notes: >
  Eq. (52) exactly as printed: the inertia denominator is J13 + (m2 + 4 m3) x2^2, with x2 the
  angular rate. This is most plausibly a typesetting slip for x3^2 (see manipulator.yaml);
  the two readings agree at x = 0 and differ away from it. As in the paper, the operating
  point is x = 0, u = 0, which is not an equilibrium: gravity (x6' = g) stays in the
  remainder delta that the certificate must bound.
parameters:
  J1: {value: 0.04624, unit: kg m2}
  J2: {value: 0.02545, unit: kg m2}
  J3: {value: 0.03616, unit: kg m2}
  m1: {value: 0.46, unit: kg}
  m2: {value: 0.34, unit: kg}
  m3: {value: 0.34, unit: kg}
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
  x2: -2*M*x2*x3*x4/(J13 + M*x2^2) + u1/(J13 + M*x2^2)
  x3: x4
  x4: x3*x2^2 + u2/M
  x5: x6
  x6: g + u3/m3
operating_point:
  states: [0, 0, 0, 0, 0, 0]
  inputs: [0, 0, 0]
  equilibrium: false  # the paper's point: f(x*, u*) = (0, 0, 0, 0, 0, g), meant so
# Sec. 5.2.4: u_i = -k_i x + 0.2 rand; x2', x4', x6' get + 5 rand (rand uniform on [0, 1]).
uncertainty:
  input: [0.2, 0.2, 0.2]
  state: [0, 5, 0, 5, 0, 5]
controller:
  structure: {u1: [x1, x2], u2: [x3, x4], u3: [x5, x6]}
  gains:
    u1: {x1: 200, x2: 200}
    u2: {x3: 500, x4: 500}
    u3: {x5: 600, x6: 600}
certificate:
  psi: 0.1
  S: identity
