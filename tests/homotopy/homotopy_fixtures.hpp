// Shared helpers of the homotopy tests: the three problems of Borisevich & Schullerus, exact
// comparisons of expressions, and Table 1's parameters as exact rationals.
#pragma once

#include <ginac/ginac.h>
#include <gtest/gtest.h>

#include <string>

#include "stabilis/homotopy/affine_model.hpp"
#include "stabilis/homotopy/feedback_linearization.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy::testing {

inline std::string ProblemPath(const std::string& name) {
  return std::string(STABILIS_SOURCE_DIR) + "/problems/" + name + ".yaml";
}

struct Problem {
  model::PlantSpec spec;
  AffineModel model;
  FeedbackLinearization fl;
};

inline Problem LoadProblem(const std::string& name) {
  Problem p;
  p.spec = model::ReadPlantSpec(ProblemPath(name));
  p.model = MakeAffineModel(p.spec);
  p.fl = AnalyzeFeedbackLinearization(p.model);
  return p;
}

inline Problem FromText(const std::string& text) {
  Problem p;
  p.spec = model::ParsePlantSpec(text, "test.yaml");
  p.model = MakeAffineModel(p.spec);
  p.fl = AnalyzeFeedbackLinearization(p.model);
  return p;
}

// a ≡ b after normal(): the exact comparison every symbolic test uses.
inline ::testing::AssertionResult SameExpression(const GiNaC::ex& a, const GiNaC::ex& b) {
  const GiNaC::ex d = GiNaC::normal(a - b);
  if (d.is_zero()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "expressions differ:\n  " << a << "\n  " << b << "\n  difference " << d;
}

// e is a non-zero rational multiple of c (the same zero set, up to a constant).
inline ::testing::AssertionResult ProportionalTo(const GiNaC::ex& e, const GiNaC::ex& c) {
  const GiNaC::ex q = GiNaC::normal(e / c);
  if (GiNaC::is_a<GiNaC::numeric>(q) && !q.is_zero()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << e << " is not a constant multiple of " << c << " (ratio " << q << ")";
}

inline GiNaC::ex Rat(long numerator, long denominator = 1) {
  return GiNaC::numeric(numerator, denominator);
}

// Table 1 and eq. (25), exact.
struct MotorParameters {
  GiNaC::ex Msr = Rat(175, 1000), Rs = Rat(12, 10), Rr = Rat(873, 1000), Ls = Rat(195, 1000),
            Lr = Rat(195, 1000), J = Rat(13, 1000), p = 2, Tm = 2;
  GiNaC::ex tau_r = Lr / Rr;
  GiNaC::ex mu = p * p * Msr / (J * Lr);
  GiNaC::ex L1 = Ls - Msr * Msr / Lr;
  GiNaC::ex beta = Msr / (Lr * L1);
  GiNaC::ex R1 = Rs + Msr * Msr / (Lr * Lr) * Rr;
  GiNaC::ex tau_1 = L1 / R1;
};

}  // namespace stabilis::homotopy::testing
