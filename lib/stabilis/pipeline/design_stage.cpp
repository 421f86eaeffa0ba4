#include "stabilis/pipeline/design_stage.hpp"

#include <optional>

#include <cmath>
#include <limits>

#include <fmt/core.h>

#include "stabilis/analysis/controllability.hpp"
#include "stabilis/certify/certificate_spec.hpp"
#include "stabilis/certify/certified_pick.hpp"
#include "stabilis/certify/decrease_region.hpp"
#include "stabilis/certify/falsification.hpp"
#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/certify/shape_search.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/design/controller_spec.hpp"
#include "stabilis/pipeline/point_findings.hpp"
#include "stabilis/report/guarantee.hpp"
#include "stabilis/report/json_values.hpp"

namespace stabilis::pipeline {

certify::ClosedLoopModel MakeClosedLoopModel(const LoadedPlant& p, const design::Design& d) {
  certify::ClosedLoopModel cl;
  cl.f = p.model->f();
  cl.x = p.model->x();
  cl.u = p.model->u();
  cl.x_star = p.point.x;
  cl.u_star = p.point.u;
  cl.K = d.K;
  cl.A_C = d.A_C;
  cl.input_bound = p.spec.uncertainty.input_norm;
  cl.state_bound = p.spec.uncertainty.state_norm;
  const double inf = std::numeric_limits<double>::infinity();
  cl.u_min = Eigen::VectorXd::Constant(p.spec.m(), -inf);
  cl.u_max = Eigen::VectorXd::Constant(p.spec.m(), inf);
  for (int j = 0; j < p.spec.m(); ++j) {
    if (const auto& b = p.spec.inputs[static_cast<std::size_t>(j)].bounds) cl.u_min(j) = b->lower, cl.u_max(j) = b->upper;
  }
  cl.parameters = UncertainParameterBox(p.spec);
  if (cl.robust()) {
    const GiNaC::exmap substitution = p.spec.UncertainSubstitution();
    for (const GiNaC::ex& f : p.spec.dynamics) cl.f_uncertain.push_back(f.subs(substitution));
  }
  return cl;
}

certify::Certificate CertifyAboutTheEquilibrium(
    certify::ClosedLoopModel* loop, const LoadedPlant& p, const design::Design& d, const certify::CertificateOptions& copt,
    const std::string& command,
    const std::function<certify::Certificate(const certify::ClosedLoopModel&, const certify::CertificateOptions&)>& certify) {
  certify::Certificate about_x_star = certify(*loop, ProvingOptions(p, d, copt, command));
  if (about_x_star.certified) return about_x_star;
  const std::optional<certify::ClosedLoopModel> moving = certify::MovingFormOf(*loop);
  if (!moving) return about_x_star;
  certify::Certificate about_x_e = certify(*moving, ProvingOptions(p, d, copt, command, &*moving));
  if (!about_x_e.certified) return about_x_star;
  *loop = *moving;
  return about_x_e;
}

certify::ParameterBox UncertainParameterBox(const model::PlantSpec& spec) {
  certify::ParameterBox box;
  const std::vector<size_t> uncertain = spec.UncertainParameters();
  const auto k = static_cast<Eigen::Index>(uncertain.size());
  box.nominal.resize(k);
  box.lower.resize(k);
  box.upper.resize(k);
  const double inf = std::numeric_limits<double>::infinity();
  // The exact ends rounded outward (an ulp is enough: to_double rounds to nearest).
  const auto to_double = [](const GiNaC::ex& e) { return GiNaC::ex_to<GiNaC::numeric>(e).to_double(); };
  for (Eigen::Index i = 0; i < k; ++i) {
    const model::Parameter& q = spec.parameters[uncertain[static_cast<std::size_t>(i)]];
    box.names.push_back(q.name);
    box.symbols.push_back(q.symbol);
    box.nominal(i) = to_double(q.value);
    box.lower(i) = std::min(std::nextafter(to_double(q.range->lower), -inf), box.nominal(i));
    box.upper(i) = std::max(std::nextafter(to_double(q.range->upper), inf), box.nominal(i));
  }
  return box;
}

void AdoptCertifiedPick(const certify::CertifiedPickResult& pick, const LoadedPlant& p, design::Design* d) {
  d->K = pick.K;
  d->A_C = p.lin.A - p.lin.B * pick.K;
  d->spectrum = analysis::ComputeSpectrum(d->A_C);
  d->accepted = pick.certificate.certified;
  d->message = pick.message;
}

std::vector<std::string> DesignStageWarnings(const LoadedPlant& p, const design::Design& d,
                                             const analysis::ControllabilityReport& ctrb,
                                             const certify::CertificateSpec& certificate) {
  std::vector<std::string> warnings = design::DesignWarnings(d);
  if (ctrb.nearly_uncontrollable) {
    warnings.push_back(fmt::format(
        "the plant is controllable, but within {:.3g} of an uncontrollable one ({}; the threshold is "
        "sqrt(u)*||[A B]||_F = {:.3g}): the gains and the certificate are very sensitive to the model",
        ctrb.distance_to_uncontrollability, analysis::ToString(ctrb.distance_measure), ctrb.distance_threshold));
  }
  if (std::string finding = EquilibriumFinding(p); !finding.empty()) warnings.push_back(std::move(finding));
  if (std::string finding = NonUniqueTrimFinding(p); !finding.empty()) warnings.push_back(std::move(finding));
  if (std::string note = certify::MixedScaleNote(p.spec, p.point.x, certificate); !note.empty()) {
    warnings.push_back(std::move(note));
  }
  return warnings;
}

certify::CertificateOptions ProvingOptions(const LoadedPlant& p, const design::Design& d,
                                           certify::CertificateOptions options, const std::string& command,
                                           const certify::ClosedLoopModel* moving) {
  Eigen::VectorXd shift_lower, shift_upper;
  if (moving) {
    const certify::EquilibriumEnclosure e = certify::EncloseEquilibrium(*moving, moving->parameters);
    if (e.enclosed) shift_lower = e.lower, shift_upper = e.upper;
  }
  options.independent_bound =
      certify::verify::IndependentRemainderBound(p.spec, p.point.x, p.point.u, d.K, d.A_C, shift_lower, shift_upper);
  options.time_unit = p.spec.time_unit;
  options.prove = [&p, &d, command](const certify::Certificate& candidate) {
    // The document that would be written, read back as the verifier reads it.
    const report::DesignArtifact a =
        report::MakeDesignArtifact({&p.spec, p.model.get(), &p.point, &p.lin, &d, &candidate, command, nullptr, {}, {}});
    return certify::verify::VerifyDesign(p.spec, report::ClaimOf(report::AsWritten(a), p.spec.file + " (design)")).report;
  };
  return options;
}

certify::SampledCertificateOptions SampledProvingOptions(const LoadedPlant& p, const design::Design& d,
                                                        certify::SampledCertificateOptions options,
                                                        const std::string& command) {
  options.independent_hold =
      certify::verify::IndependentHoldBound(p.spec, p.point.x, p.point.u, d.K, d.A_C, d.controller.sample_period);
  options.time_unit = p.spec.time_unit;
  options.prove = [&p, &d, command](const certify::SampledCertificate& candidate) {
    // The document with only the sampled section, so that the verdict is about it alone.
    const report::DesignArtifact a = report::MakeDesignArtifact(
        {&p.spec, p.model.get(), &p.point, &p.lin, &d, nullptr, command, nullptr, {}, {}, &candidate});
    return certify::verify::VerifyDesign(p.spec, report::ClaimOf(report::AsWritten(a), p.spec.file + " (design)")).report;
  };
  return options;
}

certify::SampledCertificate CertifySampledAsDesigned(const LoadedPlant& p, const design::Design& d,
                                                     const certify::ClosedLoopModel& loop, const std::string& command) {
  certify::ClosedLoopModel held = loop;
  held.moving_equilibrium = false;
  return certify::CertifySampledLoop(held, p.lin.A, p.lin.B, d.controller.sample_period,
                                     SampledProvingOptions(p, d, {}, command));
}

design::DesignOptions DesignOptionsFor(const LoadedPlant& p) {
  design::DesignOptions options;
  options.state_names = p.model->state_names();
  options.input_names = p.model->input_names();
  return options;
}

certify::Certificate CertifyWithTheSpecsShape(const certify::ClosedLoopModel& loop, const certify::CertificateSpec& spec,
                                              const certify::CertificateOptions& options) {
  if (spec.S_rule == certify::CertificateSpec::SRule::kOptimize) {
    return certify::OptimizeCertificateShape(loop, options);
  }
  return certify::CertifyClosedLoop(loop, spec.S, options);
}

DesignOutcome ComputeDesign(const LoadedPlant& p, const DesignRequest& request) {
  const auto controller = design::ReadControllerSpec(p.spec);
  if (!controller) throw InputError({p.spec.file, 1, 1}, "the spec has no 'controller' section to design from");
  certify::CertificateSpec cert_spec = CertificateSpecOf(p);
  if (request.psi > 0) cert_spec.psi = request.psi;

  design::DesignOptions options = DesignOptionsFor(p);
  options.allow_approximate = request.allow_approximate;
  DesignOutcome out;
  out.controllability = analysis::AnalyzeControllability(p.lin.A, p.lin.B);
  design::Design& d = out.design;
  d = design::DesignController(*controller, p.lin.A, p.lin.B, options);

  // Certified objectives: optimise gains and ψ jointly on the interval-proved certificate,
  // starting from the decay-optimal pick (Hurwitz) at ψ = ψ_max/2.
  std::optional<certify::CertifiedPickResult> certified_pick;
  if (!controller->certified_objective.empty()) {
    certify::CertifiedPickOptions cpo;
    certify::StringToCertifiedObjective(controller->certified_objective, &cpo.objective);
    cpo.bounds = controller->pick;
    cpo.equilibrium_shift_limits = controller->equilibrium_shift_limits;
    const certify::CertifiedPickResult r = certify::PickCertifiedGains(
        MakeClosedLoopModel(p, d), p.lin.A, p.lin.B, d.mask, d.K, -d.spectrum.spectral_abscissa, cert_spec.S, cpo);
    AdoptCertifiedPick(r, p, &d);
    if (r.certificate.certified) cert_spec.psi = r.psi;
    certified_pick = r;
  }

  // The loop of the gains that ship, for every certificate below (none without a certificate).
  certify::ClosedLoopModel loop = request.certificate ? MakeClosedLoopModel(p, d) : certify::ClosedLoopModel{};
  std::string decrease_note;  // why the direct decrease proof's level is not claimed, when it is not
  if (request.certificate) {
    certify::CertificateOptions copt;
    copt.psi = cert_spec.psi.value_or(0.0);
    copt.eta_form = cert_spec.eta_form;
    out.certificate = CertifyAboutTheEquilibrium(
        &loop, p, d, copt, request.command,
        [&](const certify::ClosedLoopModel& l, const certify::CertificateOptions& o) {
          return CertifyWithTheSpecsShape(l, cert_spec, o);
        });
    if (out.certificate->S_rule.empty()) out.certificate->S_rule = certify::DescribeS(p.spec, p.point.x, cert_spec);
    certify::Certificate& c = *out.certificate;
    if (c.certified && std::isfinite(c.region_c) && c.region_c > 0 && c.ultimate_c < c.region_c) {
      // How far a proof of this shape could reach with this R (issue 21): sampled, informational.
      const certify::FalsificationBound f =
          certify::FalsifyRegion(loop, c.R, c.ultimate_c, c.region_c);
      c.falsification_c = f.found ? f.level : 0.0;
      c.falsification_scanned_to = f.scanned_to;
    }
    if (c.certified && std::isfinite(c.region_c)) {
      // The direct decrease proof with the same R (issue 21), kept only when the independent
      // verifier proves it together with everything else of the document.
      std::optional<certify::DecreaseRecord> decrease = certify::FindDecreaseRegion(loop, c);
      // The rest of the document was verified with the certificate; this checks the record.
      const auto verified = [&](const certify::DecreaseRecord& record, std::string* failure) {
        c.decrease = record;
        certify::verify::VerifyOptions only;
        only.decrease_only = true;
        // A quarter of `verify`'s budget: the bundled claims take under 2,000 sub-boxes, and a
        // refused level (retried lower below) costs the whole budget. What is proven here is
        // proven by `verify` too (the same subdivision, with more room).
        only.decrease_max_boxes = certify::verify::VerifyOptions{}.decrease_max_boxes / 4;
        // The shell proof gets `verify`'s whole budget (VerifyOptions::decrease_shell_max_boxes,
        // twice the designer's cap per level).
        const report::DesignArtifact a =
            report::MakeDesignArtifact({&p.spec, p.model.get(), &p.point, &p.lin, &d, &c, request.command, nullptr, {}, {}});
        const certify::verify::VerificationReport report =
            certify::verify::VerifyDesign(p.spec, report::ClaimOf(report::AsWritten(a), p.spec.file + " (design)"), only)
                .report;
        *failure = report.first_failure;
        return report.verified();
      };
      if (decrease && decrease->region_c > 0) {
        std::string failure;
        if (!verified(*decrease, &failure)) {
          // The designer's forms (centred, entry-vertex) reach further than the verifier's own in
          // some plants: a lower level, found again under a cap, may still be proven by it.
          const double refused = decrease->region_c;
          std::optional<certify::DecreaseRecord> lower;
          std::string ignored;
          for (double fraction : {0.7, 0.4, 0.15}) {
            certify::DecreaseRegionOptions capped;
            capped.level_cap = fraction * refused;
            std::optional<certify::DecreaseRecord> next = certify::FindDecreaseRegion(loop, c, capped);
            if (next && next->region_c > 0 && verified(*next, &ignored)) {
              next->limited_by_cap = false;
              next->limited_by = fmt::format("the verifier's proof (the designer's level {:.6g} was not proven by it)", refused);
              lower = std::move(next);
              break;
            }
          }
          if (lower) {
            c.decrease = std::move(lower);
          } else {
            c.decrease.reset();
            decrease_note = "the direct decrease proof's level " + fmt::format("{:.6g}", refused) +
                            " was not proven by the verifier (" + failure + "), nor lower levels; only the certificate's own region is claimed";
          }
        }
      }
    }
    if (c.robust && c.R.size() > 0 && c.lambda_min_R > 0) {
      // How far the ranges could grow with this R and ψ (designer's bound; issue 23).
      certify::RobustMarginOptions margin;
      margin.search_common_R = true;  // and with an R of its own per scale, as a design would
      c.robust->margin = certify::FindRobustMargin(loop, c, copt, margin);
    }
  }
  if (request.certificate && controller->sample_period > 0) out.sampled = CertifySampledAsDesigned(p, d, loop, request.command);
  out.warnings = DesignStageWarnings(p, d, out.controllability, cert_spec);
  if (!decrease_note.empty()) out.warnings.push_back(decrease_note);
  out.artifact = report::MakeDesignArtifact({&p.spec, p.model.get(), &p.point, &p.lin, &d,
                                             out.certificate ? &*out.certificate : nullptr, request.command,
                                             certified_pick ? &*certified_pick : nullptr,
                                             controller->certified_objective, out.warnings,
                                             out.sampled ? &*out.sampled : nullptr});
  out.accepted = d.accepted;
  out.certified = (!out.certificate || out.certificate->certified) && (!out.sampled || out.sampled->certified);
  return out;
}

namespace {

// "-1+2i" (six significant digits), as `design` has always printed a closed-loop eigenvalue.
std::string DesignEigenvalueText(std::complex<double> z) {
  if (z.imag() == 0) return fmt::format("{:.6g}", z.real());
  return fmt::format("{:.6g}{:+.6g}i", z.real(), z.imag());
}

// Where the robust certificate's time went (issue 23 asks for the split): not in design.json or
// the reports, which are the same on every run.
std::string RobustTiming(const certify::Certificate& c) {
  if (!c.robust) return "";
  std::string out = fmt::format("linear proof {:.3g} s ({} sub-boxes)", c.robust->linear_seconds, c.robust->linear.boxes);
  if (const auto& common = c.robust->common_lyapunov) {
    out += fmt::format("; common R: semidefinite programs {:.3g} s ({} solves over {} points), candidate proofs {:.3g} s",
                       common->sdp_seconds, common->solves, common->samples, common->proof_seconds);
  }
  return out;
}

}  // namespace

std::string DesignOutcomeToText(const DesignOutcome& outcome, const LoadedPlant& p) {
  const design::Design& d = outcome.design;
  const std::optional<certify::Certificate>& certificate = outcome.certificate;
  std::string out = fmt::format("design of {} (mode {}, structure {})\n", p.spec.name,
                                design::DesignModeToString(d.controller.mode),
                                design::StructureKindToString(d.controller.structure));
  out += "  " + d.message + "\n  K =\n";
  for (Eigen::Index j = 0; j < d.K.rows(); ++j) {
    out += "   ";
    for (Eigen::Index i = 0; i < d.K.cols(); ++i) out += fmt::format(" {:>12.6g}", d.K(j, i));
    out += "\n";
  }
  out += "  closed-loop eigenvalues (damping, time constant):\n";
  const std::string& tu = p.spec.time_unit;
  for (const auto& mode : d.spectrum.modes) {
    out += fmt::format("    {:>24}  ζ = {:.4f}  τ = {:.4g} {}\n", DesignEigenvalueText(mode.eigenvalue), mode.damping_ratio,
                       mode.time_constant, tu);
  }
  if (certificate && certificate->certified) {
    out += "certificate: certified — stabilis verify: " + certificate->verification + "\n";
    out += "  guarantee: " + report::GuaranteeHeadline(*certificate, p.spec) + "\n";
    out += "  formal: " + report::FormalNumbers(*certificate) + "\n";
    if (!certificate->S_rule.empty()) out += "  shape: " + certificate->S_rule + "\n";
    if (const std::string t = report::ShapeSearchText(*certificate); !t.empty()) out += "  shape search: " + t + "\n";
    out += "  " + certificate->message + "\n";
    if (const std::string t = report::TightnessText(*certificate); !t.empty()) out += "  tightness: " + t + "\n";
    if (const std::string t = report::DecreaseText(*certificate); !t.empty()) out += "  decrease proof: " + t + "\n";
    if (const std::string r = report::RobustText(*certificate); !r.empty()) out += "  robust: " + r + "\n";
    if (const std::string t = RobustTiming(*certificate); !t.empty()) out += "  robust timing: " + t + "\n";
  } else if (certificate) {
    out += "certificate: " + certify::CertificateStatusToString(certificate->status) + " — " + certificate->message + "\n";
    out += "  linear part: " + report::FormalNumbers(*certificate) + "\n";
    if (const std::string r = report::RobustText(*certificate); !r.empty()) out += "  robust: " + r + "\n";
    if (const std::string t = RobustTiming(*certificate); !t.empty()) out += "  robust timing: " + t + "\n";
    if (!certificate->S_rule.empty()) out += "  shape: " + certificate->S_rule + "\n";
    if (const std::string t = report::ShapeSearchText(*certificate); !t.empty()) out += "  shape search: " + t + "\n";
  }
  if (const std::optional<certify::SampledCertificate>& s = outcome.sampled) {
    out += fmt::format("sampled certificate (zero-order hold, Ts = {:.6g} {}): {}{}\n", s->sample_period, tu,
                       s->certified ? "certified" : certify::SampledStatusToString(s->status),
                       s->certified ? " — stabilis verify: " + s->verification : "");
    out += "  " + s->message + "\n";
    if (s->certified) {
      out += fmt::format("  from e(0) in {{e' R e <= {:.6g}}} (a ball of radius {:.4g}): e' R e at the samples stays there, "
                         "is below {:.4g} after {:.4g} {} and tends to at most {:.4g}; between samples |e_k| <= ",
                         s->region_c, s->radius, s->attracting_c, s->finite_time, tu, s->ultimate_c);
      for (Eigen::Index k = 0; k < s->final_box.size(); ++k) {
        out += fmt::format("{}{} {:.4g}", k ? ", " : "", p.model->state_names()[static_cast<std::size_t>(k)], s->final_box(k));
      }
      out += " after that\n";
    }
    if (s->largest_sample_period > 0) {
      out += fmt::format("  largest Ts this method certifies: {:.4g} {} ({:.3g} x the controller's)\n",
                         s->largest_sample_period, tu, s->largest_sample_period / s->sample_period);
    }
  }
  if (!d.accepted) out += "design NOT accepted: " + d.message + "\n";
  return out;
}

}  // namespace stabilis::pipeline
