# problems/manipulator.yaml with the controller sampled at Ts = 0.2 ms (zero-order hold), so that the
# design certifies the loop the runtime runs (issue 22). The paper's gains put poles near -1850/s
# and -1760/s: the held loop stays stable up to about 1.08 ms. Without an `uncertainty` section:
# under the paper's disturbance class (u + 0.2 rand, 5 rand on the rates) neither the continuous nor
# the sampled law has a certified region (the best level misses by eta/(phi c) = 4.7e9, see
# reports/manipulator), so this variant certifies the undisturbed loops; the simulation section
# keeps the paper's disturbances for the RMSE comparison.
# Cylindrical manipulator of Rubio 2018, Sec. 4: model eq. (52), parameters Table 3.
stabilis: 1
name: manipulator_embedded
title: Three-link cylindrical manipulator, the paper's gains as an embedded controller sampled at 5 kHz
source: "J. J. Rubio, ISA Trans. 74 (2018) 155-164, eqs. (49)-(52), Table 3"
notes: >
  x1 = link-1 angle, x2 = its rate, x3 = link-2 radial position, x4 = its rate, x5 = link-3
  vertical position, x6 = its rate. The rotational inertia about the first joint grows with
  the radial position x3, so the denominator is J13 + (m2 + 4 m3) x3^2. Eq. (52) as printed
  has x2^2 (the angular rate) there; that reading is problems/manipulator_paper.yaml. At
  x = 0 the linearization is the same for both. Gravity makes x = 0, u = 0 a non-equilibrium
  (x6' = g); this spec trims u instead, which gives u3* = -m3 g.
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
  sample_period: 2e-4
  gains:
    u1: {x1: 200, x2: 200}
    u2: {x3: 500, x4: 500}
    u3: {x5: 600, x6: 600}
certificate:
  psi: 0.1
  S: identity
# Sec. 5.2.4-5.2.5, Figs. 6-7, Table 4: x0 = 5*1 over 10 s, u + 0.2 rand on every input and
# 5 rand on the velocity equations; rand held 1 ms (the paper gives no rate). Tolerances are
# looser than the fuel cell's: 10^4 restarts per run (tools/bench/bench_sim measures what the
# tighter 1e-8 costs and changes: the RMSE moves by 1e-5 relative).
simulation:
  x0: 5
  t_final: 10
  output_step: 1e-3
  rtol: 1e-6
  atol: 1e-8
  disturbances:
    input: {distribution: uniform01, amplitude: 0.2, hold: 1e-3}
    state: {distribution: uniform01, amplitude: 5, hold: 1e-3, channels: [x2, x4, x6]}
  seed: 1
  monte_carlo: 100
  published:
    proposed: 2.0022
    baseline: 14.1122
    source: "Rubio 2018 Table 4"
    note: >
      The paper's gains leave three closed-loop modes at about -1 (the eigenvalues it prints are not
      those of its gains: tests/certify/seed_numbers_test.cpp), so six states decay like 5 exp(-t)
      and give RMSE of about 2.74 over 10 s before any disturbance; the noise-free run gives 2.927,
      the Monte Carlo 2.94. The published 2.0022 would need faster modes than the stated gains
      produce. The SMC is undefined in the paper (ours: the ks surfaces with a boundary layer) and
      gives 4.1 against the published 14.1. The ordering PC < SMC holds on every seed.
# Sec. 5.2.3: ks1 = [35, 35, 0...], ks2 = [0, 0, 87.5, 87.5, 0, 0], ks3 = [0..., 105, 105]: the
# surfaces s = ks (x - x*) (s1 = 35(e1 + e2), the classical s = e + e'), rho = Phi = |s(x0)|.
baseline:
  sliding_mode:
    surfaces: {u1: {x1: 35, x2: 35}, u2: {x3: 87.5, x4: 87.5}, u3: {x5: 105, x6: 105}}
    switching_gain: [350, 875, 1050]
    boundary_layer: [350, 875, 1050]
