# Induction motor of Borisevich & Schullerus, Sec. 5.2: the reduced fourth-order model in the
# rotor-flux frame, eqs. (24)-(27), with the parameters of Table 1 (after Fekih & Chowdhury).
#   omega' = mu phi_r i_sq - p Tm/J                                   (24), omega electrical
#   phi_r' = -phi_r/tau_r + Msr i_sd/tau_r                            (24), phi_rd = phi_r
#   i_sd'  =  beta phi_r/tau_r - i_sd/tau_1 + omega_s i_sq + V_sd/L1  (24)
#   i_sq'  = -beta omega phi_r - i_sq/tau_1 - omega_s i_sd + V_sq/L1  (24)
#   omega_s = omega + Msr i_sq/(tau_r phi_r)                          (27)
#   tau_r = Lr/Rr, mu = p^2 Msr/(J Lr), beta = Msr/(Lr L1), L1 = Ls - Msr^2/Lr,
#   R1 = Rs + Msr^2/Lr^2 Rr, tau_1 = L1/R1                           (25)
# The model itself is singular at phi_r = 0 (omega_s), and the decoupling matrix is
# A = diag(2 Msr phi_r/(tau_r L1), mu phi_r/(p L1)): feedback linearization fails at phi_r = 0,
# which is where a motor starts.
#
# Readings we chose (the paper is inconsistent):
#   * Outputs: the text before (28) and eqs. (28)-(29) say y1 = omega/p, y2 = phi_r^2; the text
#     after (33) and eqs. (35)-(36) swap them (y1 = phi_r^2, y2 = omega/p). We use the second
#     reading, y1 = phi_r^2 (flux), y2 = omega/p (mechanical speed): the companion system (7)
#     pairs output j with input j, and with inputs (V_sd, V_sq) this pairs the flux with V_sd
#     and the speed with V_sq, the inputs that drive them, so A(x) above is diagonal.
#   * Load: (35) drops Tm/J from y2' = mu phi_r i_sq/p - Tm/J. We keep it: the load torque is
#     part of the plant, and it enters the homotopy terms through L_f h2.
#   * This spec is the full voltage-input model, relative degrees (2, 2), n = 4 = r1 + r2 (no
#     zero dynamics); the paper's outer loop (34)-(36) instead treats the currents as inputs
#     (relative degree 1) behind an inner current loop (31)-(33).
#   * (29) prints a12 = mu L1 phi_r; differentiating gives mu phi_r/(p L1) for y = omega/p.
#
# `homotopy` section (read by lib/stabilis/homotopy/homotopy_spec.hpp):
#   alpha       alpha > 0 of eq. (13) (the paper gives lambda'(0) = 1 for its first-order outer
#               loop; for this second-order one 50 is our choice)
#   outer_gain  c_0, c_1 of v = -c_0 H - c_1 H': (s + 20)^2 = s^2 + 40 s + 400 (our choice;
#               the paper uses PI loops (37) on its reduced model)
#   x0          start: at rest with a small residual flux phi_r(0) = 1 mWb (the model is
#               undefined at phi_r = 0 because of omega_s)
#   y_ref       set points: flux^2 = 0.31^2 Wb^2 (Figure 8), mechanical speed 100 rad/s
#               (Figure 7, reached there by a 2 s ramp; a constant here)
#   u_max       |V_sd|, |V_sq| bound of the plain law (5) used once lambda = 1: 400 V (our
#               choice; the paper names u_max but gives no value)
#   sample_period  Ts of the embedded (sampled) controller: 1e-4 s (at 1e-3 s the sampled loop
#               diverges in the first samples: the plain-law voltages change too fast for a hold)
# Measured (tests/homotopy/motor_simulation_test.cpp, speed ramp 0 -> 100 rad/s in 2 s as a
# measured-output offset, load 2 N m): lambda = 1 at t = 0.23 s from phi_r(0) = 1 mWb (or
# 1 nWb), max |V| = 77 V (plain FL alone from 1 mWb needs 1691 V at t = 0); with current noise
# of variance 0.005 A^2 held for 1 ms, over the last of 4 s: speed error 0.23 %, flux error
# 1.9 % with these gains, 0.14 % and 1.0 % with outer_gain [900, 60].
stabilis: 1
name: induction_motor
title: Induction motor, reduced rotor-flux model (Borisevich & Schullerus, eqs. 24-27)
source: "A. Borisevich, G. Schullerus, Parameter homotopy continuation for feedback linearization of non-regular affine systems, Sec. 5.2, eqs. (24)-(29), Table 1"
notes: >
  States: electrical rotor speed omega = p * mechanical speed, rotor flux magnitude phi_r
  (d axis aligned with the flux, phi_rq = 0), stator currents i_sd, i_sq. Inputs: stator
  voltages V_sd, V_sq. The operating point is the exact steady state at phi_r = 0.31 Wb and
  100 rad/s mechanical speed under the load Tm, written with derived parameters.
parameters:
  P:   {value: 4, unit: kW, description: rated power (not used by the model)}
  Msr: {value: 0.175, unit: H, description: mutual inductance}
  Rs:  {value: 1.2, unit: ohm, description: stator resistance}
  Rr:  {value: 0.873, unit: ohm, description: rotor resistance}
  Ls:  {value: 0.195, unit: H, description: stator inductance}
  Lr:  {value: 0.195, unit: H, description: rotor inductance}
  J:   {value: 0.013, unit: kg m2, description: combined inertia}
  p:   {value: 2, description: pole pairs}
  Tm:  {value: 2, unit: N m, description: load torque}
  tau_r: Lr/Rr
  mu:    p^2*Msr/(J*Lr)
  L1:    Ls - Msr^2/Lr
  beta:  Msr/(Lr*L1)
  R1:    Rs + Msr^2/Lr^2*Rr
  tau_1: L1/R1
  phi_ref:   {value: 0.31, unit: Wb, description: rotor flux set point}
  speed_ref: {value: 100, unit: rad/s, description: mechanical speed set point}
  omega_ref: p*speed_ref
  isd_ref:   phi_ref/Msr
  isq_ref:   Tm*Lr/(p*Msr*phi_ref)
  ws_ref:    omega_ref + Msr*isq_ref/(tau_r*phi_ref)
  Vsd_ref:   L1*(-beta*phi_ref/tau_r + isd_ref/tau_1 - ws_ref*isq_ref)
  Vsq_ref:   L1*(beta*omega_ref*phi_ref + isq_ref/tau_1 + ws_ref*isd_ref)
states:
  - {name: omega, unit: rad/s, description: electrical rotor speed}
  - {name: phi_r, unit: Wb, description: rotor flux}
  - {name: i_sd, unit: A, description: "stator current, d axis"}
  - {name: i_sq, unit: A, description: "stator current, q axis"}
inputs:
  - {name: V_sd, unit: V, description: "stator voltage, d axis"}
  - {name: V_sq, unit: V, description: "stator voltage, q axis"}
dynamics:
  omega: mu*phi_r*i_sq - p*Tm/J
  phi_r: -phi_r/tau_r + Msr*i_sd/tau_r
  i_sd:  beta*phi_r/tau_r - i_sd/tau_1 + (omega + Msr*i_sq/(tau_r*phi_r))*i_sq + V_sd/L1
  i_sq:  -beta*omega*phi_r - i_sq/tau_1 - (omega + Msr*i_sq/(tau_r*phi_r))*i_sd + V_sq/L1
outputs:
  y1: phi_r^2
  y2: omega/p
operating_point:
  states: {omega: omega_ref, phi_r: phi_ref, i_sd: isd_ref, i_sq: isq_ref}
  inputs: {V_sd: Vsd_ref, V_sq: Vsq_ref}
homotopy:
  alpha: 50
  outer_gain: [400, 40]
  x0: {omega: 0, phi_r: 0.001, i_sd: 0, i_sq: 0}
  y_ref: [phi_ref^2, speed_ref]
  u_max: 400
  sample_period: 1e-4
# The experiments of `stabilis report` (lib/stabilis/homotopy/scenario_spec.hpp): Sec. 5.3's speed
# ramp 0 -> 100 rad/s in 2 s enters as a measured-output offset (no feed-forward of its slope), its
# current noise (variance 0.005 A^2, held 1 ms) as a measured-state perturbation, and the
# steady-state targets (speed error <= 0.2 %, flux error <= 2 % over the last second) as
# accuracy quantities.
scenarios:
  plain_fl:
    controller: plain
    duration: 4
    output_offset: {y2: {table: [[0, speed_ref], [2, 0]]}}
    caption: >-
      Speed set point ramped 0 -> 100 rad/s in 2 s (measured-output offset). A(x) is proportional
      to phi_r, small but not singular at phi_r(0) = 1 mWb, so plain FL runs, but its voltages far
      exceed u_max = 400 V (max |u| above).
  homotopy:
    duration: 4
    output_offset: {y2: {table: [[0, speed_ref], [2, 0]]}}
    plots: true
    must_arrive: true
    caption: "Speed set point ramped 0 -> 100 rad/s in 2 s (measured-output offset), load 2 N m, no noise."
    accuracy:
      window: 1
      quantities:
        - {label: speed, value: y2, reference: speed_ref, tolerance: 2e-3, track: {table: [[0, 0], [2, speed_ref]]}, track_until: 2}
        - {label: flux, value: sqrt(y1), reference: phi_ref, tolerance: 2e-2}
  noisy:
    duration: 4
    output_offset: {y2: {table: [[0, speed_ref], [2, 0]]}}
    noise: {states: [i_sd, i_sq], variance: 0.005, hold: 1e-3, seed: 7}
    plots: true
    caption: >-
      Sec. 5.3's current noise on i_sd and i_sq (variance 0.005 A^2, held 1 ms, seed 7), with the
      ramp. The ramp enters with no feed-forward of its slope, hence a lag of about
      c1*50/c0 = 5 rad/s during the ramp (the paper reaches its speed by the same 2 s ramp, Fig. 7).
      The paper's outer loop is a PI loop on a reduced model behind a current loop; ours is
      (s + 20)^2 on the full voltage-input model, so the noise rejection differs.
    accuracy:
      window: 1
      quantities:
        - {label: speed, value: y2, reference: speed_ref, tolerance: 2e-3, track: {table: [[0, 0], [2, speed_ref]]}, track_until: 2}
        - {label: flux, value: sqrt(y1), reference: phi_ref, tolerance: 2e-2}
  noise_gains_900_60:
    duration: 4
    output_offset: {y2: {table: [[0, speed_ref], [2, 0]]}}
    noise: {states: [i_sd, i_sq], variance: 0.005, hold: 1e-3, seed: 7}
    outer_gain: [900, 60]
    caption: "The same noise with the faster outer loop (s + 30)^2 of tests/homotopy/motor_simulation_test.cpp."
    accuracy:
      window: 1
      quantities:
        - {label: speed, value: y2, reference: speed_ref, tolerance: 2e-3, track: {table: [[0, 0], [2, speed_ref]]}, track_until: 2}
        - {label: flux, value: sqrt(y1), reference: phi_ref, tolerance: 2e-2}
  sampled:
    simulator: sampled
    duration: 4
    plots: true
    must_arrive: true
    caption: >-
      Constant set point: the ramp as an offset of the measured states cannot stand for the
      output offset here, because omega enters L_f^2 h through the current equations.
    accuracy:
      window: 1
      quantities:
        - {label: speed, value: y2, reference: speed_ref, tolerance: 2e-3}
        - {label: flux, value: sqrt(y1), reference: phi_ref, tolerance: 2e-2}
  sampled_noisy:
    simulator: sampled
    duration: 4
    noise: {states: [i_sd, i_sq], variance: 0.005, seed: 7}
    plots: true
    caption: "Current noise 0.005 A^2 redrawn every sample (seed 7), seen by every loop."
    accuracy:
      window: 1
      quantities:
        - {label: speed, value: y2, reference: speed_ref, tolerance: 2e-3}
        - {label: flux, value: sqrt(y1), reference: phi_ref, tolerance: 2e-2}
