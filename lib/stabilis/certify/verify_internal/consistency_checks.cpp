#include "stabilis/certify/verify_internal/design_checks.hpp"

#include <cmath>
#include <functional>
#include <limits>

namespace stabilis::certify::verify::internal {
namespace {

constexpr double kNoLimit = std::numeric_limits<double>::infinity();
// Stored A, B, A_C and residual against the verifier's values: the spec's operating point is a
// decimal and the document holds its nearest double, so the two linearisations differ by the
// Hessian times that rounding (≈ 1e-16 relative); anything beyond 1e-12 of the row's scale is a
// different matrix.
constexpr double kAgreement = 1e-12;

double Ulp(double x) {
  const double a = std::fabs(x);
  return std::nextafter(a, kNoLimit) - a;
}

// |stored − exact| ≤ tolerance, proven in ball arithmetic.
// |stored − exact| ≤ tolerance: proven when it holds for the whole ball, refuted when it fails for
// the whole ball (or stored is not finite), otherwise not proven.
Outcome Agreement(double stored, const Real& exact, double tolerance) {
  if (!std::isfinite(stored)) return Outcome::kDisproven;
  const Ball difference = Abs(Ball(stored) - exact.ball());
  if (DefinitelyLessEqual(difference, Ball(tolerance))) return Outcome::kProven;
  if (DefinitelyLess(Ball(tolerance), difference)) return Outcome::kDisproven;
  return Outcome::kUnproven;
}

// The worst of several entries' outcomes, with the first entry that gave it.
struct WorstEntry {
  Outcome outcome = Outcome::kProven;
  std::string detail;
  void Take(Outcome o, const std::function<std::string()>& describe) {
    if (o == Outcome::kProven || outcome == Outcome::kDisproven) return;
    if (o == Outcome::kDisproven || outcome == Outcome::kProven) outcome = o, detail = describe();
  }
};

// "A_C(x1, x3)": an entry named by the spec's state and input names (column index ≥ n: an input).
std::string NamedEntry(const std::string& matrix, const DesignClaim& claim, int i, int j) {
  const std::size_t n = claim.states.size();
  const std::string& column = static_cast<std::size_t>(j) < n ? claim.states[static_cast<std::size_t>(j)]
                                                              : claim.inputs[static_cast<std::size_t>(j) - n];
  return matrix + "(" + claim.states[static_cast<std::size_t>(i)] + ", " + column + ")";
}

}  // namespace

void CheckNames(const model::PlantSpec& spec, const DesignClaim& claim, Checks* checks) {
  bool same = true;
  std::string detail = "the spec's state and input names, in order";
  for (int k = 0; k < spec.n(); ++k) {
    if (claim.states[static_cast<std::size_t>(k)] != spec.states[static_cast<std::size_t>(k)].name) {
      same = false;
      detail = "state " + std::to_string(k + 1) + " is '" + claim.states[static_cast<std::size_t>(k)] +
               "' in the design, '" + spec.states[static_cast<std::size_t>(k)].name + "' in the spec";
    }
  }
  for (int j = 0; j < spec.m(); ++j) {
    if (claim.inputs[static_cast<std::size_t>(j)] != spec.inputs[static_cast<std::size_t>(j)].name) {
      same = false;
      detail = "input " + std::to_string(j + 1) + " is '" + claim.inputs[static_cast<std::size_t>(j)] +
               "' in the design, '" + spec.inputs[static_cast<std::size_t>(j)].name + "' in the spec";
    }
  }
  checks->Fact("plant names", same, detail, Stage::kConsistency, {"plant.states", "plant.inputs"});
}

void CheckOperatingPoint(const model::PlantSpec& spec, const DesignClaim& claim, const ParameterMap& parameters,
                         Checks* checks) {
  const model::OperatingPointSpec& op = spec.operating_point;
  auto compare = [&](const std::vector<GiNaC::ex>& values, const std::vector<bool>& free, const Eigen::VectorXd& stored,
                     const std::vector<std::string>& names, const std::string& field) {
    WorstEntry worst;
    int fixed = 0;
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (k < free.size() && free[k]) continue;
      ++fixed;
      const Real spec_value = ConstantValue(values[k], parameters);
      const double s = stored(static_cast<Eigen::Index>(k));
      worst.Take(Agreement(s, spec_value, Ulp(s)), [&] {
        return names[k] + " = " + Digits17(s) + " in the design, " + spec_value.ball().ToString() + " in the spec";
      });
    }
    const std::string what = field == "operating_point.x" ? "x*" : "u*";
    checks->Add(what + " is the spec's operating point", worst.outcome,
                worst.outcome == Outcome::kProven
                    ? std::to_string(fixed) + " given value(s) match to the nearest double" +
                          (fixed < static_cast<int>(values.size()) ? "; the others are trimmed" : "")
                    : worst.detail,
                Stage::kConsistency, {field});
  };
  std::vector<std::string> x_names, u_names;
  for (const auto& s : spec.states) x_names.push_back(s.name);
  for (const auto& s : spec.inputs) u_names.push_back(s.name);
  compare(op.x, op.x_free, claim.x_star, x_names, "operating_point.x");
  compare(op.u, op.u_free, claim.u_star, u_names, "operating_point.u");
}

void CheckController(const model::PlantSpec& spec, const DesignClaim& claim,
                     const std::optional<design::ControllerSpec>& controller, Checks* checks) {
  const int n = spec.n(), m = spec.m();
  // K respects the stored mask, and the mask is the spec's where the spec gives it.
  bool respects = claim.mask.size() == static_cast<std::size_t>(m);
  std::string detail = respects ? "every entry of K outside controller.mask is 0" : "controller.mask is not m x n";
  for (int j = 0; respects && j < m; ++j) {
    if (claim.mask[static_cast<std::size_t>(j)].size() != static_cast<std::size_t>(n)) {
      respects = false;
      detail = "controller.mask is not m x n";
      break;
    }
    for (int k = 0; k < n; ++k) {
      if (!claim.mask[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)] && claim.K(j, k) != 0) {
        respects = false;
        detail = "K(" + claim.inputs[static_cast<std::size_t>(j)] + ", " + claim.states[static_cast<std::size_t>(k)] +
                 ") = " + Digits17(claim.K(j, k)) + " lies outside the mask";
      }
    }
  }
  checks->Fact("K obeys the mask", respects, detail, Stage::kConsistency, {"controller.K", "controller.mask"});
  if (!controller) return;
  if (controller->structure != design::StructureKind::kAuto && respects) {
    const design::GainMask expected =
        controller->structure == design::StructureKind::kMask ? controller->mask : design::FullMask(m, n);
    bool same = expected.rows() == m && expected.cols() == n;
    for (int j = 0; same && j < m; ++j)
      for (int k = 0; k < n; ++k) same = same && expected(j, k) == claim.mask[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
    checks->Fact("mask is the spec's structure", same,
                 same ? "controller.structure " + design::StructureKindToString(controller->structure)
                      : "controller.mask differs from the spec's controller.structure",
                 Stage::kConsistency, {"controller.mask"});
  }
  if (controller->mode == design::DesignMode::kGains && controller->gains.rows() == m &&
      controller->gains.cols() == n && claim.mode == "gains") {
    std::string mismatch;
    for (int j = 0; mismatch.empty() && j < m; ++j) {
      for (int k = 0; k < n; ++k) {
        if (claim.K(j, k) != controller->gains(j, k)) {
          mismatch = "K(" + claim.inputs[static_cast<std::size_t>(j)] + ", " +
                     claim.states[static_cast<std::size_t>(k)] + ") = " + Digits17(claim.K(j, k)) + " but the spec gives " +
                     Digits17(controller->gains(j, k));
          break;
        }
      }
    }
    checks->Fact("K is the spec's gains", mismatch.empty(),
                 mismatch.empty() ? "controller.gains of the spec, entry by entry" : mismatch, Stage::kConsistency,
                 {"controller.K"});
  }
}

void CheckLimits(const model::PlantSpec& spec, const DesignClaim& claim,
                 const std::optional<design::ControllerSpec>& controller, Checks* checks) {
  const int m = spec.m();
  if (!claim.has_limits) {
    bool unlimited = true;
    for (const auto& input : spec.inputs) unlimited = unlimited && !input.bounds;
    checks->Fact("limits are the spec's", unlimited,
                 unlimited ? "no limits section, and the spec bounds no input"
                           : "the design has no limits section but the spec bounds an input",
                 Stage::kConsistency, {"limits"});
    return;
  }
  std::string mismatch;
  std::vector<std::string> fields;
  for (int j = 0; j < m && mismatch.empty(); ++j) {
    const auto& b = spec.inputs[static_cast<std::size_t>(j)].bounds;
    const double lo = b ? b->lower : -kNoLimit, hi = b ? b->upper : kNoLimit;
    const std::string& name = spec.inputs[static_cast<std::size_t>(j)].name;
    if (claim.u_min(j) != lo) mismatch = "u_min of " + name + " is " + Digits17(claim.u_min(j)) + ", the spec's " + Digits17(lo), fields = {"limits.u_min"};
    else if (claim.u_max(j) != hi) mismatch = "u_max of " + name + " is " + Digits17(claim.u_max(j)) + ", the spec's " + Digits17(hi), fields = {"limits.u_max"};
    const double rate = controller && controller->rate_limits.size() == m ? controller->rate_limits(j) : kNoLimit;
    if (mismatch.empty() && claim.rate_limit(j) != rate) {
      mismatch = "rate_limit of " + name + " is " + Digits17(claim.rate_limit(j)) + ", the spec's " + Digits17(rate);
      fields = {"limits.rate_limit"};
    }
  }
  const double ts = controller ? controller->sample_period : 0.0;
  if (mismatch.empty() && claim.sample_period != ts) {
    mismatch = "sample_period is " + Digits17(claim.sample_period) + " s, the spec's " + Digits17(ts) + " s";
    fields = {"limits.sample_period"};
  }
  if (mismatch.empty()) fields = {"limits.u_min", "limits.u_max", "limits.rate_limit", "limits.sample_period"};
  checks->Fact("limits are the spec's", mismatch.empty(),
               mismatch.empty() ? "input bounds, rate limits and sample period as in the spec" : mismatch,
               Stage::kConsistency, fields);
}

void CheckUncertainty(const model::PlantSpec& spec, const DesignClaim& claim, Checks* checks) {
  const model::UncertaintySpec& u = spec.uncertainty;
  if (!claim.has_uncertainty) {
    checks->Add("uncertainty is the spec's", Outcome::kUnproven,
                "the design has no uncertainty section (written by an older Stabilis): design it again",
                Stage::kConsistency, {"uncertainty"});
    return;
  }
  std::string mismatch;
  if (claim.input_norm != u.input_norm || claim.input != u.input_components) {
    mismatch = "input bound " + Digits17(claim.input_norm) + " in the design, " + Digits17(u.input_norm) + " in the spec";
  } else if (claim.state_norm != u.state_norm || claim.state != u.state_components) {
    mismatch = "state bound " + Digits17(claim.state_norm) + " in the design, " + Digits17(u.state_norm) + " in the spec";
  }
  checks->Fact("uncertainty is the spec's", mismatch.empty(),
               mismatch.empty() ? "input bound " + Digits6(u.input_norm) + ", state bound " + Digits6(u.state_norm) +
                                      " (the verifier bounds delta with the spec's values)"
                                : mismatch,
               Stage::kConsistency, {"uncertainty"});
}

// The stored residual, A, B and A_C against the verifier's own linearisation.
void CheckLinearisation(const model::PlantSpec& spec, const DesignClaim& claim, const LoopUnderTest& loop,
                        Checks* checks) {
  const int n = spec.n(), m = spec.m();
  std::vector<double> scale(static_cast<std::size_t>(n), 0.0);  // Σ_k |J_ik| |z*_k| + |f_i(z*)|
  for (int i = 0; i < n; ++i) {
    double s = loop.lin.f0[static_cast<std::size_t>(i)].ball().MagnitudeUpper();
    for (int k = 0; k < n + m; ++k) {
      s += loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].ball().MagnitudeUpper() *
           loop.z_star[static_cast<std::size_t>(k)].ball().MagnitudeUpper();
    }
    scale[static_cast<std::size_t>(i)] = s;
  }
  if (claim.residual) {
    WorstEntry worst;
    for (int i = 0; i < n; ++i) {
      const Real& f0 = loop.lin.f0[static_cast<std::size_t>(i)];
      const double stored = (*claim.residual)(i);
      worst.Take(Agreement(stored, f0, kAgreement * scale[static_cast<std::size_t>(i)] + Ulp(stored)), [&] {
        return "f_" + claim.states[static_cast<std::size_t>(i)] + "(x*, u*) = " + f0.ball().ToString() + ", stored " +
               Digits17(stored);
      });
    }
    checks->Add("operating_point.residual is f(x*, u*)", worst.outcome,
                worst.outcome == Outcome::kProven ? "within 1e-12 of the scale of f's terms" : worst.detail,
                Stage::kConsistency, {"operating_point.residual", "operating_point.x", "operating_point.u"});
  }
  auto row_scale = [&](int i, int from, int to) {
    double s = 0;
    for (int k = from; k < to; ++k)
      s = std::max(s, loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].ball().MagnitudeUpper());
    return s;
  };
  auto compare = [&](const Eigen::MatrixXd& stored, int offset, int cols, const std::string& field, const std::string& what) {
    WorstEntry worst;
    for (int i = 0; i < n; ++i) {
      const double tol = kAgreement * row_scale(i, offset, offset + cols);
      for (int k = 0; k < cols; ++k) {
        const Real& exact = loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(offset + k)];
        worst.Take(Agreement(stored(i, k), exact, tol + Ulp(stored(i, k))), [&] {
          return NamedEntry(what, claim, i, offset + k) + " = " + Digits17(stored(i, k)) + ", the verifier's " +
                 exact.ball().ToString();
        });
      }
    }
    checks->Add(field + " is the spec's Jacobian", worst.outcome,
                worst.outcome == Outcome::kProven ? "differentiated by the verifier at (x*, u*), agrees to 1e-12"
                                                  : worst.detail,
                Stage::kConsistency, {field, "operating_point.x", "operating_point.u"});
  };
  compare(claim.A, 0, n, "linearization.A", "A");
  compare(claim.B, n, m, "linearization.B", "B");
  // A_C = A − BK: tolerance from |A| + |B||K|.
  WorstEntry worst;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      double s = loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].ball().MagnitudeUpper();
      for (int j = 0; j < m; ++j) {
        s += loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(n + j)].ball().MagnitudeUpper() *
             std::fabs(claim.K(j, k));
      }
      const double stored = claim.A_C(i, k);
      const Real& exact = loop.A_C_exact[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
      worst.Take(Agreement(stored, exact, kAgreement * s + Ulp(stored)), [&] {
        return NamedEntry("A_C", claim, i, k) + " = " + Digits17(stored) + ", but A - BK = " + exact.ball().ToString();
      });
    }
  }
  checks->Add("closed_loop.A_C is A - BK", worst.outcome,
              worst.outcome == Outcome::kProven
                  ? std::string("agrees with the verifier's A - BK") +
                        (loop.exact ? " (exact rationals)" : " (balls: A or B is not rational)")
                  : worst.detail,
              Stage::kConsistency, {"closed_loop.A_C", "controller.K"});
}

}  // namespace stabilis::certify::verify::internal
