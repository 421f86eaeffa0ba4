// The plain feedback-linearizing law u = A(x)⁻¹ (v − B(x)) (Borisevich & Schullerus eq. (5)),
// evaluated numerically, which turns eq. (4) into y^(r) = v (eq. (6)) where A(x) is regular.
//
// A(x) and B(x) (eqs. (3)-(4), from AnalyzeFeedbackLinearization) are compiled once into a
// model::Tape; each evaluation then costs one tape pass, an m×m Jacobi SVD (the conditioning
// monitor, O(m³)) and a column-pivoting QR solve (O(m³)). Near the singular set
// det A(x) = 0 the law is meaningless, so numerical trouble is a status, never a silent number:
//   kOk              rcond = σ_min/σ_max of A above `ill_conditioned_rcond`; u is A⁻¹(v − B)
//   kIllConditioned  rcond in (singular_rcond, ill_conditioned_rcond]; u is computed but
//                    amplifies errors by 1/rcond
//   kSingular        rcond ≤ singular_rcond or σ_min ≤ min_singular_value; u is NaN (the
//                    absolute test matters for m = 1, where rcond ≡ 1 whenever A ≠ 0)
//   kNonFinite       A(x) or B(x) is not finite at x (e.g. a model singularity); u is NaN
#pragma once

#include <string>
#include <vector>

#include "stabilis/homotopy/affine_model.hpp"
#include "stabilis/homotopy/feedback_linearization.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/tape.hpp"

namespace stabilis::homotopy {

enum class LinearizingLawStatus { kOk, kIllConditioned, kSingular, kNonFinite };
const char* LinearizingLawStatusToString(LinearizingLawStatus status);

struct LinearizingLawOptions {
  double ill_conditioned_rcond = 1e-8;  // σ_min/σ_max at or below: kIllConditioned
  double singular_rcond = 1e-14;        // σ_min/σ_max at or below: kSingular (u = NaN)
  double min_singular_value = 1e-10;    // σ_min(A) at or below (units of A): kSingular
  // True when 0 ≤ singular_rcond < ill_conditioned_rcond < 1 and min_singular_value ≥ 0;
  // else *error names the field and its value.
  bool IsValid(std::string* error) const;
};

struct LinearizingLawResult {
  LinearizingLawStatus status = LinearizingLawStatus::kOk;
  Eigen::VectorXd u;     // m, the law (5); NaN when status is kSingular or kNonFinite
  Eigen::MatrixXd A;     // m×m, A(x) (eq. (3))
  Eigen::VectorXd B;     // m, B(x) (eq. (4))
  double rcond = 0;      // σ_min(A)/σ_max(A) (0 when A = 0 or not finite)
  double sigma_min = 0;  // smallest singular value of A
};

class LinearizingLaw {
 public:
  // @throws PreconditionError if fl.status is not kOk or options are invalid.
  LinearizingLaw(const AffineModel& model, const FeedbackLinearization& fl,
                 const LinearizingLawOptions& options = {});

  // A(x), B(x) from the compiled tape. Not thread-safe (the tape's workspace is shared).
  void EvaluateAB(const Eigen::VectorXd& x, Eigen::MatrixXd* A, Eigen::VectorXd* B);
  // u = A(x)⁻¹ (v − B(x)) with its status. @pre x.size() == n, v.size() == m.
  LinearizingLawResult Evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& v);

  int n() const { return n_; }
  int m() const { return m_; }

 private:
  int n_ = 0, m_ = 0;
  LinearizingLawOptions options_;
  model::Tape tape_;            // outputs: A row-major, then B
  std::vector<double> values_;  // tape outputs
};

}  // namespace stabilis::homotopy
