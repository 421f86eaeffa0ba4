// Single-field tamperings of a certified design.json and the soak's own decision whether the
// tampered claim is false (tools/soak/soak_nonlinear.cpp).
//
// Each tampering changes one quantity of the document by a factor k (k − 1 log-uniform in
// [1e-6, 9]) or to another value; a few quantities are stored twice and change together (the
// level c is also region.c_proof and the chain's first level; the attracting level the chain's
// last), which is said in the kind's name. Falseness is decided independently of the verifier:
//  (a) consistency: x*, u*, the uncertainty, the limits and the spec hash differ from the spec's
//      (by construction); K differs from the spec's gains, or A − BK (GiNaC, exact where
//      rational) from the stored A_C by more than 1e-9 of the entry's scale; bound "estimate" is
//      not a proof by definition;
//  (b) an inequality between the stored numbers that the claim asserts, decided in exact rational
//      arithmetic on the doubles (η ≥ λ_max δ̄²/ψ, η < φc, ε ≥ η/(λ_min φ), radius² λ_max ≤ c,
//      η/φ ≤ ultimate_c, final_radius² λ_min ≥ attracting_c, ε_att ≥ λ_max δ̄_att²/(ψ λ_min φ),
//      μ ≥ λ_max/λ_min);
//  (c) an exact linear witness (witnesses.hpp) against λ_min, λ_max, φ, ψ or R;
//  (d) a δ̄ witness in Ω_c, or a confirmed trajectory that leaves Ω_c, is outside the claimed
//      attracting level at the claimed time (witnesses.hpp); for the sampled certificate a
//      trajectory of the held loop (u = u* − K e(kTₛ) + d_u held, RK4 on f in doubles, confirmed
//      with half the step) that leaves the claimed level at a sample or the final box after the
//      finite time.
// A tampering none of these establishes is "uncertain" and is not run.
//
// Robust claims (the spec has parameter ranges; issue 23): the δ̄ and linear witnesses of (c) and
// (d) are tried at the nominal p and then at every vertex and a few random points of the box P
// (box_loops.hpp), since the claim holds for every p ∈ P; trajectory witnesses stay at the
// nominal p. The robust kinds (robust_tampering.hpp says how each is established) lower a claim
// to what only the nominal plant satisfies, or verify the honest document against a spec whose
// box is wider: once as written (the design hash differs: a consistency refusal is expected) and
// once with the document's spec hashes set to the widened spec's, so that the mathematics decides.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nonlinear/box_loops.hpp"
#include "nonlinear/random_plant.hpp"
#include "nonlinear/witnesses.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::soak {

enum class Tamper {
  kDeltaBar,            // certificate.delta_bar ÷ k
  kEta,                 // certificate.eta ÷ k
  kEps,                 // certificate.eps ÷ k
  kPhi,                 // certificate.phi × k
  kLambdaMin,           // certificate.lambda_min_R × k
  kLambdaMax,           // certificate.lambda_max_R ÷ k
  kMu,                  // certificate.mu ÷ k
  kPsiUp,               // certificate.psi × k
  kPsiDown,             // certificate.psi ÷ k
  kLevelAlone,          // region.c × k (c_proof and chain untouched)
  kLevelUp,             // region.c, c_proof and chain[0] × k
  kLevelDown,           // region.c, c_proof and chain[0] ÷ k
  kRadius,              // region.radius × k
  kUltimate,            // region.ultimate_c ÷ k
  kAttractingAlone,     // region.attracting_c ÷ k (chain untouched)
  kAttractingLevel,     // region.attracting_c and the chain's last level ÷ k
  kFiniteTime,          // region.finite_time ÷ k
  kFinalRadius,         // region.final_radius ÷ k
  kAttractingDeltaBar,  // region.attracting_delta_bar ÷ k
  kEpsAttracting,       // region.eps_attracting ÷ k
  kBoundEstimate,       // certificate.bound → "estimate"
  kOperatingX,          // one entry of operating_point.x changed
  kOperatingU,          // one entry of operating_point.u changed
  kGain,                // one entry of controller.K changed
  kUncertainty,         // one uncertainty bound lowered
  kLimits,              // one input limit moved (or a limit added)
  kSpecHash,            // spec.design_sha256 (older documents: spec.sha256) changed
  kREntry,              // R(i, j) = R(j, i) nudged
  // The sampled certificate (issue 22; not applicable without a certified one):
  kSampledRadius,       // sampled_certificate.region.radius × k      (b)
  kSampledMu,           // sampled_certificate.mu ÷ k                  (b)
  kSampledHoldGain,     // sampled_certificate.hold_gain ÷ k           (b) g < Tₛ·min(1, 1 + νTₛ)
  kSampledPeriod,       // sampled_certificate.sample_period × k       (a)
  kSampledLevelUp,      // sampled region.c and chain[0] × k           (d) a held-loop trajectory leaves it at a sample
  kSampledFinalBox,     // one entry of the sampled region.final_box ÷ k, k − 1 in [1e-6, 999] (d) a held-loop trajectory outside it after finite_time
  // Robust claims (robust_tampering.hpp; not applicable to a spec without ranges, except the
  // widened box, which then adds a range to a parameter):
  kRobustPhiNominal,    // certificate.phi → certificate.robust.phi_nominal (× k when not above φ)  (c) at a vertex
  kRobustDeltaBar,      // certificate.delta_bar between the nominal-p and a vertex δ̄ witness      (d) at that vertex
  kRangeWidenedHash,    // the spec's box widened, the document as it is                           (a) the design hash
  kRangeWidenedBypass,  // the spec's box widened, the document's spec hashes set to the new spec's (c)/(d) at a new vertex
  kCount
};
const char* TamperName(Tamper kind);

struct TamperCase {
  enum class Falseness { kEstablished, kUncertain, kNotApplicable };
  Tamper kind = Tamper::kCount;
  nlohmann::json document;  // the tampered design.json
  std::vector<std::string>
      fields;  // the design.json fields it changed (what a verdict should name)
  double k = 1;
  std::string change;  // what was changed, for people
  Falseness falseness = Falseness::kUncertain;
  std::string method;  // which test established it: "(a) ...", "(b) ...", "(c) ...", "(d) ..."
  std::string why;     // the statement refuted and its witness (or why not applicable)
  std::string spec_yaml;  // non-empty: the spec to verify against instead of the honest one
};

// What the falseness tests need about the honest design.
struct TamperContext {
  const RandomPlant* plant = nullptr;
  const model::PlantSpec* spec = nullptr;
  const Loop* loop = nullptr;  // from the honest document
  ExactMatrix jacobian;        // [A B] at the stored x*, u* (exact or kDigits digits)
  // The loop at the vertices and random points of the spec's box (box_loops.hpp); empty for a
  // nominal spec.
  const std::vector<std::unique_ptr<BoxLoop>>* box = nullptr;
};

TamperCase MakeTamper(Tamper kind, const nlohmann::json& honest, const TamperContext& context,
                      Random& random);

// Tests of the honest certified claim with the same witnesses (δ̄ on Ω_c and on the attracting
// level, invariance of Ω_c, the attracting level at the finite time; for a robust claim δ̄ and
// the linear witness also at every point of context.box, and invariance at one random vertex):
// empty if none refutes it, else the statement refuted and the witness.
std::string RefuteHonest(const nlohmann::json& honest, const TamperContext& context,
                         Random& random);

}  // namespace stabilis::soak
