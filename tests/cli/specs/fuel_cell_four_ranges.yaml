# Test data (tests/pipeline/design_stage_test.cpp): problems/fuel_cell_robust.yaml with the gains
# and psi its certified pick chose fixed, and 2 % tolerances on Rm, Tm, VA and VC
# (tools/bench/robust_time.sh's fuel cell at k = 4). Every state enters the Jacobian, so the
# verifier's decrease proof runs in the state coordinates, with the parameters as four more.
stabilis: 1
name: fuel_cell_four_ranges
title: PEM fuel cell with Rm, Tm, VA and VC within 2 %, fixed gains
source: "J. J. Rubio, Robust feedback linearization for nonlinear processes control, ISA Trans. 74 (2018) 155-164, eq. (43), Table 1"
parameters:
  Rm: {value: 8.3144, unit: J/(mol K), description: gas constant, tolerance: 2%}
  Tm: {value: 353, unit: K, tolerance: 2%}
  VA: {value: 6.495, unit: cm2, tolerance: 2%}
  VC: {value: 12.96, unit: cm2, tolerance: 2%}
  Nm: {value: 35}
  Fm: {value: 96485, unit: C/mol}
  Pop: {value: 101e3, unit: Pa}
  Ac: {value: 136.7, unit: cm2}
  Kr:  Nm/(4*Fm)
states:
  - {name: x1, unit: Pa, description: hydrogen partial pressure P_H2}
  - {name: x2, unit: Pa, description: oxygen partial pressure P_O2}
  - {name: x3, unit: Pa, description: "cathode water partial pressure P_H2O,C"}
inputs:
  - {name: u1, description: hydrogen inlet flow H2_in}
  - {name: u2, description: oxygen inlet flow O2_in}
  - {name: u3, description: current density i}
dynamics:
  x1: Rm*Tm/VA*u1 - Rm*Tm/VA*2*Kr*Ac*u3 + Rm*Tm/VA*(-u1/Pop + 2*Kr*Ac*u3/Pop)*x1
  x2: Rm*Tm/VC*u2 - Rm*Tm/VC*Kr*Ac*u3 + Rm*Tm/VC*(-u2/Pop + Kr*Ac*u3/Pop)*x2
  x3: Rm*Tm/VC*2*Kr*Ac*u3 + Rm*Tm/VC*(-u2/Pop - 2*Kr*Ac*u3/Pop)*x3
operating_point:
  states: [0, 0, 0]
  inputs: [0, 0, 0]
# Sec. 5.1.4: u_i = -k_i x + 0.2 rand and x_i' = f_i + 5 rand, rand uniform on [0, 1].
uncertainty:
  input: [0.2, 0.2, 0.2]
  state: [5, 5, 5]
# The gains and psi problems/fuel_cell_robust.yaml picks (min_certified_eps), fixed.
controller:
  structure: {u1: [x1], u2: [x2], u3: [x3]}
  gains: {u1: {x1: 5.121944270358516}, u2: {x2: 10.189919617023818}, u3: {x3: 100.0}}
certificate:
  psi: 322.23650383193444
