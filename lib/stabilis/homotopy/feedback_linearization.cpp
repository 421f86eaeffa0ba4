#include "stabilis/homotopy/feedback_linearization.hpp"

#include "stabilis/model/error.hpp"

#include <algorithm>
#include <stdexcept>

namespace stabilis::homotopy {
namespace {

// The numerator of a zero-set condition in its simplest form: functions such as cos(2 x₂) are
// replaced by temporary symbols (to_polynomial), the integer content is divided out (the zero
// set is unchanged) and the polynomial is factored over ℚ; then the functions are put back.
// Anything GiNaC cannot treat this way is returned as it is.
GiNaC::ex SimplestCondition(const GiNaC::ex& e) {
  try {
    GiNaC::exmap functions;
    const GiNaC::ex poly = e.to_polynomial(functions).expand();
    if (poly.is_zero()) return poly;
    const GiNaC::numeric content = poly.integer_content();
    return GiNaC::factor(GiNaC::normal(poly / content)).subs(functions);
  } catch (const std::exception&) {
    return e;
  }
}

GiNaC::ex Determinant(const model::ExprMatrix& M) {
  GiNaC::matrix g(static_cast<unsigned>(M.rows), static_cast<unsigned>(M.cols));
  for (int i = 0; i < M.rows; ++i) {
    for (int j = 0; j < M.cols; ++j)
      g(static_cast<unsigned>(i), static_cast<unsigned>(j)) = M(i, j);
  }
  return GiNaC::normal(g.determinant());
}

OutputDegree AnalyzeOutput(const AffineModel& model, const GiNaC::ex& h) {
  const int n = model.n(), m = model.m();
  OutputDegree out;
  out.Lf_h.push_back(GiNaC::normal(h));
  for (int k = 0; k < n; ++k) {
    const GiNaC::ex& current = out.Lf_h.back();
    std::vector<GiNaC::ex> row(static_cast<size_t>(m));
    bool any = false;
    for (int i = 0; i < m; ++i) {
      row[static_cast<size_t>(i)] = LieDerivative(current, model.g_column(i), model.x);
      any = any || !row[static_cast<size_t>(i)].is_zero();
    }
    out.Lf_h.push_back(LieDerivative(current, model.f, model.x));
    if (any) {
      out.r = k + 1;
      out.A_row = std::move(row);
      break;
    }
  }
  if (out.r == 0) return out;
  GiNaC::ex sum_of_squares = 0;
  for (const auto& entry : out.A_row) {
    if (entry.is_zero()) continue;
    const GiNaC::ex numerator = SimplestCondition(GiNaC::numer(GiNaC::normal(entry)));
    out.drop_equations.push_back(numerator);
    sum_of_squares += GiNaC::pow(numerator, 2);
  }
  out.drop_condition = out.drop_equations.size() == 1 ? out.drop_equations.front() : sum_of_squares;
  return out;
}

}  // namespace

GiNaC::ex LieDerivative(const GiNaC::ex& phi, const std::vector<GiNaC::ex>& v,
                        const std::vector<GiNaC::symbol>& x) {
  if (v.size() != x.size()) throw PreconditionError("LieDerivative: v and x differ in size");
  GiNaC::ex sum = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    if (v[k].is_zero()) continue;
    sum += phi.diff(x[k]) * v[k];
  }
  return GiNaC::normal(sum);
}

const char* FeedbackLinearizationStatusToString(FeedbackLinearizationStatus status) {
  switch (status) {
    case FeedbackLinearizationStatus::kOk:
      return "ok";
    case FeedbackLinearizationStatus::kNoRelativeDegree:
      return "no_relative_degree";
    case FeedbackLinearizationStatus::kSingularDecoupling:
      return "singular_decoupling";
  }
  return "unknown";
}

std::vector<int> FeedbackLinearization::relative_degrees() const {
  std::vector<int> r;
  for (const auto& o : outputs) r.push_back(o.r);
  return r;
}

FeedbackLinearization AnalyzeFeedbackLinearization(const AffineModel& model) {
  const int n = model.n(), m = model.m();
  if (static_cast<int>(model.h.size()) != m) {
    throw PreconditionError("AnalyzeFeedbackLinearization: needs m outputs for m inputs");
  }
  FeedbackLinearization fl;
  fl.A = model::ExprMatrix(m, m);
  fl.B.assign(static_cast<size_t>(m), GiNaC::ex(0));
  for (int j = 0; j < m; ++j) {
    OutputDegree out = AnalyzeOutput(model, model.h[static_cast<size_t>(j)]);
    if (out.r == 0) {
      fl.status = FeedbackLinearizationStatus::kNoRelativeDegree;
    } else {
      for (int i = 0; i < m; ++i) fl.A(j, i) = out.A_row[static_cast<size_t>(i)];
      fl.B[static_cast<size_t>(j)] = out.Lf_h.back();
    }
    fl.total_degree += out.r;
    fl.max_degree = std::max(fl.max_degree, out.r);
    fl.outputs.push_back(std::move(out));
  }
  fl.zero_dynamics_dimension = std::max(n - fl.total_degree, 0);
  fl.has_zero_dynamics = fl.zero_dynamics_dimension > 0;
  fl.det_A = Determinant(fl.A);
  fl.singular_condition = SimplestCondition(GiNaC::numer(fl.det_A));
  if (fl.status == FeedbackLinearizationStatus::kOk && fl.det_A.is_zero()) {
    fl.status = FeedbackLinearizationStatus::kSingularDecoupling;
  }
  return fl;
}

}  // namespace stabilis::homotopy
