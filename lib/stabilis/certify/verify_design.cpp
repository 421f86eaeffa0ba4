#include "stabilis/certify/verify_design.hpp"

#include "stabilis/model/error.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "stabilis/certify/verify_internal/design_checks.hpp"
#include "stabilis/model/design_hash.hpp"

namespace stabilis::certify::verify {
namespace {

using internal::CheckChain;
using internal::CheckController;
using internal::CheckLimits;
using internal::CheckLinearisation;
using internal::CheckNames;
using internal::CheckNonlinear;
using internal::CheckOperatingPoint;
using internal::CheckRegionNumbers;
using internal::Checks;
using internal::CheckUncertainty;
using internal::Digits17;
using internal::Digits6;
using internal::LoopUnderTest;
using internal::MakeLoop;
using internal::ParameterMap;
using internal::ParametersOf;
using internal::Real;
using internal::RemainderProver;

GiNaC::numeric ToNumeric(const internal::Rational& q) { return GiNaC::numeric(q.ToString().c_str()); }

// The continuous certificate's checks; returns whether the document claims a region (or a
// certificate at all), as VerificationReport::Conclude takes it.
bool VerifyContinuous(const model::PlantSpec& spec, const DesignClaim& claim, const VerifyOptions& options,
                      LoopUnderTest& loop, Checks& checks, DesignVerification& out) {
  const int n = spec.n();
  VerificationReport& report = out.report;
  if (!claim.certificate) {
    report.notes.push_back("the design has no certificate section");
    return false;
  }
  const ClaimedCertificate& c = *claim.certificate;
  if (c.R.size() == 0 || (!c.certified && (c.status == "no_solution" || c.status == "numerical_failure"))) {
    // No usable R: nothing is claimed about the loop, not even μ and φ.
    checks.Fact("certificate status", !c.certified && c.status != "certified",
                "status '" + c.status + "': the design claims no certificate", Stage::kInput,
                {"certificate.status", "certificate.certified", "certificate.R"});
    return false;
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
  if (options.decrease_only) {
    report.notes.push_back("only the linear part and the direct decrease claim were checked");
    if (!c.decrease || !claims_region) {
      checks.Fact("decrease: claimed", false, "the document has no direct decrease claim on a certified design",
                  Stage::kRegion, {"certificate.decrease"});
      return true;
    }
    if (!linear_ok || !(c.lambda_min_R > 0)) {
      checks.Add("decrease: the Jacobian condition over Omega_c", Outcome::kUnproven,
                 "not attempted: the linear part did not verify", Stage::kRegion, {"certificate.decrease"});
      return true;
    }
    // The moving form's box first: the decrease claim is about x_e(p) too.
    if (loop.robust() && c.equilibrium && !internal::CheckMovingEquilibrium(c, claim.K, &loop, &checks)) return true;
    const RemainderProver prover = internal::MakeRemainderProver(loop, claim.K, c.R, c.lambda_min_R);
    internal::CheckDecrease(c, claim, loop, prover, options, true, &checks, &out.decrease_shell_boxes);
    return true;
  }
  // Parameter ranges: the same R, ψ, φ for every p in the box (the nominal checks above are at p0).
  // A document that claims no region claims nothing over the box: its linear numbers are those of
  // the nominal plant (the designer keeps the nominal φ when the box fails), checked above.
  if (c.equilibrium && !loop.robust()) {
    checks.Fact("moving equilibrium", false, "the document claims a moving equilibrium, and the spec has no parameter ranges",
                Stage::kInput, {"certificate.robust.equilibrium"});
  }
  if (loop.robust()) {
    // The moving form: its box proven first, for every bound after it is taken about x_e(p).
    if (claims_region && c.equilibrium) internal::CheckMovingEquilibrium(c, claim.K, &loop, &checks);
    if (claims_region) {
      internal::CheckRobustLinear(c, claim.K, loop, options, &checks, &out);
    } else {
      report.notes.push_back("parameter ranges: the document claims no region, so its linear numbers are checked at the "
                             "nominal parameters only");
    }
  }

  checks.Fact("certificate status", c.certified == (c.status == "certified"),
              "status '" + c.status + "', certified " + (c.certified ? "true" : "false"), Stage::kInput,
              {"certificate.status", "certificate.certified"});
  if (!claims_region) {
    return false;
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
    return true;
  }
  const bool level_ok = c.c > 0 && std::isfinite(c.c) && std::isfinite(c.delta_bar) && std::isfinite(c.eta) &&
                        std::isfinite(c.eps) && c.delta_bar >= 0;
  checks.Fact("region level", level_ok,
              level_ok ? "c = " + Digits17(c.c) + " > 0"
                       : "c must be finite and > 0 with finite delta_bar, eta, eps (c = " + Digits17(c.c) + ")",
              Stage::kRegion, {"certificate.region.c", "certificate.delta_bar"});
  if (!level_ok) {
    return true;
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
    return true;
  }
  CheckRegionNumbers(c, &checks);
  if (!linear_ok || !(c.lambda_min_R > 0)) {
    // δ̄ rests on λ_min(R) ≥ r_lo and R ≻ 0: without them the enclosures below mean nothing.
    checks.Add("delta_bar >= sup |delta| over Omega_c", Outcome::kUnproven,
               "not attempted: the linear part did not verify", Stage::kNonlinear,
               {"certificate.delta_bar", "certificate.region.c"});
    return true;
  }
  const RemainderProver prover = internal::MakeRemainderProver(loop, claim.K, c.R, c.lambda_min_R);
  CheckNonlinear(claim, c, prover, &checks, &out);
  CheckChain(c, prover, &checks, &out.finite_time_proven);
  if (c.decrease) {
    // The subdivision is the verifier's costliest check: not run once the verdict is decided. With
    // parameter ranges it covers every p of the box (and, in the moving form, is about x_e(p)).
    const bool decided = std::any_of(report.checks.begin(), report.checks.end(),
                                     [](const CheckResult& check) { return check.outcome != Outcome::kProven; });
    internal::CheckDecrease(c, claim, loop, prover, options, !decided, &checks, &out.decrease_shell_boxes);
  }
  return true;
}

}  // namespace

DesignVerification VerifyDesign(const model::PlantSpec& spec, const DesignClaim& claim, const VerifyOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("VerifyDesign: " + error);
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
  // By the design hash when the document has one, by the file's hash otherwise (older documents).
  // The design hash is recomputed here from the spec's own tree (model/design_hash.hpp), which is
  // the spec the verifier trusts; the document's value is only compared with it.
  const model::SpecMatch match = model::MatchSpecHashes(spec, claim.spec_sha256, claim.spec_design_sha256);
  checks.Fact("spec hash", match.same,
              match.same ? match.detail : spec.file + " is not the spec the design was made from: " + match.detail,
              Stage::kConsistency, {match.field});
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
  LoopUnderTest loop = MakeLoop(spec, claim.x_star, claim.u_star, claim.K, claim.A_C);
  out.exact_data = loop.exact;
  CheckLinearisation(spec, claim, loop, &checks);
  const bool claims_continuous = VerifyContinuous(spec, claim, options, loop, checks, out);
  const bool claims_sampled = claim.sampled && internal::CheckSampled(spec, claim, loop, &checks);
  if (claim.has_limits && claim.sample_period > 0 && !claims_sampled) {
    report.notes.push_back("the certificate is for the continuous law u = u* - K(x - x*); the sampled controller (Ts = " +
                           Digits6(claim.sample_period) + " s) is not covered");
  }
  if (claims_sampled && claim.rate_limit.size() > 0 && claim.rate_limit.array().isFinite().any()) {
    report.notes.push_back("the sampled certificate is for the held law without its rate limits");
  }
  report.Conclude(claims_continuous || claims_sampled);
  return out;
}


IndependentBoundFactory IndependentRemainderBound(const model::PlantSpec& spec, const Eigen::VectorXd& x_star,
                                                  const Eigen::VectorXd& u_star, const Eigen::MatrixXd& K,
                                                  const Eigen::MatrixXd& A_C, const Eigen::VectorXd& shift_lower,
                                                  const Eigen::VectorXd& shift_upper) {
  LoopUnderTest own = MakeLoop(spec, x_star, u_star, K, A_C);
  if (own.robust() && shift_lower.size() == x_star.size() && shift_upper.size() == x_star.size()) {
    for (Eigen::Index k = 0; k < x_star.size(); ++k) {
      own.equilibrium_shift.push_back(internal::Ball::Hull(shift_lower(k), shift_upper(k)));
    }
  }
  auto loop = std::make_shared<const LoopUnderTest>(std::move(own));
  return [loop, K](const Eigen::MatrixXd& R, double lambda_min_R) -> DeltaBoundFunction {
    // Over the parameter box when the spec has ranges (MakeRemainderProver), as VerifyDesign.
    auto prover = std::make_shared<const RemainderProver>(internal::MakeRemainderProver(*loop, K, R, lambda_min_R));
    return [loop, prover](double c) {
      const internal::DeltaEnclosure d = prover->Bound(c);
      return DeltaBound{d.value, d.bounded, d.detail};
    };
  };
}

IndependentHoldBoundFactory IndependentHoldBound(const model::PlantSpec& spec, const Eigen::VectorXd& x_star,
                                                 const Eigen::VectorXd& u_star, const Eigen::MatrixXd& K,
                                                 const Eigen::MatrixXd& A_C, double sample_period) {
  auto loop = std::make_shared<const LoopUnderTest>(MakeLoop(spec, x_star, u_star, K, A_C));
  return [loop, K, sample_period](const Eigen::MatrixXd& R, double lambda_min_R) {
    return internal::MakeIndependentHoldBound(loop, K, R, lambda_min_R, sample_period);
  };
}

}  // namespace stabilis::certify::verify
