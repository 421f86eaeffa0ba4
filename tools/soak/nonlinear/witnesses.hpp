// Witnesses that a certificate of a nonlinear closed loop is false, found by search in doubles and
// established in exact or kDigits-digit arithmetic (exact_plant.hpp) or by a confirmed trajectory
// — never by the verifier's code.
//
// The loop (DESIGN.md, certify/region.hpp): e = x − x*, u = u* − K e + d_u, ẋ = f(x, u) + d_x with
// admissible disturbances (‖d‖₂ ≤ bound, or |d_j| ≤ bound_j per channel), so
//   ė = A_C e + δ(e, d),   δ(e, d) = f(x* + e, u* − K e + d_u) + d_x − A_C e.
// A certificate stores R, ψ, λ bounds, φ and, on Ω_c = {eᵀRe ≤ c}, δ̄ ≥ sup ‖δ‖. Which A_C the
// split refers to is a reading: the stored closed_loop.A_C, or the true A − BK at the stored x*,
// u*, K (they differ by the designer's rounding). A witness here must refute the claim in both
// readings, so that no true statement is ever called false.
//
//  * δ̄ witness: e with eᵀRe ≤ c exactly and admissible constant d (checked exactly) with
//    ‖δ(e, d)‖² > δ̄² in both readings at kDigits digits.
//  * linear witness: a vector v with vᵀ(R − r_lo I)v < 0, vᵀ(r_hi I − R)v < 0, vᵀS′v ≤ 0 or
//    vᵀ(S′ − φR)v < 0, S′ = −(A_CᵀR + RA_C + ψR), exact on the stored doubles (in every reading).
//  * trajectory witness: a start e(0) ∈ Ω_c (exactly) and an admissible constant d whose RK4
//    trajectory (fixed step h, and again with h/2; the two must agree to a fraction of the margin)
//    is outside a claimed level at a claimed time, or leaves a claimed invariant set.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "nonlinear/exact_plant.hpp"
#include "nonlinear/random_plant.hpp"

#include "stabilis/linalg/dense.hpp"

namespace stabilis::soak {

// The disturbance bounds of the spec: the decimals as exact rationals and as doubles.
struct DisturbanceSet {
  bool input_per_channel = false, state_per_channel = false;
  numeric input_norm = 0, state_norm = 0;
  ExactVector input, state;  // per channel (empty: a norm bound)
  double input_norm_d = 0, state_norm_d = 0;
  std::vector<double> input_d, state_d;
};
DisturbanceSet DisturbancesOf(const RandomPlant& plant);

// The closed loop of an honest design document: its stored x*, u*, K, A_C, and the true A − BK.
struct Loop {
  const RandomPlant* plant = nullptr;
  const PrecisePlant* precise = nullptr;
  Eigen::VectorXd x_star, u_star;
  Eigen::MatrixXd K, A_C;
  ExactMatrix A_C_stored, A_C_true;
  bool true_rational = false;  // A − BK is an exact rational matrix
  DisturbanceSet disturbances;
  double rate = 1;  // max |λ(A_C)|, the time scale of trajectories
};
Loop MakeLoop(const RandomPlant& plant, const PrecisePlant& precise, const Eigen::VectorXd& x_star,
              const Eigen::VectorXd& u_star, const Eigen::MatrixXd& K, const Eigen::MatrixXd& A_C);

// eᵀRe ≤ c exactly.
bool InsideExactly(const Eigen::MatrixXd& R, const Eigen::VectorXd& e, double c);

struct DeltaWitness {
  Eigen::VectorXd e, d_u, d_x;
  double norm = 0;  // ‖δ‖ (double, stored reading)
  std::string Describe() const;
};
// Searches Ω_c for a point where ‖δ‖ > bound and establishes it (nullopt: none established).
std::optional<DeltaWitness> FindDeltaAbove(const Loop& loop, const Eigen::MatrixXd& R, double c,
                                           double bound, Random& random);

// The linear numbers a certificate states (doubles as stored).
struct LinearNumbers {
  double psi = 0, r_lo = 0, r_hi = 0, phi = 0;
};
// The statement the witness refutes ("lambda_min(R) < r_lo", ...) or empty when none is found.
std::string RefuteLinear(const Loop& loop, const Eigen::MatrixXd& R, const LinearNumbers& claim);

// Trajectory witnesses. `level`, `time` as claimed; starts drawn inside Ω_c (exactly).
struct TrajectoryWitness {
  Eigen::VectorXd e0, d_u, d_x;
  double time = 0, value = 0;  // L(time) (or max L) on the confirming run
  std::string Describe() const;
};
// A start in Ω_c whose trajectory has eᵀRe > level at t = time.
std::optional<TrajectoryWitness> FindOutsideAt(const Loop& loop, const Eigen::MatrixXd& R, double c,
                                               double level, double time, Random& random);
// A start in Ω_c whose trajectory leaves Ω_c (eᵀRe > c at some t).
std::optional<TrajectoryWitness> FindLeaving(const Loop& loop, const Eigen::MatrixXd& R, double c,
                                             Random& random);

}  // namespace stabilis::soak
