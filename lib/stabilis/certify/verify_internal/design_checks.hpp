// The checks of VerifyDesign (verify_design.hpp), by part: the document against the spec
// (consistency_checks.cpp); the linear part over the box of parameter ranges (robust_checks.cpp);
// the region's numbers, the remainder bound over Ω_c and the descent to the attracting level
// (region_checks.cpp); all over the loop as the verifier sees it (loop_under_test.cpp). Private to the verifier: include only from its .cpp files.
#pragma once

#include <ginac/ginac.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stabilis/certify/sampled_certificate.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/certify/verify_internal/ball.hpp"
#include "stabilis/certify/verify_internal/expression_tree.hpp"
#include "stabilis/certify/verify_internal/jets.hpp"
#include "stabilis/certify/verify_internal/real.hpp"
#include "stabilis/certify/verify_internal/remainder_prover.hpp"
#include "stabilis/design/controller_spec.hpp"

namespace stabilis::certify::verify::internal {

using ParameterMap = std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less>;
using RealMatrix = std::vector<std::vector<Real>>;
using BallMatrix = std::vector<std::vector<Ball>>;

// Numbers in messages: all 17 digits (what is stored) or 6 (for reading).
std::string Digits17(double x);
std::string Digits6(double x);
// The exact value of a finite double. @pre std::isfinite(x).
inline Rational Q(double x) { return Rational::FromDouble(x); }

class Checks {
 public:
  explicit Checks(VerificationReport* report) : report_(report) {}
  void Add(std::string name, Outcome outcome, std::string detail, Stage stage, std::vector<std::string> fields) {
    report_->Add(CheckResult{std::move(name), outcome, std::move(detail), stage, std::move(fields)});
  }
  // Proven when `holds`, otherwise disproven (exact decisions).
  void Fact(std::string name, bool holds, std::string detail, Stage stage, std::vector<std::string> fields) {
    Add(std::move(name), holds ? Outcome::kProven : Outcome::kDisproven, std::move(detail), stage, std::move(fields));
  }

 private:
  VerificationReport* report_;
};

// The spec's parameters (symbol → definition), and its states then inputs as the variables.
ParameterMap ParametersOf(const model::PlantSpec& spec);
std::vector<GiNaC::symbol> VariablesOf(const model::PlantSpec& spec);
// A constant expression of the spec (an operating-point value) in the verifier's arithmetic.
Real ConstantValue(const GiNaC::ex& e, const ParameterMap& parameters);

// The loop the checks are about: the spec's f as the verifier's tree, the stored point and
// gains as exact values, its own linearisation, and the A_C of the linear part.
//
// Robust mode (the spec has uncertain parameters, PlantSpec::UncertainParameters()): f_uncertain
// is f over (x, u, p) with p the uncertain parameters in spec order as variables and every other
// parameter at its definition — so a derived parameter whose definition uses an uncertain one
// compiles to an expression of that variable, its dependence kept exactly — and the box P of
// their ranges. f, lin and A_C_* stay the nominal ones (p at its value).
struct LoopUnderTest {
  ExpressionTree f;
  std::vector<Real> z_star;
  internal::PointLinearization lin;
  RealMatrix A_C_exact;  // A − BK from the verifier's A, B
  bool exact = false;    // every entry of A_C_exact is rational
  RealMatrix A_C_used;   // the exact A_C, or the stored one when that is not rational
  internal::DisturbanceBounds disturbances;

  ExpressionTree f_uncertain;                 // robust mode: n outputs over (x, u, p)
  std::vector<Ball> parameter_box;            // P: one ball per uncertain parameter, ⊇ its range
  std::vector<Real> parameter_lower, parameter_upper;  // the ranges' ends (exact when rational)
  std::vector<std::string> parameter_names;   // spec names, in spec order
  bool robust() const { return !parameter_box.empty(); }
  // The moving form (robust mode), set by CheckMovingEquilibrium once it has proven the document's
  // box: x_e(p) − x* ∈ equilibrium_shift for every p ∈ P (n balls); empty otherwise. The linear
  // part and δ̄ are then about e = x − x_e(p).
  std::vector<Ball> equilibrium_shift;
  bool moving() const { return !equilibrium_shift.empty(); }
  // The centre of the linear part's and δ̄'s enclosures: z*, or the moving form's box of z_e(p),
  // (x* + shift, u* − K·shift).
  std::vector<Ball> ZCentre(const Eigen::MatrixXd& K) const;
};

// The loop for the spec and the stored x*, u*, K, with the stored A_C standing in for the exact
// one when A, B are not rational.
LoopUnderTest MakeLoop(const model::PlantSpec& spec, const Eigen::VectorXd& x_star, const Eigen::VectorXd& u_star,
                       const Eigen::MatrixXd& K, const Eigen::MatrixXd& A_C_stored);
// f's second-order jets in every component of z at the ball values z (n + m of them): each
// output's value, ∂f/∂z and every ∂²f/∂z_a∂z_b (Taylor2's packed order), for every z in the balls.
std::vector<Taylor2<Ball>> JetsInEveryComponent(const ExpressionTree& f, const std::vector<Ball>& values);

// The remainder prover of the continuous certificate for `loop`: nominal, or over P in robust
// mode (then with the verifier's A_C(p0) for the witnesses, remainder_prover.hpp).
// @pre loop outlives the prover (it holds loop's trees by reference).
RemainderProver MakeRemainderProver(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R,
                                    double r_lo);

// --- the document against the spec (consistency_checks.cpp) ---------------------------------
// Each adds one check of Stage::kConsistency naming the fields it compared.
// plant.states / .inputs are the spec's names, in order.
void CheckNames(const model::PlantSpec& spec, const DesignClaim& claim, Checks* checks);
// x* and u* are the spec's operating point to the nearest double (trim: the held values).
void CheckOperatingPoint(const model::PlantSpec& spec, const DesignClaim& claim, const ParameterMap& parameters,
                         Checks* checks);
// K is 0 outside the stored mask; the mask is the spec's structure; K is the spec's gains.
void CheckController(const model::PlantSpec& spec, const DesignClaim& claim,
                     const std::optional<design::ControllerSpec>& controller, Checks* checks);
// limits are the spec's input bounds, rate limits and sample period.
void CheckLimits(const model::PlantSpec& spec, const DesignClaim& claim,
                 const std::optional<design::ControllerSpec>& controller, Checks* checks);
// uncertainty is the spec's.
void CheckUncertainty(const model::PlantSpec& spec, const DesignClaim& claim, Checks* checks);
// The stored residual, A, B and A_C against the verifier's own linearisation (to 1e-12 of the
// row's scale: the stored point is the spec's decimal rounded to a double).
void CheckLinearisation(const model::PlantSpec& spec, const DesignClaim& claim, const LoopUnderTest& loop,
                        Checks* checks);

// Every symmetric matrix in the symmetrised ball matrix (X + Xᵀ)/2 is ≻ 0: Rump's criterion
// (verify_definiteness.hpp) on its midpoint and radius (sampled_checks.cpp).
DefinitenessResult ProveBallMatrixPositive(const BallMatrix& X);

// --- the linear part over the parameter box (robust_checks.cpp) -------------------------------
// @pre loop->robust() and c.equilibrium. Krawczyk's test (certify/moving_equilibrium.hpp has the
// theorem) on the document's box X = x* + [lower, upper], in ball arithmetic over P, with the
// verifier's own Y: K(X) inside the interior of X proves that for every p ∈ P the closed loop
// f(x, u* − K(x − x*); p) has exactly one equilibrium in X; and the document's displacement is
// ≥ the box's largest ‖x − x*‖₂. Adds the check "moving equilibrium" (Stage::kNonlinear); when
// proven, sets loop->equilibrium_shift. Returns whether it was proven.
bool CheckMovingEquilibrium(const ClaimedCertificate& c, const Eigen::MatrixXd& K, LoopUnderTest* loop, Checks* checks);

// @pre loop.robust(). Proves, for every p in P, N(p) = −(A_C(p)ᵀR + RA_C(p) + ψR) − φR ≻ 0 with
// A_C(p) = A(p) − B(p)K and the stored ψ, R, φ, by subdividing P (method in robust_checks.cpp);
// refutes it at a vertex of a sub-box where an exact (or rigorous) test fails. Adds the one check
// "robust linear part" (Stage::kLinear) and sets out->robust_boxes. Returns whether it was proven.
bool CheckRobustLinear(const ClaimedCertificate& c, const Eigen::MatrixXd& K, const LoopUnderTest& loop,
                       const VerifyOptions& options, Checks* checks, DesignVerification* out);

// N = −(A_CᵀR + RA_C + (ψ + φ)R), A_C = J_x − J_u K, in ball arithmetic from the ball matrix J
// (n rows of n + m) and the claim's ψ, φ, R: it encloses N for every Jacobian J encloses.
BallMatrix RobustNFromJacobian(const BallMatrix& J, const Eigen::MatrixXd& K, const ClaimedCertificate& c);
// N ≻ 0 for every J in the box of J's ball entries, by Rump's criterion at each vertex of the
// entries that vary (at most 10 of them; false otherwise, or when a vertex is not proven).
bool ProveByJacobianVertices(const BallMatrix& J, const Eigen::MatrixXd& K, const ClaimedCertificate& c);
// −(dAᵀR + R dA) in ball arithmetic: the slope of N = −(A_CᵀR + RA_C + sR) along a direction in
// which A_C moves by dA.
BallMatrix LyapunovSlope(const BallMatrix& dA, const Eigen::MatrixXd& R);
// The centred (mean-value) form's vertex test over a box of q directions t (|t_k| ≤ half[k]):
// with N(t) = N_centre + Σ_k t_k ∫₀¹ D_k(s t) ds and every slope's A_C-part in dA_box[k] over the
// box (dA_centre[k] at its centre, both n × n balls), N(t) ≻ 0 on the whole box when
// N_centre + Σ_k t_k LyapunovSlope(dA_centre[k]) − E·I passes Rump's criterion at each of the 2^q
// vertices, E = Σ_k half[k] ‖|Δ_k|ᵀ|R| + |R||Δ_k|‖_F and |Δ_k| ≤ |dA_box[k] − dA_centre[k]|.
// Ball entries of N_centre or of the slopes (a spread that does not move with t) are covered as
// balls. False when an enclosure is unbounded, q = 0 or q > 16, or a vertex is not proven.
bool ProveCentredVertices(const BallMatrix& N_centre, const std::vector<BallMatrix>& dA_centre,
                          const std::vector<BallMatrix>& dA_box, const std::vector<Ball>& half, const Eigen::MatrixXd& R);

// --- the direct decrease proof (decrease_checks.cpp) --------------------------------------------
// @pre c.decrease, the linear part verified (λ bounds of R proven). Proves claim (D) of
// certify/decrease_region.hpp for the stored numbers: the exact inequalities between them, w̄
// against the prover's DisturbanceBound over Ω_c, the law within the input bounds on Ω_c
// (CheckLawWithinInputBounds), and −(J(e)ᵀR + RJ(e) + (θ + φ′)R) ≻ 0 for every e in Ω_c (θ the
// claim's Young weight) by subdividing the box around it (sub-boxes that provably miss Ω_c
// dropped; Rump's criterion on the ball enclosure of N over each sub-box, or at the vertices of its
// Jacobian's entries). Adds the checks of Stage::kRegion named "decrease: …" (and the input-bound
// checks). Without `subdivide`, or when a number, w̄ or an input bound fails, the subdivision is
// not attempted (the check says so, NOT PROVEN): the caller passes false once an earlier check has
// failed. Returns whether all held.
// The shell claim of the direct decrease proof (decrease_shell_checks.cpp): h(e) ≤ 0 on
// inner_c ≤ eᵀRe ≤ c for a loop about a fixed z* (nominal, or for every p of a robust loop's box:
// the parameters subdivided with the coordinates) or, in the moving form, about z_e(p) with the
// shift over loop.equilibrium_shift subdivided like a parameter, κ = θ + φ′, by its own subdivision
// within max_boxes.
// *detail says what was proven or why not; *boxes (when given) gets the sub-boxes examined.
bool ProveDecreaseShell(const LoopUnderTest& loop, const Eigen::MatrixXd& K, const Eigen::MatrixXd& R, double inner_c,
                        double c, double kappa, int max_boxes, std::string* detail, int* boxes = nullptr);
// *shell_boxes: the shell proof's sub-boxes, when it ran.
bool CheckDecrease(const ClaimedCertificate& c, const DesignClaim& claim, const LoopUnderTest& loop,
                   const RemainderProver& prover, const VerifyOptions& options, bool subdivide, Checks* checks,
                   std::optional<int>* shell_boxes);

// --- the region (region_checks.cpp) -----------------------------------------------------------
// η, ε, c, radius, stay_radius, ultimate_c: the inequalities between the stored numbers, in
// exact rational arithmetic. @pre ψ, λ bounds, φ, c, δ̄, η, ε and the region's numbers finite,
// ψ, λ bounds, φ, c > 0.
void CheckRegionNumbers(const ClaimedCertificate& c, Checks* checks);
// δ̄ against the verifier's enclosure over Ω_c (refuted by a witness point where it fails), the
// residual covered (over P when the prover is robust), the law within the input bounds on Ω_c.
// Sets out->residual_norm and out->delta_bar_proven.
void CheckNonlinear(const DesignClaim& claim, const ClaimedCertificate& c, const RemainderProver& prover,
                    Checks* checks, DesignVerification* out);
// u* ∓ max over {eᵀRe ≤ level} of |k_jᵀe| inside every finite input bound (the embedded
// controller clips there, which no certificate covers), one check per bounded input, named
// "the law stays within the bounds of INPUT on REGION" and naming level_field. Returns whether all held.
bool CheckLawWithinInputBounds(const DesignClaim& claim, const RemainderProver& prover, double level,
                               const std::string& region, const std::string& level_field, Checks* checks);
// The stored descent: its shape, every link with the verifier's δ̄, the finite time (set in
// *time_proven), the final radius and box, δ̄ and ε at the attracting level.
void CheckChain(const ClaimedCertificate& c, const RemainderProver& prover, Checks* checks,
                std::optional<double>* time_proven);

// --- the sampled certificate (sampled_checks.cpp) ----------------------------------------------
// @pre claim.sampled. Proves the zero-order-hold certificate at the controller's Tₛ with the
// verifier's own A, B, Φ enclosure (Arb) and hold enclosures. Returns whether it claims a region.
bool CheckSampled(const model::PlantSpec& spec, const DesignClaim& claim, const LoopUnderTest& loop, Checks* checks);
// The verifier's ζ̄ and excursion check for the design in progress (IndependentHoldBound).
HoldBoundFunction MakeIndependentHoldBound(std::shared_ptr<const LoopUnderTest> loop, const Eigen::MatrixXd& K,
                                           const Eigen::MatrixXd& R, double r_lo, double sample_period);

}  // namespace stabilis::certify::verify::internal
