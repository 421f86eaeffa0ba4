// Proofs of positive (semi)definiteness for the independent certificate verifier.
//
// The verifier (verify_certificate.hpp) reduces every claim of a stability certificate to
// "this symmetric matrix is positive (semi)definite". This file proves such statements in one of
// two ways, and never by trusting a floating-point eigenvalue:
//
//  * kExact — symmetric Gaussian elimination (LDLᵀ without pivoting) in exact rational
//    arithmetic (CLN rationals behind GiNaC::numeric). For A = Aᵀ ∈ ℚ^{n×n}:
//      A ≻ 0  ⟺  every pivot d_k > 0 (Sylvester: the leading minors are d_1···d_k);
//      A ⪰ 0  ⟺  every pivot d_k ≥ 0, and whenever d_k = 0 the rest of row k of the current
//               Schur complement is zero (a PSD matrix with a zero diagonal entry has a zero
//               row; a negative diagonal or a 2×2 block [0 b; b c], b ≠ 0, is indefinite).
//    Both directions are exact, so a failure *disproves* the property. Cost: n³/3 rational
//    operations whose sizes grow with k, hence it is used only for small n.
//
//  * kRigorous — floating-point Cholesky with a proven error bound (Rump, "Verification of
//    positive definiteness", BIT Numer. Math. 46 (2006) 433–452, Thm 2.3 style). The input is an
//    enclosure: a symmetric midpoint M̃ ∈ F^{n×n} and a radius E ≥ 0 with |A − M̃| ≤ E entrywise
//    for the (unknown) true symmetric A. The lemma implemented is:
//
//      Let Ã = fl(M̃ − c·I) (off-diagonal entries copied, so M̃ = Ã + D with
//      D = diag(m̃_ii − ã_ii)), and let the floating-point Cholesky factorisation
//      Ã ≈ G̃ᵀG̃ (inner-product form, one division per off-diagonal entry, one square root per
//      pivot) run to completion with positive pivots. Then G̃ᵀG̃ = Ã + ΔA with
//        |Δa_ij| ≤ γ_{n+1} (|G̃ᵀ||G̃|)_ij + β,   β = (n + max_k g̃_kk)·η
//      (Demmel 1989; Higham, Accuracy and Stability, Thm 10.3; β covers underflow, η = 2⁻¹⁰⁷⁴).
//      By Cauchy–Schwarz on the columns g_i of G̃, (|G̃ᵀ||G̃|)_ij ≤ ‖g_i‖‖g_j‖ and
//      ‖g_i‖² ≤ (ã_ii + β)/(1 − γ_{n+1}), so with α = γ_{n+1}/(1 − γ_{n+1}):
//        ‖ΔA‖₂ ≤ α·(tr Ã + nβ) + nβ.
//      Writing A = G̃ᵀG̃ − ΔA + D + (A − M̃) and ‖A − M̃‖₂ ≤ ρ := min(‖E‖_∞, ‖E‖_F):
//        if  min_i (m̃_ii − ã_ii) ≥ α·(tr Ã + nβ) + nβ + ρ   then   A ⪰ G̃ᵀG̃ ≻ 0.
//
//    Every quantity on the right is evaluated with upward rounding and the left with downward
//    rounding (std::nextafter after each operation, see verify_internal/directed.hpp). When the
//    factorisation fails, a witness vector x (the eigenvector of the smallest eigenvalue of M̃) is
//    tried: if a rigorous upper bound of max_{|A−M̃|≤E} xᵀAx is negative, the property is
//    disproved; otherwise it is reported as unproven. Cost: n³/3 flops plus O(n²) for the bounds,
//    O(n³) more for the witness on failure.
//
// Names follow DESIGN.md: A, R, S are matrices, n their order.
#pragma once

#include <ginac/numeric.h>

#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify::verify {

// How a statement was proven.
enum class Method {
  kExact,     // exact rational arithmetic on the stored numbers
  kRigorous,  // floating point with proven rounding-error bounds
};
// "exact" / "rigorous".
std::string MethodToString(Method method);
// Inverse of MethodToString: false (and *method unchanged) for anything else.
bool StringToMethod(const std::string& text, Method* method);

// The outcome of one attempted proof.
enum class Outcome {
  kProven,     // the property holds (mathematically, for the true data)
  kDisproven,  // the property provably fails
  kUnproven,   // rigorous floating point could not decide; never to be reported as proven
};
// "proven" / "refuted" / "not proven" (the verdicts' words, for one check).
std::string OutcomeToString(Outcome outcome);

// The exact value of a finite double (every double is a dyadic rational).
// @throws InputError when x is NaN or infinite.
GiNaC::numeric ExactFromDouble(double x);
// The exact value of a decimal literal, e.g. "0.1" → 1/10, "-2.5e-3" → −1/400.
// @throws InputError at `where` when the text is not such a literal.
GiNaC::numeric ExactFromDecimal(std::string_view text, const SourcePosition& where = {});

// A dense matrix of exact rationals (row-major), the verifier's input type for data that came
// as exact decimals (spec parameters) or as doubles converted without rounding.
class ExactMatrix {
 public:
  ExactMatrix() = default;
  // A rows × cols matrix of zeros. @pre rows, cols ≥ 0.
  ExactMatrix(int rows, int cols);
  // The exact values of the doubles in `m`. @throws InputError on NaN/Inf.
  static ExactMatrix FromDouble(const Eigen::MatrixXd& m);
  // Rows of decimal literals; all rows must have the same length. @throws InputError.
  static ExactMatrix FromDecimal(const std::vector<std::vector<std::string>>& rows,
                                 const SourcePosition& where = {});

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  const GiNaC::numeric& operator()(int i, int j) const { return data_[Index(i, j)]; }
  GiNaC::numeric& operator()(int i, int j) { return data_[Index(i, j)]; }

  // True when every entry is a rational number (not a float or complex numeric).
  bool IsRational() const;
  // Exact symmetry a_ij = a_ji.
  bool IsSymmetric() const;
  // Doubles nearest to the entries (for display and for the witness search, never for proofs).
  Eigen::MatrixXd ToDoubleApproximation() const;

 private:
  std::size_t Index(int i, int j) const { return static_cast<std::size_t>(i) * cols_ + j; }
  int rows_ = 0;
  int cols_ = 0;
  std::vector<GiNaC::numeric> data_;
};

struct DefinitenessResult {
  Outcome outcome = Outcome::kUnproven;
  Method method = Method::kExact;
  // kExact: index of the first pivot that failed (−1 if none).
  int failed_pivot = -1;
  // kRigorous and proven: a proven lower bound of λ_min(A) (≥ 0); NaN otherwise.
  double lambda_min_lower_bound = std::numeric_limits<double>::quiet_NaN();
  // One line for people: what was computed and why it proves/disproves/does not decide.
  std::string detail;

  bool proven() const { return outcome == Outcome::kProven; }
};

// A ≻ 0 by exact LDLᵀ. @throws InputError if A is not square, not rational or not symmetric.
DefinitenessResult ProvePositiveDefiniteExact(const ExactMatrix& A);
// A ⪰ 0 by exact LDLᵀ with the zero-pivot rule above. Same preconditions.
DefinitenessResult ProvePositiveSemidefiniteExact(const ExactMatrix& A);

// Every symmetric A with |A − mid| ≤ radius (entrywise) is ≻ 0, by the lemma above.
// Non-finite entries give kUnproven. @throws InputError if the shapes differ, mid is not square
// or not exactly symmetric, or radius has a negative entry.
DefinitenessResult ProvePositiveDefiniteRigorous(const Eigen::MatrixXd& mid,
                                                 const Eigen::MatrixXd& radius);

}  // namespace stabilis::certify::verify
