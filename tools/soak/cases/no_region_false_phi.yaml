stabilis: 1
name: no_region_false_phi
title: "soak seed 102 round 91: no_region with a stored phi that verify refutes (tools/soak/cases/README.md)"
parameters:
  p2: -1.07
  p3: -0.1
  p4: -0.094
  p5: -0.08
  p1: -0.3
  p6: -0.0221
  o1: "-(-2*(-0.98) + 1.93*(0.32) - 0.16*(-0.95))"
  o2: "-(-0.3*(-0.98) + p2*(-0.95) + p3*(-0.98)*(-0.95))"
  o3: "-(-0.06*(-0.95) - 0.04*sin((0.32))*cos((-0.98)) - 0.1*(0.32)*cos((-0.98)))"
  o4: "-(-1*(-0.95) - 0.1*(0.32)^2 + p5*(0.32)*cos((0)))"
  o5: "-(p6*sin((0.32))*cos((0)))"
states: [x1, x2, x3, x4, x5]
inputs:
  - u1
dynamics:
  x1: "-2*x2 + 1.6*x3 + 1.93*x4 - 0.8*x5 - 0.16*u1 + 0.044*x4*x3 + o1"
  x2: "-0.8*x1 - 0.3*x2 + 0.405*x3 + p2*u1 + p3*x2*u1 + o2"
  x3: "2*x3 - 0.93*x5 - 0.06*u1 + 0.03*x1^2*x5 - 0.04*sin(x4)*cos(x2) - 0.1*x4*cos(x2) + o3"
  x4: "-1*u1 - 0.1*x4^2 + p4*tanh(x1) + p5*x4*cos(x5) + o4"
  x5: "0.7*x3 + p1*x5 - 0.047*x3*u1 + 0.13*x4*x5 + p6*sin(x4)*cos(x3) + o5"
operating_point:
  states: [0, -0.98, 0, 0.32, 0]
  inputs: [-0.95]
controller:
  structure: full
  eigenvalues: [-2, -1.3, [-3.2, 1.3], [-3.2, -1.3], -4.4]
