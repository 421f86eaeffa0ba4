# PEM fuel cell of Rubio 2018, Sec. 3: model eq. (43), parameters Table 1.
stabilis: 1
name: fuel_cell
title: PEM fuel cell partial pressures (Rubio 2018, eq. 43)
source: "J. J. Rubio, Robust feedback linearization for nonlinear processes control, ISA Trans. 74 (2018) 155-164, eq. (43), Table 1"
notes: >
  States are the partial pressures of hydrogen, oxygen and cathode water; inputs the hydrogen
  and oxygen inlet flows and the current density. Units are as printed in Table 1 (the paper
  gives the volumes VA and VC in cm2); the model is used exactly as printed.
parameters:
  Rm:  {value: 8.3144, unit: J/(mol K), description: gas constant}
  Tm:  {value: 353, unit: K}
  VA:  {value: 6.495, unit: cm2}
  VC:  {value: 12.96, unit: cm2}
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
# Sec. 5.1.2-5.1.3: main-state feedback u_i = -k_i x_i with K = diag(1, 2, 10); psi = 0.1, S = I.
controller:
  structure: {u1: [x1], u2: [x2], u3: [x3]}
  gains: {u1: {x1: 1}, u2: {x2: 2}, u3: {x3: 10}}
certificate:
  psi: 0.1
  S: identity
# Sec. 5.1.4-5.1.5, Figs. 4-5, Table 2: x0 = 5*1 over 1 s, u + 0.2 rand and x' = f + 5 rand with
# rand MATLAB's uniform [0, 1]. The paper states neither the rate at which rand is redrawn nor a
# seed: held 1 ms here (see reports/fuel_cell/report.md for what that choice does).
simulation:
  x0: 5
  t_final: 1
  output_step: 1e-3
  rtol: 1e-8
  atol: 1e-10
  disturbances:
    input: {distribution: uniform01, amplitude: 0.2, hold: 1e-3}
    state: {distribution: uniform01, amplitude: 5, hold: 1e-3}
  seed: 1
  monte_carlo: 100
  published:
    proposed: 0.4238
    baseline: 2.2727
    source: "Rubio 2018 Table 2"
    note: >
      The published PC RMSE (0.4238) cannot be reached with the paper's model, gains and disturbance
      class, whatever the unstated redraw rate or seed: along eq. (43) with u = -Kx + d_u,
      x3' = -a(t) x3 + (b33 d_u3 + d_x3) with a non-negative forcing and a(t) <= 56.40 while
      |x2|, |x3| <= 50, so x3(t) >= 5 exp(-56.40 t) and RMSE >= 0.4708 from x3 alone
      (tests/sim/paper_tables_test.cpp, PaperTables.FuelCellTable2). The SMC of the paper is
      undefined; ours (the linear ks law inside its boundary layer) gives 1.66 against the
      published 2.27. The ordering PC < SMC holds on every seed.
# Sec. 5.1.3: "SMC of [12]" with ks1 = [0.175, 0, 0], ks2 = [0, 0.35, 0], ks3 = [0, 0, 1.75]. The
# paper does not define its SMC: the boundary-layer law u = -rho sat(ks x / Phi) with
# rho = Phi = |ks x0| is the linear law -ks x inside its layer, which x0 starts on.
baseline:
  sliding_mode:
    surfaces: {u1: {x1: 0.175}, u2: {x2: 0.35}, u3: {x3: 1.75}}
    switching_gain: [0.875, 1.75, 8.75]
    boundary_layer: [0.875, 1.75, 8.75]
