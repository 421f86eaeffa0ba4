#include "stabilis/homotopy/linearizing_law.hpp"

#include "stabilis/model/error.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace stabilis::homotopy {

const char* LinearizingLawStatusToString(LinearizingLawStatus status) {
  switch (status) {
    case LinearizingLawStatus::kOk:
      return "ok";
    case LinearizingLawStatus::kIllConditioned:
      return "ill_conditioned";
    case LinearizingLawStatus::kSingular:
      return "singular";
    case LinearizingLawStatus::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

bool LinearizingLawOptions::IsValid(std::string* error) const {
  if (!(singular_rcond >= 0 && singular_rcond < ill_conditioned_rcond &&
        ill_conditioned_rcond < 1)) {
    if (error) {
      *error = "LinearizingLawOptions: need 0 <= singular_rcond (" +
               std::to_string(singular_rcond) + ") < ill_conditioned_rcond (" +
               std::to_string(ill_conditioned_rcond) + ") < 1";
    }
    return false;
  }
  if (!(min_singular_value >= 0)) {
    if (error) {
      *error = "LinearizingLawOptions: min_singular_value = " + std::to_string(min_singular_value) +
               " must be >= 0";
    }
    return false;
  }
  return true;
}

LinearizingLaw::LinearizingLaw(const AffineModel& model, const FeedbackLinearization& fl,
                               const LinearizingLawOptions& options)
    : n_(model.n()), m_(model.m()), options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("LinearizingLaw: " + error);
  if (fl.status != FeedbackLinearizationStatus::kOk) {
    throw PreconditionError(std::string("LinearizingLaw: feedback linearization status is ") +
                                FeedbackLinearizationStatusToString(fl.status));
  }
  std::vector<GiNaC::ex> outputs = fl.A.entries;  // row-major
  outputs.insert(outputs.end(), fl.B.begin(), fl.B.end());
  tape_ = model::Tape::Compile(outputs, model.x);
  values_.assign(outputs.size(), 0.0);
}

void LinearizingLaw::EvaluateAB(const Eigen::VectorXd& x, Eigen::MatrixXd* A, Eigen::VectorXd* B) {
  tape_.Evaluate(x.data(), values_.data());
  A->resize(m_, m_);
  B->resize(m_);
  for (int j = 0; j < m_; ++j) {
    for (int i = 0; i < m_; ++i) (*A)(j, i) = values_[static_cast<size_t>(j * m_ + i)];
    (*B)(j) = values_[static_cast<size_t>(m_ * m_ + j)];
  }
}

LinearizingLawResult LinearizingLaw::Evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& v) {
  LinearizingLawResult r;
  EvaluateAB(x, &r.A, &r.B);
  r.u = Eigen::VectorXd::Constant(m_, std::numeric_limits<double>::quiet_NaN());
  if (!r.A.allFinite() || !r.B.allFinite()) {
    r.status = LinearizingLawStatus::kNonFinite;
    return r;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(r.A);
  const Eigen::VectorXd& s = svd.singularValues();
  r.sigma_min = s(m_ - 1);
  r.rcond = s(0) > 0 ? s(m_ - 1) / s(0) : 0.0;
  if (r.rcond <= options_.singular_rcond || r.sigma_min <= options_.min_singular_value) {
    r.status = LinearizingLawStatus::kSingular;
    return r;
  }
  r.status = r.rcond <= options_.ill_conditioned_rcond ? LinearizingLawStatus::kIllConditioned
                                                       : LinearizingLawStatus::kOk;
  r.u = r.A.colPivHouseholderQr().solve(v - r.B);
  return r;
}

}  // namespace stabilis::homotopy
