#include "stabilis/certify/verify_internal/design_checks.hpp"

#include <cmath>
#include <limits>

namespace stabilis::certify::verify::internal {
namespace {

constexpr double kUnlimited = std::numeric_limits<double>::infinity();
// Levels of a stored chain the verifier checks at most (each costs one enclosure of δ̄).
constexpr std::size_t kMaxChain = 4096;

}  // namespace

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

bool CheckLawWithinInputBounds(const DesignClaim& claim, const RemainderProver& prover, double level,
                               const std::string& region, const std::string& level_field, Checks* checks) {
  // The embedded controller clips to the input bounds: on Ω_c it must never reach them.
  bool all = true;
  for (Eigen::Index j = 0; j < claim.K.rows(); ++j) {
    if (!claim.has_limits || (claim.u_min(j) == -kUnlimited && claim.u_max(j) == kUnlimited)) continue;
    const double reach = prover.GainReach(static_cast<int>(j), level);
    // The law's centre: u*, or u* − K(x_e(p) − x*) over the moving form's box.
    const Ball centre = prover.LawCentre(static_cast<int>(j));
    const Ball lo = centre - Ball(reach), hi = centre + Ball(reach);
    // Only the finite bounds are compared (a NaN bound compares false and is not inside).
    const bool inside = std::isfinite(reach) &&
                        (claim.u_min(j) == -kUnlimited || DefinitelyLessEqual(Ball(claim.u_min(j)), lo)) &&
                        (claim.u_max(j) == kUnlimited || DefinitelyLessEqual(hi, Ball(claim.u_max(j))));
    all = all && inside;
    checks->Add("the law stays within the bounds of " + claim.inputs[static_cast<std::size_t>(j)] + " on " + region,
                inside ? Outcome::kProven : Outcome::kUnproven,
                std::string(prover.moving() ? "u* - K(x_e(p) - x*)" : "u*") + " -/+ max |k'e| = [" + Digits6(lo.Lower()) + ", " + Digits6(hi.Upper()) + "] against [" +
                    Digits6(claim.u_min(j)) + ", " + Digits6(claim.u_max(j)) + "]" +
                    (inside ? "" : ": the embedded controller would clip inside " + region + ", which the certificate does not cover"),
                Stage::kNonlinear, {"limits.u_min", "limits.u_max", level_field, "controller.K"});
  }
  return all;
}

void CheckNonlinear(const DesignClaim& claim, const ClaimedCertificate& c, const RemainderProver& prover,
                    Checks* checks, DesignVerification* out) {
  // The residual f(x*, u*) enters δ̄; a non-equilibrium must be covered by it.
  const double residual = prover.ResidualNormUpper();
  out->residual_norm = residual;
  // Robust mode: over every p in the box, where z* may be an equilibrium of the nominal p only.
  const std::string what = prover.robust() ? "sup over the parameter box of |f(x*, u*; p)|" : "|f(x*, u*)|";
  if (prover.moving()) {
    checks->Add("delta_bar covers |f(x*, u*)|", Outcome::kProven,
                "the claim is about the moving equilibrium x_e(p), where f vanishes (" + what + " <= " +
                    Digits6(residual) + " is not part of delta)",
                Stage::kNonlinear, {"certificate.delta_bar", "certificate.robust.equilibrium"});
  } else {
    checks->Add("delta_bar covers |f(x*, u*)|", residual <= c.delta_bar ? Outcome::kProven : Outcome::kUnproven,
                what + " <= " + Digits6(residual) + (residual == 0 ? " (an equilibrium)" : "") + ", delta_bar " +
                    Digits6(c.delta_bar),
                Stage::kNonlinear, {"certificate.delta_bar", "operating_point.x", "operating_point.u"});
  }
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
  CheckLawWithinInputBounds(claim, prover, c.c, "Omega_c", "certificate.region.c", checks);
}

}  // namespace stabilis::certify::verify::internal
