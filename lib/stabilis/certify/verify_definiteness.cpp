#include "stabilis/certify/verify_definiteness.hpp"

#include "stabilis/model/error.hpp"

#include <cmath>
#include <sstream>

#include "stabilis/certify/verify_internal/rational.hpp"
#include "stabilis/certify/verify_internal/rational_matrix.hpp"
#include "stabilis/certify/verify_internal/rigorous_cholesky.hpp"

namespace stabilis::certify::verify {
namespace {

void RequireSquareRationalSymmetric(const ExactMatrix& A, const char* function) {
  if (A.rows() != A.cols()) {
    throw PreconditionError(std::string(function) + ": expected a square matrix, got " +
                             std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  }
  if (!A.IsRational()) throw PreconditionError(std::string(function) + ": expected rational entries");
  if (!A.IsSymmetric())
    throw PreconditionError(std::string(function) + ": expected a symmetric matrix");
}

DefinitenessResult ExactResult(const ExactMatrix& A, bool semidefinite) {
  DefinitenessResult result;
  result.method = Method::kExact;
  std::string reason;
  const int failed =
      internal::ExactLdltFirstFailure(internal::ToRationalMatrix(A), semidefinite, &reason);
  const char* what = semidefinite ? "positive semidefinite" : "positive definite";
  if (failed < 0) {
    result.outcome = Outcome::kProven;
    result.detail =
        std::string("exact LDL': ") + what + " (" + std::to_string(A.rows()) + " pivots checked)";
  } else {
    result.outcome = Outcome::kDisproven;
    result.failed_pivot = failed;
    result.detail = std::string("exact LDL': not ") + what + ", " + reason;
  }
  return result;
}

}  // namespace

std::string MethodToString(Method method) {
  return method == Method::kExact ? "exact" : "rigorous";
}

bool StringToMethod(const std::string& text, Method* method) {
  if (text == "exact") {
    *method = Method::kExact;
  } else if (text == "rigorous") {
    *method = Method::kRigorous;
  } else {
    return false;
  }
  return true;
}

std::string OutcomeToString(Outcome outcome) {
  switch (outcome) {
    case Outcome::kProven:
      return "proven";
    case Outcome::kDisproven:
      return "refuted";
    case Outcome::kUnproven:
      break;
  }
  return "not proven";
}

GiNaC::numeric ExactFromDouble(double x) {
  if (!std::isfinite(x)) {
    std::ostringstream text;
    text << "ExactFromDouble: expected a finite number, got " << x;
    throw PreconditionError(text.str());
  }
  return internal::ToNumeric(internal::RationalFromDouble(x));
}

GiNaC::numeric ExactFromDecimal(std::string_view text, const SourcePosition& where) {
  cln::cl_RA value;
  if (!internal::RationalFromDecimal(text, &value)) {
    throw InputError(where, "expected a decimal number such as 0.25 or -1.5e-3, got \"" +
                                std::string(text) + "\"");
  }
  return internal::ToNumeric(value);
}

ExactMatrix::ExactMatrix(int rows, int cols)
    : rows_(rows), cols_(cols), data_(static_cast<std::size_t>(rows) * cols, GiNaC::numeric(0)) {}

ExactMatrix ExactMatrix::FromDouble(const Eigen::MatrixXd& m) {
  ExactMatrix e(static_cast<int>(m.rows()), static_cast<int>(m.cols()));
  for (int i = 0; i < e.rows(); ++i) {
    for (int j = 0; j < e.cols(); ++j) e(i, j) = ExactFromDouble(m(i, j));
  }
  return e;
}

ExactMatrix ExactMatrix::FromDecimal(const std::vector<std::vector<std::string>>& rows,
                                     const SourcePosition& where) {
  const int r = static_cast<int>(rows.size());
  const int c = r == 0 ? 0 : static_cast<int>(rows.front().size());
  ExactMatrix e(r, c);
  for (int i = 0; i < r; ++i) {
    if (static_cast<int>(rows[i].size()) != c) {
      throw InputError(where, "expected " + std::to_string(c) + " entries in matrix row " +
                                  std::to_string(i + 1) + ", got " +
                                  std::to_string(rows[i].size()));
    }
    for (int j = 0; j < c; ++j) e(i, j) = ExactFromDecimal(rows[i][j], where);
  }
  return e;
}

bool ExactMatrix::IsRational() const {
  for (const auto& x : data_) {
    if (!x.is_rational()) return false;
  }
  return true;
}

bool ExactMatrix::IsSymmetric() const {
  if (rows_ != cols_) return false;
  for (int i = 0; i < rows_; ++i) {
    for (int j = 0; j < i; ++j) {
      if (!((*this)(i, j) == (*this)(j, i))) return false;
    }
  }
  return true;
}

Eigen::MatrixXd ExactMatrix::ToDoubleApproximation() const {
  Eigen::MatrixXd m(rows_, cols_);
  for (int i = 0; i < rows_; ++i) {
    for (int j = 0; j < cols_; ++j) m(i, j) = (*this)(i, j).to_double();
  }
  return m;
}

DefinitenessResult ProvePositiveDefiniteExact(const ExactMatrix& A) {
  RequireSquareRationalSymmetric(A, "ProvePositiveDefiniteExact");
  return ExactResult(A, /*semidefinite=*/false);
}

DefinitenessResult ProvePositiveSemidefiniteExact(const ExactMatrix& A) {
  RequireSquareRationalSymmetric(A, "ProvePositiveSemidefiniteExact");
  return ExactResult(A, /*semidefinite=*/true);
}

DefinitenessResult ProvePositiveDefiniteRigorous(const Eigen::MatrixXd& mid,
                                                 const Eigen::MatrixXd& radius) {
  const char* function = "ProvePositiveDefiniteRigorous";
  if (mid.rows() != mid.cols() || radius.rows() != mid.rows() || radius.cols() != mid.cols()) {
    throw PreconditionError(std::string(function) +
                             ": expected a square midpoint and a radius of the same shape, got " +
                             std::to_string(mid.rows()) + "x" + std::to_string(mid.cols()) +
                             " and " + std::to_string(radius.rows()) + "x" +
                             std::to_string(radius.cols()));
  }
  DefinitenessResult result;
  result.method = Method::kRigorous;
  if (!mid.allFinite() || !radius.allFinite()) {
    result.detail = "enclosure has non-finite entries";
    return result;
  }
  if (!(mid.array() == mid.transpose().array()).all()) {
    throw PreconditionError(std::string(function) + ": expected an exactly symmetric midpoint");
  }
  if ((radius.array() < 0.0).any())
    throw PreconditionError(std::string(function) + ": expected a radius >= 0");
  // A nonsymmetric radius is allowed: the bound only needs E_ij ≥ |a_ij − m̃_ij| on both sides.
  const Eigen::MatrixXd e = radius.cwiseMax(radius.transpose());
  const internal::RigorousCholeskyOutcome proof = internal::ProveByShiftedCholesky(mid, e);
  if (proof.proven) {
    result.outcome = Outcome::kProven;
    result.lambda_min_lower_bound = proof.lambda_lower;
    result.detail = "rigorous: " + proof.detail;
    return result;
  }
  std::string witness;
  if (internal::DisproveByWitness(mid, e, &witness)) {
    result.outcome = Outcome::kDisproven;
    result.detail = "rigorous: " + witness;
    return result;
  }
  result.detail = "rigorous: not decided, " + proof.detail;
  return result;
}

}  // namespace stabilis::certify::verify
