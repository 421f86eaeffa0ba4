#include "stabilis/certify/verify_design.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "stabilis/certify/verify_internal/ball.hpp"
#include "stabilis/certify/verify_internal/expression_tree.hpp"
#include "stabilis/certify/verify_internal/real.hpp"
#include "stabilis/certify/verify_internal/remainder_prover.hpp"
#include "stabilis/design/controller_spec.hpp"

namespace stabilis::certify::verify {
namespace {

using internal::Ball;
using internal::ExpressionTree;
using internal::Rational;
using internal::Real;
using internal::RemainderProver;
using ParameterMap = std::map<GiNaC::ex, GiNaC::ex, GiNaC::ex_is_less>;
using RealMatrix = std::vector<std::vector<Real>>;

constexpr double kNoLimit = std::numeric_limits<double>::infinity();
// Stored A, B, A_C and residual against the verifier's values: the spec's operating point is a
// decimal and the document holds its nearest double, so the two linearisations differ by the
// Hessian times that rounding (≈ 1e-16 relative); anything beyond 1e-12 of the row's scale is a
// different matrix.
constexpr double kAgreement = 1e-12;
// Levels of a stored chain the verifier checks at most (each costs one enclosure of δ̄).
constexpr std::size_t kMaxChain = 4096;

std::string Digits17(double x) {
  std::ostringstream text;
  text.precision(17);
  text << x;
  return text.str();
}

std::string Digits6(double x) {
  std::ostringstream text;
  text.precision(6);
  text << x;
  return text.str();
}

Rational Q(double x) { return Rational::FromDouble(x); }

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

ParameterMap ParametersOf(const model::PlantSpec& spec) {
  ParameterMap parameters;
  for (const model::Parameter& p : spec.parameters) parameters[p.symbol] = p.definition;
  return parameters;
}

std::vector<GiNaC::symbol> VariablesOf(const model::PlantSpec& spec) {
  std::vector<GiNaC::symbol> v;
  for (const auto& s : spec.states) v.push_back(s.symbol);
  for (const auto& s : spec.inputs) v.push_back(s.symbol);
  return v;
}

Real ConstantValue(const GiNaC::ex& e, const ParameterMap& parameters) {
  const ExpressionTree tree = ExpressionTree::Compile({e}, {}, parameters);
  return tree.Evaluate<Real>({}, Real(Rational()))[0];
}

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

GiNaC::numeric ToNumeric(const Rational& q) { return GiNaC::numeric(q.ToString().c_str()); }

// The loop the checks are about: the spec's f as the verifier's tree, the stored point and
// gains as exact values, its own linearisation, and the A_C of the linear part.
struct LoopUnderTest {
  ExpressionTree f;
  std::vector<Real> z_star;
  internal::PointLinearization lin;
  RealMatrix A_C_exact;  // A − BK from the verifier's A, B
  bool exact = false;    // every entry of A_C_exact is rational
  RealMatrix A_C_used;   // the exact A_C, or the stored one when that is not rational
  internal::DisturbanceBounds disturbances;
};

LoopUnderTest MakeLoop(const model::PlantSpec& spec, const Eigen::VectorXd& x_star, const Eigen::VectorXd& u_star,
                       const Eigen::MatrixXd& K, const Eigen::MatrixXd& A_C_stored) {
  const int n = spec.n(), m = spec.m();
  LoopUnderTest loop{ExpressionTree::Compile(spec.dynamics, VariablesOf(spec), ParametersOf(spec)), {}, {}, {}, false,
                     {}, {}};
  for (int k = 0; k < n; ++k) loop.z_star.emplace_back(Q(x_star(k)));
  for (int j = 0; j < m; ++j) loop.z_star.emplace_back(Q(u_star(j)));
  loop.lin = internal::LinearizeAt(loop.f, loop.z_star);
  loop.exact = true;
  for (int i = 0; i < n; ++i) {
    std::vector<Real> row;
    for (int k = 0; k < n; ++k) {
      Real value = loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
      for (int j = 0; j < m; ++j) {
        if (K(j, k) != 0) value = value - loop.lin.J[static_cast<std::size_t>(i)][static_cast<std::size_t>(n + j)] * Real(Q(K(j, k)));
      }
      loop.exact = loop.exact && value.IsExact();
      row.push_back(std::move(value));
    }
    loop.A_C_exact.push_back(std::move(row));
  }
  if (loop.exact) {
    loop.A_C_used = loop.A_C_exact;
  } else {
    for (int i = 0; i < n; ++i) {
      std::vector<Real> row;
      for (int k = 0; k < n; ++k) row.emplace_back(Q(A_C_stored(i, k)));
      loop.A_C_used.push_back(std::move(row));
    }
  }
  const model::UncertaintySpec& u = spec.uncertainty;
  loop.disturbances = {u.input_norm, u.state_norm, u.input_components, u.state_components};
  return loop;
}

// --- consistency ------------------------------------------------------------------------------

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

// --- region -----------------------------------------------------------------------------------

// η ≥ r_hi δ̄²/ψ and the inequalities between the stored numbers, exactly.
void CheckRegionNumbers(const ClaimedCertificate& c, Checks* checks) {
  const Rational psi = Q(c.psi), r_lo = Q(c.lambda_min_R), r_hi = Q(c.lambda_max_R), phi = Q(c.phi);
  const Rational delta = Q(c.delta_bar), eta = Q(c.eta), level = Q(c.c);
  const Rational eta_needed = r_hi * delta * delta / psi;
  checks->Fact("eta >= lambda_max(R) delta_bar^2 / psi", eta_needed <= eta,
               "needs " + Digits6(eta_needed.ToDoubleApproximation()) + ", claimed " + Digits17(c.eta), Stage::kRegion,
               {"certificate.eta", "certificate.delta_bar", "certificate.lambda_max_R", "certificate.psi"});
  checks->Fact("eta < phi c (Omega_c is invariant)", eta < phi * level,
               "eta/(phi c) = " + Digits17((eta / (phi * level)).ToDoubleApproximation()) + " (exact rationals)",
               Stage::kRegion, {"certificate.eta", "certificate.phi", "certificate.region.c"});
  const Rational eps_needed = eta / (r_lo * phi);
  checks->Fact("eps >= eta / (lambda_min(R) phi)", eps_needed <= Q(c.eps),
               "needs " + Digits6(eps_needed.ToDoubleApproximation()) + ", claimed " + Digits17(c.eps), Stage::kRegion,
               {"certificate.eps", "certificate.eta", "certificate.lambda_min_R", "certificate.phi"});
  checks->Fact("radius^2 lambda_max(R) <= c", Q(c.radius) * Q(c.radius) * r_hi <= level && c.radius >= 0,
               "the ball of radius " + Digits6(c.radius) + " lies in Omega_c", Stage::kRegion,
               {"certificate.region.radius", "certificate.region.c", "certificate.lambda_max_R"});
  checks->Fact("eta / phi <= ultimate_c", eta / phi <= Q(c.ultimate_c),
               "needs " + Digits6((eta / phi).ToDoubleApproximation()) + ", claimed " + Digits17(c.ultimate_c), Stage::kRegion,
               {"certificate.region.ultimate_c", "certificate.eta", "certificate.phi"});
  if (c.stay_radius) {
    checks->Fact("stay_radius^2 lambda_min(R) >= c", Q(*c.stay_radius) * Q(*c.stay_radius) * r_lo >= level,
                 "Omega_c lies in the ball of radius " + Digits6(*c.stay_radius), Stage::kRegion,
                 {"certificate.region.stay_radius", "certificate.region.c", "certificate.lambda_min_R"});
  }
}

// The descent c = c_0 > c_1 > … > c_N = attracting_c and what it proves.
void CheckChain(const ClaimedCertificate& c, const RemainderProver& prover, Checks* checks,
                std::optional<double>* time_proven) {
  const std::vector<std::string> chain_fields = {"certificate.region.chain", "certificate.region.attracting_c"};
  if (c.chain.empty()) {
    const bool trivial = c.attracting_c == c.c;
    checks->Fact("attracting_c", trivial,
                 trivial ? "no descent stored: the attracting level is c itself"
                         : "attracting_c differs from c but the design stores no chain of levels to prove it",
                 Stage::kChain, chain_fields);
    if (trivial && c.finite_time) {
      checks->Fact("finite_time", *c.finite_time >= 0, "no descent: 0 s", Stage::kChain, {"certificate.region.finite_time"});
    }
  } else {
    bool shape = c.chain.front() == c.c && c.chain.back() == c.attracting_c && c.chain.size() <= kMaxChain;
    for (std::size_t j = 0; shape && j + 1 < c.chain.size(); ++j) shape = c.chain[j + 1] < c.chain[j] && c.chain[j + 1] > 0;
    if (!shape) {
      checks->Fact("chain of levels", false,
                   "region.chain must fall strictly from c to attracting_c (" + std::to_string(kMaxChain) +
                       " levels at most)",
                   Stage::kChain, chain_fields);
      return;
    }
    const Ball psi(c.psi), r_hi(c.lambda_max_R), phi(c.phi);
    Ball time(0.0);
    std::string failure;
    for (std::size_t j = 0; j + 1 < c.chain.size(); ++j) {
      const internal::DeltaEnclosure d = prover.Bound(c.chain[j]);
      if (!d.bounded) {
        failure = "level " + Digits17(c.chain[j]) + ": " + d.detail;
        break;
      }
      const Ball eta = r_hi * Square(Ball(d.value)) / psi;
      const Ball floor = eta / phi;
      const Ball gap_to = Ball(c.chain[j + 1]) - floor;
      if (!gap_to.IsPositive()) {
        failure = "link " + std::to_string(j + 1) + ": eta(" + Digits6(c.chain[j]) + ")/phi = " + Digits6(floor.Upper()) +
                  " is not below the next level " + Digits6(c.chain[j + 1]);
        break;
      }
      time += Log((Ball(c.chain[j]) - floor) / gap_to) / phi;
    }
    if (!failure.empty()) {
      checks->Add("chain of levels", Outcome::kUnproven, failure, Stage::kChain, chain_fields);
      return;
    }
    checks->Fact("chain of levels", true,
                 std::to_string(c.chain.size() - 1) + " links, each with eta(c_j) < phi c_(j+1) by the verifier's "
                                                      "delta_bar: Omega_attracting_c is reached in finite time",
                 Stage::kChain, chain_fields);
    *time_proven = time.Upper();
    if (c.finite_time) {
      const bool ok = DefinitelyLessEqual(time, Ball(*c.finite_time));
      checks->Add("finite_time", ok ? Outcome::kProven : Outcome::kUnproven,
                  "proven T <= " + Digits6(time.Upper()) + " s, claimed " + Digits17(*c.finite_time) + " s", Stage::kChain,
                  {"certificate.region.finite_time", "certificate.region.chain"});
    }
  }
  const Rational r_lo = Q(c.lambda_min_R), level = Q(c.attracting_c);
  if (c.final_radius) {
    checks->Fact("final_radius^2 lambda_min(R) >= attracting_c",
                 Q(*c.final_radius) * Q(*c.final_radius) * r_lo >= level,
                 "Omega_attracting_c lies in the ball of radius " + Digits6(*c.final_radius), Stage::kChain,
                 {"certificate.region.final_radius", "certificate.region.attracting_c"});
  }
  if (!c.final_box.empty()) {
    const std::vector<double> w = prover.BoxHalfWidths(c.attracting_c);
    bool ok = c.final_box.size() == w.size();
    for (std::size_t k = 0; ok && k < w.size(); ++k) ok = w[k] <= c.final_box[k];
    checks->Add("final_box", ok ? Outcome::kProven : Outcome::kUnproven,
                ok ? "|e_k| <= sqrt(attracting_c (R^-1)_kk) <= final_box[k] for every state"
                   : "a half-width of the box around Omega_attracting_c exceeds final_box",
                Stage::kChain, {"certificate.region.final_box", "certificate.region.attracting_c"});
  }
  if (c.attracting_delta_bar && c.eps_attracting) {
    const internal::DeltaEnclosure d = prover.Bound(c.attracting_c);
    const bool covered = d.bounded && d.value <= *c.attracting_delta_bar;
    checks->Add("attracting_delta_bar >= sup |delta| over Omega_attracting_c",
                covered ? Outcome::kProven : Outcome::kUnproven,
                "verifier's bound " + Digits6(d.value) + ", claimed " + Digits17(*c.attracting_delta_bar), Stage::kChain,
                {"certificate.region.attracting_delta_bar", "certificate.region.attracting_c"});
    const Rational delta = Q(*c.attracting_delta_bar);
    const Rational needed = Q(c.lambda_max_R) * delta * delta / (Q(c.psi) * r_lo * Q(c.phi));
    checks->Fact("eps_attracting >= lambda_max delta_bar^2 / (psi lambda_min phi)", needed <= Q(*c.eps_attracting),
                 "needs " + Digits6(needed.ToDoubleApproximation()) + ", claimed " + Digits17(*c.eps_attracting), Stage::kChain,
                 {"certificate.region.eps_attracting", "certificate.region.attracting_delta_bar"});
  }
}

void CheckNonlinear(const model::PlantSpec& spec, const DesignClaim& claim, const ClaimedCertificate& c,
                    const RemainderProver& prover, Checks* checks, DesignVerification* out) {
  const int m = spec.m();
  // The residual f(x*, u*) enters δ̄; a non-equilibrium must be covered by it.
  const double residual = prover.ResidualNormUpper();
  out->residual_norm = residual;
  checks->Add("delta_bar covers |f(x*, u*)|", residual <= c.delta_bar ? Outcome::kProven : Outcome::kUnproven,
              "|f(x*, u*)| <= " + Digits6(residual) + (residual == 0 ? " (an equilibrium)" : "") + ", delta_bar " +
                  Digits6(c.delta_bar),
              Stage::kNonlinear, {"certificate.delta_bar", "operating_point.x", "operating_point.u"});
  const internal::DeltaEnclosure bound = prover.Bound(c.c);
  out->delta_bar_proven = bound.value;
  const std::vector<std::string> delta_fields = {"certificate.delta_bar", "certificate.region.c", "uncertainty"};
  if (bound.bounded && bound.value <= c.delta_bar) {
    checks->Add("delta_bar >= sup |delta| over Omega_c", Outcome::kProven,
                "verifier's enclosure " + Digits6(bound.value) + " <= claimed " + Digits17(c.delta_bar) + " (" + bound.detail + ")",
                Stage::kNonlinear, delta_fields);
  } else {
    const double witness = prover.WitnessLowerBound(c.c);
    if (witness > c.delta_bar) {
      checks->Add("delta_bar >= sup |delta| over Omega_c", Outcome::kDisproven,
                  "at a point of Omega_c, |delta| >= " + Digits6(witness) + " > claimed " + Digits17(c.delta_bar),
                  Stage::kNonlinear, delta_fields);
    } else {
      checks->Add("delta_bar >= sup |delta| over Omega_c", Outcome::kUnproven,
                  "the verifier's enclosure " + (bound.bounded ? Digits6(bound.value) : std::string("(unbounded)")) +
                      " exceeds the claimed " + Digits17(c.delta_bar) + " (" + bound.detail + "); the largest |delta| found is " +
                      Digits6(witness),
                  Stage::kNonlinear, delta_fields);
    }
  }
  // The embedded controller clips to the input bounds: on Ω_c it must never reach them.
  for (int j = 0; j < m; ++j) {
    if (!claim.has_limits || (claim.u_min(j) == -kNoLimit && claim.u_max(j) == kNoLimit)) continue;
    const double reach = prover.GainReach(j, c.c);
    const Ball lo = Ball(claim.u_star(j)) - Ball(reach), hi = Ball(claim.u_star(j)) + Ball(reach);
    // Only the finite bounds are compared (a NaN bound compares false and is not inside).
    const bool inside = std::isfinite(reach) &&
                        (claim.u_min(j) == -kNoLimit || DefinitelyLessEqual(Ball(claim.u_min(j)), lo)) &&
                        (claim.u_max(j) == kNoLimit || DefinitelyLessEqual(hi, Ball(claim.u_max(j))));
    checks->Add("the law stays within the bounds of " + claim.inputs[static_cast<std::size_t>(j)] + " on Omega_c",
                inside ? Outcome::kProven : Outcome::kUnproven,
                "u* -/+ max |k'e| = [" + Digits6(lo.Lower()) + ", " + Digits6(hi.Upper()) + "] against [" +
                    Digits6(claim.u_min(j)) + ", " + Digits6(claim.u_max(j)) + "]" +
                    (inside ? "" : ": the embedded controller would clip inside Omega_c, which the certificate does not cover"),
                Stage::kNonlinear, {"limits.u_min", "limits.u_max", "certificate.region.c", "controller.K"});
  }
}

}  // namespace

DesignVerification VerifyDesign(const model::PlantSpec& spec, const DesignClaim& claim, const VerifyOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError({}, "VerifyDesign: " + error);
  const int n = spec.n(), m = spec.m();
  const auto n_ = static_cast<Eigen::Index>(n), m_ = static_cast<Eigen::Index>(m);
  if (claim.states.size() != static_cast<std::size_t>(n) || claim.inputs.size() != static_cast<std::size_t>(m) ||
      claim.x_star.size() != n_ || claim.u_star.size() != m_ || claim.K.rows() != m_ || claim.K.cols() != n_ ||
      claim.A_C.rows() != n_ || claim.A_C.cols() != n_ || claim.A.rows() != n_ || claim.A.cols() != n_ ||
      claim.B.rows() != n_ || claim.B.cols() != m_ || (claim.residual && claim.residual->size() != n_) ||
      (claim.has_limits && (claim.u_min.size() != m_ || claim.u_max.size() != m_ || claim.rate_limit.size() != m_)) ||
      (claim.certificate && (claim.certificate->R.rows() != n_ || claim.certificate->R.cols() != n_) &&
       !(claim.certificate->R.size() == 0 && !claim.certificate->certified))) {
    throw InputError({claim.source, 0, 0}, "the design's sizes do not match the spec's " + std::to_string(n) +
                                               " states and " + std::to_string(m) + " inputs");
  }
  DesignVerification out;
  VerificationReport& report = out.report;
  Checks checks(&report);

  // Consistency with the spec.
  checks.Fact("spec hash", claim.spec_sha256 == spec.hash,
              claim.spec_sha256 == spec.hash
                  ? "sha256 " + spec.hash.substr(0, 12) + " is the spec's"
                  : spec.file + " is not the spec the design was made from (sha256 " + spec.hash.substr(0, 12) +
                        " != " + claim.spec_sha256.substr(0, std::min<std::size_t>(12, claim.spec_sha256.size())) + ")",
              Stage::kConsistency, {"spec.sha256"});
  CheckNames(spec, claim, &checks);
  const bool finite = claim.x_star.allFinite() && claim.u_star.allFinite() && claim.K.allFinite() && claim.A_C.allFinite();
  checks.Fact("finite operating point and gains", finite, finite ? "x*, u*, K and A_C are finite" : "a NaN or infinite entry",
              Stage::kInput, {"operating_point.x", "operating_point.u", "controller.K", "closed_loop.A_C"});
  if (!finite) {
    report.Conclude();
    return out;
  }
  const ParameterMap parameters = ParametersOf(spec);
  const std::optional<design::ControllerSpec> controller = design::ReadControllerSpec(spec);
  CheckOperatingPoint(spec, claim, parameters, &checks);
  CheckController(spec, claim, controller, &checks);
  CheckLimits(spec, claim, controller, &checks);
  CheckUncertainty(spec, claim, &checks);
  const LoopUnderTest loop = MakeLoop(spec, claim.x_star, claim.u_star, claim.K, claim.A_C);
  out.exact_data = loop.exact;
  CheckLinearisation(spec, claim, loop, &checks);
  if (claim.has_limits && claim.sample_period > 0) {
    report.notes.push_back("the certificate is for the continuous law u = u* - K(x - x*); the sampled controller (Ts = " +
                           Digits6(claim.sample_period) + " s) and its rate limits are not covered");
  }

  if (!claim.certificate) {
    report.notes.push_back("the design has no certificate section");
    report.Conclude(false);
    return out;
  }
  const ClaimedCertificate& c = *claim.certificate;
  if (c.R.size() == 0 || (!c.certified && (c.status == "no_solution" || c.status == "numerical_failure"))) {
    // No usable R: nothing is claimed about the loop, not even μ and φ.
    checks.Fact("certificate status", !c.certified && c.status != "certified",
                "status '" + c.status + "': the design claims no certificate", Stage::kInput,
                {"certificate.status", "certificate.certified", "certificate.R"});
    report.Conclude(false);
    return out;
  }

  // The Lyapunov algebra on the verifier's A_C.
  ExactMatrix A_C(n, n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      const Real& entry = loop.A_C_used[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
      A_C(i, k) = ToNumeric(entry.rational());
    }
  }
  CertificateClaim linear;
  linear.psi = c.psi;
  linear.R = c.R;
  linear.r_lo = c.lambda_min_R;
  linear.r_hi = c.lambda_max_R;
  linear.phi_lo = c.phi;
  linear.mu = c.mu;
  VerificationReport linear_report = VerifyCertificate(A_C, linear, options);
  report.method = linear_report.method;
  report.bounds = linear_report.bounds;
  const bool linear_ok = linear_report.verified();
  for (CheckResult& check : linear_report.checks) report.Add(std::move(check));

  const bool claims_region = c.certified || c.status == "certified";
  checks.Fact("certificate status", c.certified == (c.status == "certified"),
              "status '" + c.status + "', certified " + (c.certified ? "true" : "false"), Stage::kInput,
              {"certificate.status", "certificate.certified"});
  if (!claims_region) {
    report.Conclude(false);
    return out;
  }
  checks.Add("bound kind", c.bound == "interval_proof" ? Outcome::kProven : Outcome::kUnproven,
             c.bound == "interval_proof"
                 ? "interval_proof: the designer claims a proof of delta_bar, which the verifier redoes below"
                 : "'" + c.bound + "': delta_bar is " +
                       (c.bound == "estimate" ? std::string("an optimised estimate (a lower value of sup |delta|), not a proof")
                                              : std::string("not derived from the plant")),
             Stage::kNonlinear, {"certificate.bound"});
  checks.Add("eta form", c.eta_form == "norm" ? Outcome::kProven : Outcome::kUnproven,
             c.eta_form == "norm" ? "eta = lambda_max(R) delta_bar^2 / psi (norm bound)"
                                  : "'" + c.eta_form + "': the verifier proves the norm form only",
             Stage::kRegion, {"certificate.eta_form"});
  // The exact comparisons below divide by ψ, λ_min(R), φ: the linear checks said whether these are
  // positive numbers; without them nothing more is attempted.
  const bool numbers_ok = std::isfinite(c.psi) && std::isfinite(c.lambda_min_R) && std::isfinite(c.lambda_max_R) &&
                          std::isfinite(c.phi) && c.psi > 0 && c.lambda_min_R > 0 && c.lambda_max_R > 0 && c.phi > 0;
  if (!numbers_ok) {
    checks.Add("region", Outcome::kUnproven, "not attempted: psi, lambda_min_R, lambda_max_R and phi must be finite and > 0",
               Stage::kRegion, {"certificate.psi", "certificate.lambda_min_R", "certificate.lambda_max_R", "certificate.phi"});
    report.Conclude();
    return out;
  }
  const bool level_ok = c.c > 0 && std::isfinite(c.c) && std::isfinite(c.delta_bar) && std::isfinite(c.eta) &&
                        std::isfinite(c.eps) && c.delta_bar >= 0;
  checks.Fact("region level", level_ok,
              level_ok ? "c = " + Digits17(c.c) + " > 0"
                       : "c must be finite and > 0 with finite delta_bar, eta, eps (c = " + Digits17(c.c) + ")",
              Stage::kRegion, {"certificate.region.c", "certificate.delta_bar"});
  if (!level_ok) {
    report.Conclude();
    return out;
  }
  // Every other stored number of the region must be a finite number before anything is proven
  // with it (the exact comparisons need rationals).
  std::vector<std::string> non_finite;
  auto require_finite = [&](double x, const char* field) {
    if (!std::isfinite(x)) non_finite.push_back(std::string("certificate.region.") + field);
  };
  require_finite(c.radius, "radius");
  require_finite(c.ultimate_c, "ultimate_c");
  require_finite(c.attracting_c, "attracting_c");
  for (double level : c.chain) require_finite(level, "chain");
  for (double w : c.final_box) require_finite(w, "final_box");
  for (const auto& [x, field] : {std::pair{&c.finite_time, "finite_time"}, {&c.stay_radius, "stay_radius"},
                                 {&c.final_radius, "final_radius"}, {&c.attracting_delta_bar, "attracting_delta_bar"},
                                 {&c.eps_attracting, "eps_attracting"}}) {
    if (*x) require_finite(**x, field);
  }
  checks.Fact("finite region numbers", non_finite.empty(),
              non_finite.empty() ? "every stored number of the region is finite" : "a NaN or infinite " + non_finite.front(),
              Stage::kInput, non_finite.empty() ? std::vector<std::string>{"certificate.region"} : non_finite);
  if (!non_finite.empty()) {
    report.Conclude();
    return out;
  }
  CheckRegionNumbers(c, &checks);
  if (!linear_ok || !(c.lambda_min_R > 0)) {
    // δ̄ rests on λ_min(R) ≥ r_lo and R ≻ 0: without them the enclosures below mean nothing.
    checks.Add("delta_bar >= sup |delta| over Omega_c", Outcome::kUnproven,
               "not attempted: the linear part did not verify", Stage::kNonlinear,
               {"certificate.delta_bar", "certificate.region.c"});
    report.Conclude();
    return out;
  }
  const RemainderProver prover(loop.f, loop.z_star, claim.K, loop.A_C_used, c.R, c.lambda_min_R, loop.disturbances);
  CheckNonlinear(spec, claim, c, prover, &checks, &out);
  CheckChain(c, prover, &checks, &out.finite_time_proven);
  report.Conclude();
  return out;
}

IndependentBoundFactory IndependentRemainderBound(const model::PlantSpec& spec, const Eigen::VectorXd& x_star,
                                                  const Eigen::VectorXd& u_star, const Eigen::MatrixXd& K,
                                                  const Eigen::MatrixXd& A_C) {
  auto loop = std::make_shared<const LoopUnderTest>(MakeLoop(spec, x_star, u_star, K, A_C));
  return [loop, K](const Eigen::MatrixXd& R, double lambda_min_R) -> DeltaBoundFunction {
    auto prover = std::make_shared<const RemainderProver>(loop->f, loop->z_star, K, loop->A_C_used, R, lambda_min_R,
                                                          loop->disturbances);
    return [loop, prover](double c) {
      const internal::DeltaEnclosure d = prover->Bound(c);
      return DeltaBound{d.value, d.bounded, d.detail};
    };
  };
}

}  // namespace stabilis::certify::verify
