# PEM fuel cell of Rubio 2018, Sec. 3: model eq. (43), parameters Table 1, with the temperature
# and the two volumes known only to within 10 % (issue 23's seed case).
stabilis: 1
name: fuel_cell_robust
title: PEM fuel cell with VA, VC and Tm within 10 %, gains and psi certified for every plant in the box
source: "J. J. Rubio, Robust feedback linearization for nonlinear processes control, ISA Trans. 74 (2018) 155-164, eq. (43), Table 1"
notes: >
  States are the partial pressures of hydrogen, oxygen and cathode water; inputs the hydrogen
  and oxygen inlet flows and the current density. Units are as printed in Table 1 (the paper
  gives the volumes VA and VC in cm2); the model is used exactly as printed. The operating
  temperature Tm and the anode and cathode volumes VA, VC carry 10 % tolerances: the design is
  made at the printed values, and its certificate holds for every (Tm, VA, VC) in the box at once.
parameters:
  Rm:  {value: 8.3144, unit: J/(mol K), description: gas constant}
  Tm:  {value: 353, unit: K, tolerance: 10%}
  VA:  {value: 6.495, unit: cm2, tolerance: 10%}
  VC:  {value: 12.96, unit: cm2, tolerance: 10%}
  Nm:  {value: 35}
  Fm:  {value: 96485, unit: C/mol}
  Pop: {value: 101e3, unit: Pa}
  Ac:  {value: 136.7, unit: cm2}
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
# Certified pick: the diagonal gains and psi that minimise the interval-proved ultimate bound
# eps (finite-time level) over the whole parameter box under the paper's disturbances, with gains
# in [0.1, 100] and |u_i| <= 2000 for ||x0|| <= 5*sqrt(3) (the paper's x0 = 5*1). `objective:
# max_robust_margin` picks them for the largest margin instead (6.56x the ranges against 4.04x,
# about a minute).
controller:
  structure: {u1: [x1], u2: [x2], u3: [x3]}
  pick:
    objective: min_certified_eps
    gain_bounds: [0.1, 100]
    input_limits: [2000, 2000, 2000]
    state_radius: 8.660254
    seed: 1
# The paper's robustness test (Sec. 5.1.4) on the certified design: the report checks the
# certificate's region and envelope along every Monte Carlo run.
simulation:
  x0: 5
  t_final: 1
  output_step: 1e-3
  disturbances:
    input: {distribution: uniform01, amplitude: 0.2, hold: 1e-3}
    state: {distribution: uniform01, amplitude: 5, hold: 1e-3}
  seed: 1
  monte_carlo: 100
