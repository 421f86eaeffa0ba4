// Fault flags of the runtime controllers (lib/stabilis/runtime): a bit set, returned by every
// update() for that call and accumulated ("sticky") until clear_faults().
//
// Runtime rules (this whole folder): C++17, header-only, no heap, no exceptions, no RTTI, no
// I/O, no Eigen; every buffer is sized by template parameters. Usable on a microcontroller.
#pragma once

namespace stabilis::runtime {

enum Fault : unsigned {
  kFaultNone = 0,
  // A measurement (or reference) was NaN or ±Inf: the last valid command was held.
  kFaultNonFiniteInput = 1u << 0,
  // The computed command was not finite (e.g. huge finite measurements overflowing the gain
  // product): the last valid command was held.
  kFaultNonFiniteCommand = 1u << 1,
  // At least one output was clipped to its magnitude limits.
  kFaultSaturated = 1u << 2,
  // At least one output was clipped by its rate limit.
  kFaultRateLimited = 1u << 3,
  // A matrix the law must invert was (numerically) rank deficient: see the law's documentation
  // for what it commanded instead.
  kFaultSingular = 1u << 4,
  // The parameters failed their own check (valid() == false): the command is the held one.
  kFaultBadParameters = 1u << 5,
  // The homotopy parameter λ fell back below 0 (runtime/homotopy_controller.hpp): the
  // continuation curve returned to λ = 0 (Borisevich & Schullerus, Theorem 1 claim 2 fails
  // there); λ is held at 0.
  kFaultHomotopyReturned = 1u << 6,
  // The homotopy controller has made max_switches mode changes: it no longer starts a landing
  // (it stays on the homotopy law until reset()), as the continuous simulator stops its run.
  kFaultTooManySwitches = 1u << 7,
  // The homotopy controller is seeking λ = 1 while the plant rests away from the set point
  // (rule 6 of homotopy/homotopy_simulation.hpp): λ will not reach 1; a supervisor's call.
  kFaultNeverArrives = 1u << 8,
  // A command exceeded its magnitude limit u_max and was sent as computed: a law that does not
  // clip (the homotopy law of runtime/homotopy_controller.hpp, whose continuation clipping would
  // break) asked for more than the actuator's bound, so the loop is no longer the designed one.
  // Which inputs: the controller's over_limit_inputs(). A supervisor's call.
  kFaultOverLimit = 1u << 9,
  // A sampled controller was called with an elapsed time other than its sample_period (beyond
  // the tolerance of the call): the sampled certificate holds only at that period, so the call
  // was refused and the last command held (StateFeedback::update with `elapsed`).
  kFaultWrongPeriod = 1u << 10,
};

// Per-input status masks (StateFeedback::saturated_inputs(), HomotopyController::
// over_limit_inputs()): bit i for input i; inputs from 31 on share bit 31.
inline constexpr unsigned InputBit(int i) { return 1u << (i < 31 ? i : 31); }

// Faults that mean the command is not the law's output (as opposed to a clipped one).
inline constexpr unsigned kFaultCommandHeld =
    kFaultNonFiniteInput | kFaultNonFiniteCommand | kFaultBadParameters | kFaultWrongPeriod;

}  // namespace stabilis::runtime
