# Induction motor of Borisevich & Schullerus, Sec. 5.2, controlled the way the paper builds it:
# an outer homotopy loop on the flux and speed, eqs. (34)-(36), that commands the stator
# currents, and inner PI current loops behind a decoupling transformation, eqs. (31)-(33).
# The plant is the same reduced fourth-order voltage model (24)-(27) with Table 1's parameters as
# problems/induction_motor.yaml (which controls it with one homotopy loop of relative degree 2).
#
# Outer model (lib/stabilis/homotopy MakeCascadeAffineModel): the states omega, phi_r with the
# currents i_sd, i_sq as its inputs (eq. (34) pairs eta_j' = u_j with the currents):
#   y1' = d(phi_r^2)/dt = -2 phi_r^2/tau_r + 2 Msr phi_r i_sd/tau_r                      (28)
#   y2' = d(omega/p)/dt = mu phi_r i_sq/p - Tm/J
# relative degrees (1, 1), decoupling matrix diag(2 Msr phi_r/tau_r, mu phi_r/p): singular at
# phi_r = 0, where the motor starts.
# Readings we chose:
#   * Outputs y1 = phi_r^2, y2 = omega/p (the order of (35)-(36); the text before (28) swaps them).
#   * (35) drops Tm/J from y2'; we keep it, so the homotopy terms contain the load and the outer
#     loop needs no integral action for a zero steady-state error (the paper's PI (37) is what
#     compensates the dropped term). The outer loop is nevertheless the paper's PI (37),
#     v_j = -c_0 H_j - k_I int H_j with c_0 = 20, k_I = 100: s^2 + 20 s + 100 = (s + 10)^2. It
#     shortens the lag behind the speed ramp (1.9 rad/s, against 2.5 = 50/c_0 for the P loop) and
#     would remove an offset from a model error; k_I = 25 (roots -1.3, -18.7) still leaves 0.7 %
#     speed error at 4 s, from its slow mode.
#   * Inner loop: nu_j = PI(i_ref_j - i_j) (33) and V = g_I(x)^-1 (nu - f_I(x)) with f_I, g_I
#     the current rows of (24): every term is cancelled, so i' = nu up to the measurement noise;
#     the paper's (31) cancels the cross-coupling only and leaves -i/tau_1 (and beta phi_r/tau_r)
#     to the PI. kp = 2000 /s, ki = 1e6 /s^2: s^2 + kp s + ki = (s + 1000)^2.
#   * input_limit: the inverter's |V_sd|, |V_sq| <= 400 V (our choice; the paper gives no
#     rating). Unlimited, the start commands 4.56 kV for a few samples; clipped at 400 V, lambda = 1
#     comes at 12.0 ms instead of 11.5 ms, the current references peak at 67 A instead of 65 A,
#     and the steady-state accuracy is unchanged. The PIs do not integrate while the voltage is
#     clipped (no windup; lib/stabilis/runtime/cascade_inner_loop.hpp).
#   * Both loops run at Ts = 1e-4 s (the paper's Simulink rates are not stated). The current
#     noise is Gaussian with variance 0.005 A^2 (sigma = 71 mA; the paper says 15 mA), drawn
#     afresh at every sample.
#   * u_max bounds the outer command, |i_ref| <= 150 A (the plain law (38) at phi_r = 1 mWb would
#     need i_sd ~ 2e3 A, so the run starts on the homotopy law). The homotopy law itself commands
#     up to 67 A at alpha = 100 (the report's tables).
#   * alpha = 100, not the paper's lambda'(0) = 1: with alpha = 1 lambda stalls at 0.0056 (the
#     load drives the speed error up at zero flux, and the kernel direction tau then moves the
#     companion eta_2 instead of lambda; so does alpha = 10: tests/homotopy_runtime/
#     sampled_simulation_test.cpp). alpha = 100 reaches
#     lambda = 1 at 12.0 ms on the sampled controller (11.5 ms without the voltage limit).
stabilis: 1
name: induction_motor_cascade
title: Induction motor with the paper's cascade, inner current PI loops and outer homotopy loop (Borisevich & Schullerus, Sec. 5.2)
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
  alpha: 100
  outer_gain: [20]
  outer_integral_gain: 100
  x0: {omega: 0, phi_r: 0.001, i_sd: 0, i_sq: 0}
  y_ref: [phi_ref^2, speed_ref]
  u_max: [150, 150]
  sample_period: 1e-4
  inner_loop:
    states: [i_sd, i_sq]
    kp: [2000, 2000]
    ki: [1e6, 1e6]
    input_limit: [400, 400]
# The experiments of `stabilis report` (lib/stabilis/homotopy/scenario_spec.hpp): Sec. 5.3's speed
# ramp 0 -> 100 rad/s in 2 s as a measured-output offset in the continuous runs and as an offset of
# the measured electrical speed omega = p * 100 rad/s in the sampled ones (the same thing here: no
# model function the outer controller evaluates depends on omega), and its current noise.
scenarios:
  plain_fl:
    controller: plain
    duration: 4
    output_offset: {y2: {table: [[0, speed_ref], [2, 0]]}}
    caption: "Speed set point ramped 0 -> 100 rad/s in 2 s (measured-output offset)."
  homotopy:
    duration: 4
    output_offset: {y2: {table: [[0, speed_ref], [2, 0]]}}
    plots: true
    must_arrive: true
    caption: "Speed set point ramped 0 -> 100 rad/s in 2 s (measured-output offset), load 2 N m, no noise."
  sampled:
    simulator: sampled
    duration: 4
    measured_state_offset: {omega: {table: [[0, p*speed_ref], [2, 0]]}}
    plots: true
    must_arrive: true
    caption: "Speed ramp as an offset of the measured omega, no noise."
    accuracy:
      window: 1
      quantities:
        - {label: speed, value: y2, reference: speed_ref, tolerance: 2e-3, track: {table: [[0, 0], [2, speed_ref]]}, track_until: 2}
        - {label: flux, value: sqrt(y1), reference: phi_ref, tolerance: 2e-2}
  sampled_noisy:
    simulator: sampled
    duration: 4
    measured_state_offset: {omega: {table: [[0, p*speed_ref], [2, 0]]}}
    noise: {states: [i_sd, i_sq], variance: 0.005, seed: 7}
    plots: true
    caption: "Current noise 0.005 A^2 redrawn every sample (seed 7), seen by every loop."
    accuracy:
      window: 1
      quantities:
        - {label: speed, value: y2, reference: speed_ref, tolerance: 2e-3, track: {table: [[0, 0], [2, speed_ref]]}, track_until: 2}
        - {label: flux, value: sqrt(y1), reference: phi_ref, tolerance: 2e-2}
