// `stabilis tune` for a state-feedback spec as a library call: optimise one design parameter,
// certify the result (proven by the independent verifier, as the design stage does) and build
// design.json with a `tuning` section (lib/stabilis/report/design_json.md).
//   kPsi          ψ ∈ (0, ψ_max) minimising the certified ε or maximising the region
//                 (certify::TunePsi, searching with the interval proof alone), then the chosen ψ
//                 certified with the estimate too; ε(ψ) sampled for a plot (Rubio 2018 Remark 2);
//   kRegion       ψ and the certificate's shape together for the largest certified ball
//                 (certify::TuneRegion, the shape search of `certificate.S: optimize` at each ψ,
//                 designer's proofs alone), then the chosen ψ's shape search certified with the
//                 verifier; the ball against ψ for a plot;
//   kEigenvalues  the structured gains picked by NLopt (design::DesignMode::kPick) with the
//                 spec's `controller.pick` options, or the defaults over the spec's mask; with
//                 robust_margin (a spec with ranges) then the gains and ψ for the largest
//                 robustness margin, starting from that pick.
// On a spec with ranges whose plants do not all rest at x*, every search runs as `design`
// certifies (CertifyAboutTheEquilibrium): kPsi and kRegion search about x* and, when nothing is
// certified there, about each plant's own equilibrium x_e(p); the certified pick scores each
// candidate the same way.
// TuneHomotopyAlpha: the homotopy α (homotopy::TuneAlpha) for a homotopy spec, and
// alpha_tuning.json (report::AlphaTuningToJson).
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/certify/psi_tuning.hpp"
#include "stabilis/certify/sampled_certificate.hpp"
#include "stabilis/certify/shape_search.hpp"
#include "stabilis/design/designer.hpp"
#include "stabilis/homotopy/alpha_tuning.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/pipeline/plant.hpp"
#include "stabilis/pipeline/progress.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis::pipeline {

enum class TuneParameter { kPsi, kEigenvalues, kRegion };

struct TuneRequest {
  TuneParameter parameter = TuneParameter::kPsi;
  certify::PsiObjective objective = certify::PsiObjective::kMinimizeEps;  // for kPsi
  std::string command;  // the command line, for design.json's generator field
  Progress progress;    // kPsi: each ψ evaluation (progress.hpp)
  // kEigenvalues on a spec with parameter ranges: pick the structured gains and ψ together for the
  // largest robustness margin (certify::PickCertifiedGains, max_robust_margin) instead of the
  // spec's pick objective. Last, so that aggregate initialisers of the fields above keep meaning.
  bool robust_margin = false;
};

struct TuneOutcome {
  design::Design design;
  // Absent when no ψ is admissible (kPsi on a closed loop that is not Hurwitz enough): design.json
  // then has no `certificate` section, and `tuning.message` says why.
  std::optional<certify::Certificate> certificate;
  std::optional<certify::PsiTuningResult> psi;  // kPsi
  std::optional<certify::RegionTuningResult> region;  // kRegion
  std::optional<certify::SampledCertificate> sampled;  // controller.sample_period > 0
  report::DesignArtifact artifact;  // design.json, its `tuning` section included
  // The design met its request and the certificate holds (proven by the verifier).
  bool ok() const { return design.accepted && certificate && certificate->certified; }
};

// @throws InputError when the spec has no controller section (or a bad one).
TuneOutcome TuneDesign(const LoadedPlant& plant, const TuneRequest& request);
// What `stabilis tune` prints for it: the optimum, the optimiser, and the certificate.
std::string TuneOutcomeToText(const TuneOutcome& outcome, const std::string& spec_name);

// `tune --param sample_period` (issue 22): the sampled certificate over a grid of periods, for
// the trade-off between Tₛ and what is certified (designer's figures; `verify` proves the design at
// the spec's Tₛ only), and the largest certified Tₛ by bisection.
struct SamplePeriodTuneRequest {
  int points = 16;       // periods largest/points, 2·largest/points, …, largest (≥ 3)
  std::string command;   // for sample_period_tuning.json's generator field
  Progress progress;     // the bisection, then each period of the curve (progress.hpp)
};
struct SamplePeriodPoint {
  double sample_period = 0;
  std::string status;
  double contraction = 0, region_radius = 0;
  double ultimate_radius = 0;  // √(ultimate_c / λ_min(R)): limsup ‖e(kTₛ)‖
  double final_box_norm = 0;   // ‖final_box‖: |e(t)| between samples after finite_time
};
struct SamplePeriodTuneOutcome {
  double largest_sample_period = 0;  // 0: no period certifies
  std::vector<SamplePeriodPoint> curve;
  nlohmann::json document;  // sample_period_tuning.json
  std::string svg;          // the trade-off plot (empty when nothing certifies)
  bool ok() const { return largest_sample_period > 0; }
};
// @throws InputError when the spec has no controller section.
SamplePeriodTuneOutcome TuneSamplePeriod(const LoadedPlant& plant, const SamplePeriodTuneRequest& request);
// The trade-off table `stabilis tune --param sample_period` prints; times in `time_unit` (the spec's).
std::string SamplePeriodTuneToText(const SamplePeriodTuneOutcome& outcome, const std::string& spec_name,
                                   const std::string& time_unit = "s");

struct AlphaTuneRequest {
  double alpha_min = 0, alpha_max = 0;  // 0: the spec's α / 100 and · 100
  int points = 13;                      // log-spaced samples of the trade-off curve (≥ 3)
  std::string command;                  // for alpha_tuning.json's generator field
  Progress progress;                    // each simulation (progress.hpp)
};

struct AlphaTuneOutcome {
  homotopy::AlphaTuningResult result;  // .ok: some α meets max |u_i| ≤ u_max_i
  nlohmann::json document;             // alpha_tuning.json
};

// α of the homotopy law minimising the time λ needs to reach 1 subject to max |u_i| ≤ u_max_i,
// kept below 0.99 / Ts of the spec's sampled controller. @throws PreconditionError for options
// out of range (the message names the field).
AlphaTuneOutcome TuneHomotopyAlpha(const homotopy::HomotopyProblem& problem, const AlphaTuneRequest& request);
// The trade-off curve `stabilis tune --param alpha` prints; times in `time_unit` (the spec's).
std::string AlphaTuneToText(const AlphaTuneOutcome& outcome, const std::string& spec_name,
                            const std::string& time_unit = "s");

}  // namespace stabilis::pipeline
