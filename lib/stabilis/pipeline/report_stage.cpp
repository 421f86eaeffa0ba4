// The state-feedback report (report_stage.hpp): BuildStateFeedbackReport computes, the section
// functions below render; MakeReport dispatches between it and the homotopy report.
#include "stabilis/pipeline/report_stage.hpp"

#include <fmt/core.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "stabilis/certify/certificate_spec.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/design/controller_spec.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/pipeline/homotopy_report.hpp"
#include "stabilis/report/guarantee.hpp"
#include "stabilis/report/json_values.hpp"
#include "stabilis/report/markdown.hpp"
#include "stabilis/report/svg_plot.hpp"

namespace stabilis::pipeline {
namespace {

using nlohmann::json;
using report::DoubleToJson;
using report::MatrixMarkdown;
using report::Num;

std::string Symbolic(const model::ExprMatrix& M, const std::string& name, const std::vector<std::string>& rows,
                     const std::vector<std::string>& cols) {
  std::string s;
  for (int i = 0; i < M.rows; ++i) {
    for (int j = 0; j < M.cols; ++j) {
      if (M(i, j).is_zero()) continue;
      s += fmt::format("- {}[{}, {}] = `{}`\n", name, rows[i], cols[j], model::PlantModel::ToText(M(i, j)));
    }
  }
  return s.empty() ? "- all entries are zero\n" : s;
}

// "T [K]", or the bare name when the spec gives no unit.
std::string NameWithUnit(const model::Variable& v) { return v.unit.empty() ? v.name : v.name + " [" + v.unit + "]"; }

// One panel per state (or input), stacked over a shared time axis: quantities of different units
// and scales each get their own y axis (issue #17, the CSTR's T ≈ 350 K beside C_A ≈ 0.5). In a
// panel the proposed controller is solid and the baseline dashed, in the quantity's colour, over
// the operating point x*_i (u*_i) as a thin reference line.
report::PanelFigure TrajectoryFigure(const std::string& title, const std::vector<model::Variable>& variables,
                                     const Eigen::VectorXd& point, const std::string& time_unit,
                                     const ControllerRuns& pc, const ControllerRuns* smc, bool inputs) {
  report::PanelFigure figure;
  figure.title = title;
  figure.xlabel = "t [" + time_unit + "]";
  // At most ~1500 points a series (SVG size): every sample of the first 2 %, then thinned.
  auto series = [&](const sim::Trajectory& tr, int c, const std::string& who, bool dashed) {
    report::PlotSeries s;
    s.title = who;
    s.dashed = dashed;
    s.color = report::PanelColor(static_cast<std::size_t>(c));
    const size_t head = tr.size() / 50, stride = std::max<size_t>(1, tr.size() / 1500);
    for (size_t k = 0; k < tr.size(); ++k) {
      if (k > head && k % stride != 0 && k + 1 != tr.size()) continue;
      s.x.push_back(tr.t[k]);
      s.y.push_back(inputs ? tr.U(k, c) : tr.X(k, c));
    }
    return s;
  };
  for (size_t i = 0; i < variables.size(); ++i) {
    const int c = static_cast<int>(i);
    report::PlotSpec panel;
    panel.ylabel = NameWithUnit(variables[i]);
    panel.series.push_back(series(pc.nominal.trajectory, c, "proposed", false));
    if (smc) panel.series.push_back(series(smc->nominal.trajectory, c, "SMC", true));
    if (c < point.size()) panel.reference = report::PlotReference{variables[i].name + "*", point(c)};
    figure.panels.push_back(std::move(panel));
  }
  return figure;
}

// One row of the RMSE table; the "published" column only when the spec gives published values.
std::string RmseRow(const char* who, const ControllerRuns& r, std::optional<double> published,
                    bool with_published) {
  const auto& mc = r.monte_carlo.rmse;
  const std::string last =
      with_published ? fmt::format(" {} |", published ? fmt::format("{:.4f}", *published) : "—")
                     : "";
  return fmt::format("| {} | {:.4f} | {:.4f} | {:.4f} ± {:.4f} | [{:.4f}, {:.4f}] |{}\n", who,
                     r.nominal.rmse, r.noise_free.rmse, mc.mean, mc.std, mc.min, mc.max, last);
}

std::string IntegratorName(sim::Integrator i) {
  switch (i) {
    case sim::Integrator::kRosenbrock: return "Rodas4 Rosenbrock";
    case sim::Integrator::kExponential: return "ExpRK4 exponential";
    default: return "CVODE BDF";
  }
}

// What a report is rendered into.
struct Page {
  const StateFeedbackReport& report;
  ReportFiles* files;
  json* summary;
  std::string md;
};

void PlantSections(Page* page) {
  const LoadedPlant& p = page->report.plant;
  const auto& names_x = p.model->state_names();
  const auto& names_u = p.model->input_names();
  std::string& md = page->md;
  md += "## Plant\n\n";
  md += fmt::format("{} states ({}), {} inputs ({}).\n\n", p.spec.n(), fmt::join(names_x, ", "), p.spec.m(),
                    fmt::join(names_u, ", "));
  md += "| state | ẋ = f(x, u) |\n|---|---|\n";
  for (int i = 0; i < p.spec.n(); ++i) {
    md += fmt::format("| {} | `{}` |\n", names_x[i], model::PlantModel::ToText(p.model->f_symbolic()[i]));
  }
  md += fmt::format("\nOperating point: x* = ({}), u* = ({}); {}.\n\n", fmt::join(p.point.x, ", "),
                    fmt::join(p.point.u, ", "),
                    p.point.is_equilibrium ? "an equilibrium"
                    : p.spec.operating_point.declared_equilibrium
                        ? fmt::format("**not an equilibrium** (‖f‖ = {})", Num(p.point.residual.norm()))
                        : fmt::format("**not an equilibrium**, as the spec declares (‖f‖ = {})",
                                      Num(p.point.residual.norm())));
  md += "## Linearization at the operating point (exact, symbolic in the parameters)\n\n";
  const GiNaC::exmap at = p.model->PointMap(p.point.x_exact, p.point.u_exact);
  md += Symbolic(model::PlantModel::Substitute(p.model->dfdx_symbolic(), at), "A", names_x, names_x);
  md += Symbolic(model::PlantModel::Substitute(p.model->dfdu_symbolic(), at), "B", names_x, names_u);
  md += fmt::format("\nNumerically (the exact values rounded{}):\n\n", p.lin.exact ? "; A and B are rational" : "");
  md += "A =\n\n" + MatrixMarkdown(p.lin.A, names_x, names_x) + "\nB =\n\n" + MatrixMarkdown(p.lin.B, names_x, names_u) +
        "\n";
  md += "## Controllability\n\n```\n" + page->report.design.controllability.Summary() + "\n```\n\n";
  (*page->summary)["controllable"] = page->report.design.controllability.controllable;
}

void GainsSection(Page* page) {
  const LoadedPlant& p = page->report.plant;
  const design::Design& d = page->report.design.design;
  std::string& md = page->md;
  md += "## Gains\n\n" + d.message + "\n\nu = u* − K (x − x*), K =\n\n" +
        MatrixMarkdown(d.K, p.model->input_names(), p.model->state_names()) + "\n";
  md += "Closed-loop spectrum:\n\n| λ | ζ | τ [" + p.spec.time_unit + "] |\n|---|---|---|\n";
  json spectrum = json::array();
  for (const auto& m : d.spectrum.modes) {
    md += fmt::format("| {}{} | {:.4f} | {} |\n", Num(m.eigenvalue.real()),
                      m.eigenvalue.imag() == 0 ? "" : fmt::format(" {:+.6g}i", m.eigenvalue.imag()), m.damping_ratio,
                      Num(m.time_constant));
    spectrum.push_back({DoubleToJson(m.eigenvalue.real()), DoubleToJson(m.eigenvalue.imag())});
  }
  (*page->summary)["K"] = report::MatrixToJson(d.K);
  (*page->summary)["spectrum"] = spectrum;
  (*page->summary)["accepted"] = page->report.design.accepted;
}

// The headline: what is guaranteed, said first and again in the certificate's section.
std::string Guarantee(const StateFeedbackReport& r) {
  if (!r.design.certificate) return {};
  const certify::Certificate& c = *r.design.certificate;
  const VerifyStageResult& v = *r.verification;
  if (c.certified && v.verified()) {
    return "**Guarantee, proven** (`stabilis verify`: " + v.report.BriefReport() +
           "): " + report::GuaranteeMarkdown(c, r.plant.spec) + "\n\n";
  }
  return "**No guarantee.** " + c.message + "\n\n`stabilis verify`: **" + v.report.BriefReport() + "**\n\n";
}

void CertificateSection(Page* page) {
  const StateFeedbackReport& r = page->report;
  std::string& md = page->md;
  if (!r.design.certificate) {
    md += "No certificate was computed.\n\n";
    return;
  }
  const certify::Certificate& c = *r.design.certificate;
  const VerifyStageResult& v = *r.verification;
  md += "\n## Guarantee\n\n" + Guarantee(r);
  md += "### Certificate of uniform ultimate boundedness\n\n";
  if (c.status == certify::Certificate::Status::kNoRegion) {
    // No level holds: δ̄, η, ε and the region were never set; what the scan found instead.
    md += fmt::format("| ψ | μ | φ | smallest η(c)/(φc) scanned | at level c | bound |\n"
                      "|---|---|---|---|---|---|\n"
                      "| {} | {} | {} | {} | {} | {} |\n\n",
                      Num(c.psi), Num(c.mu), Num(c.phi), c.min_eta_ratio > 0 ? Num(c.min_eta_ratio) : "—",
                      c.min_eta_ratio > 0 ? Num(c.min_eta_ratio_c) : "—", certify::CertificateBoundToString(c.bound));
  } else {
    // Two bounds on ‖e‖², named apart (they were both "ε"): the level bound ε_c, the envelope's
    // floor from t = 0 with δ̄ over all of Ω_c; the finite-time bound ε_T, its floor after the
    // finite time T, inside the attracting level with δ̄ there.
    md += fmt::format(
        "| ψ | μ | φ | δ̄ | η | level bound ε_c | region c | ball radius | finite time T [{}] | "
        "attracting level | finite-time bound ε_T | bound |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n"
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n\n",
        r.plant.spec.time_unit, Num(c.psi), Num(c.mu), Num(c.phi), Num(c.delta_bar), Num(c.eta),
        Num(c.eps), Num(c.region_c), Num(c.region_radius), Num(c.finite_time), Num(c.attracting_c),
        Num(c.eps_attracting), certify::CertificateBoundToString(c.bound));
    md += "Level bound: ‖e(t)‖² ≤ μ e^(−φt) ‖e(0)‖² + ε_c for every start in Ω_c = {eᵀRe ≤ c}. "
          "Finite-time bound: after T, e is inside the attracting level a and "
          "‖e(t)‖² ≤ μ e^(−φ(t−T)) ‖e(T)‖² + ε_T, so ‖e‖² ends below ε_T; the headline's ball after T "
          "is √(a/λ_min(R)) ≥ √ε_T.\n\n";
  }
  md += "Status `" + certify::CertificateStatusToString(c.status) + "`: " + c.message + "\n\n";
  if (!c.S_rule.empty()) md += "Shape: " + c.S_rule + " in A_CᵀR + RA_C + ψR = −S.\n\n";
  if (const std::string t = report::ShapeSearchText(c); !t.empty()) md += "Shape search: " + t + ".\n\n";
  if (const std::string t = report::TightnessText(c); !t.empty()) md += "Tightness: " + t + ".\n\n";
  if (const std::string t = report::DecreaseText(c); !t.empty()) md += "Direct decrease proof: " + t + ".\n\n";
  md += "How δ̄ was bounded: " + c.proof + "\n\n";
  md += fmt::format("`stabilis verify` re-derives all of it from the spec and K ({}{}): **{}**.\n\n",
                    certify::verify::MethodToString(v.report.method),
                    v.exact_data ? ", exact rational data" : ", A and B irrational", v.report.BriefReport());
  json& summary = *page->summary;
  summary["certificate"] = {{"status", certify::CertificateStatusToString(c.status)}, {"certified", c.certified},
                            {"psi", DoubleToJson(c.psi)}, {"mu", DoubleToJson(c.mu)}, {"phi", DoubleToJson(c.phi)},
                            {"eps", DoubleToJson(c.eps)}, {"region_c", DoubleToJson(c.region_c)},
                            {"finite_time", DoubleToJson(c.finite_time)},
                            {"final_radius", DoubleToJson(c.final_radius)}};
  summary["verified"] = v.verified();
  summary["verdict"] = certify::verify::VerdictToString(v.report.verdict);

  const certify::PsiTuningResult& t = *r.eps_of_psi;
  report::PlotSpec plot;
  plot.title = "certified finite-time bound eps_T(psi) (interval proof)";
  plot.xlabel = "psi";
  plot.ylabel = "eps_T";
  plot.log_y = true;
  report::PlotSeries series;
  series.title = "eps_T";
  int finite = 0;
  for (const auto& [psi, eps] : t.eps_curve) {
    series.x.push_back(psi);
    series.y.push_back(eps);
    finite += std::isfinite(eps);
  }
  plot.series.push_back(series);
  md += "### The finite-time bound ε_T(ψ)\n\n";
  if (finite > 0) {
    (*page->files)["eps_psi.svg"] = report::RenderSvg(plot);
    md += "![eps_T(psi)](eps_psi.svg)\n\n";
  }
  md += fmt::format(
      "{} of {} sampled ψ in (0, ψ_max = {}) certify a region. {}\n\n", finite, t.eps_curve.size(),
      Num(t.psi_max),
      t.ok ? fmt::format("Best: ψ = {} with ε_T = {}{}.", Num(t.psi_best), Num(t.eps_best),
                         t.interior_minimum ? " (an interior minimum: ε_T does not keep falling as "
                                              "ψ grows towards ψ_max)"
                                            : "")
           : "No ψ certifies a region with these gains and disturbance bounds.");
  summary["psi_best"] = t.ok ? DoubleToJson(t.psi_best) : json(nullptr);
}

// The robust certificate (issue 23): the box, φ over it, the margin with its plot, and the runs on
// plants drawn from the box.
void RobustSection(Page* page) {
  const StateFeedbackReport& r = page->report;
  if (!r.design.certificate || !r.design.certificate->robust) return;
  const certify::Certificate& c = *r.design.certificate;
  const certify::RobustRecord& rr = *c.robust;
  std::string& md = page->md;
  md += "## Robustness over the parameter ranges\n\n";
  md += "The spec gives ranges for some parameters. The certificate above is claimed for every parameter vector p in "
        "the box of all of them at once, with one R: the remainder is bounded over the region times the box, and "
        "φ is the smallest λ_min(S′(p), R), S′(p) = −(A_C(p)ᵀR + RA_C(p) + ψR), over the box (branch and bound over "
        "sub-boxes with interval, centred and Jacobian-vertex forms; lib/stabilis/certify/robust_certificate.hpp). "
        "The controller stays the nominal one: x*, u* and K are not re-trimmed at p. ";
  if (const auto& e = rr.equilibrium) {
    md += fmt::format(
        "The operating point is an equilibrium only at the nominal p, and the certificate about x* with "
        "f(x*, u*; p) as a constant disturbance did not hold; so the certificate is about each plant's own equilibrium "
        "x_e(p) under the law, e = x − x_e(p) (the moving form, lib/stabilis/certify/moving_equilibrium.hpp). "
        "Krawczyk's test proves that for every p in the box there is exactly one x_e(p) in a box around x*, with "
        "‖x_e(p) − x*‖ ≤ {}; the linear part is proven over that box (the interval and Jacobian-vertex forms: the "
        "centred form would need x_e's own derivative in p), δ has no constant term, and Ω_c, ε and the "
        "ultimate box are centred on x_e(p). `stabilis verify` repeats Krawczyk's test in ball arithmetic.\n\n",
        Num(e->displacement));
  } else {
    md += "Where the operating point is an equilibrium only at the nominal p, f(x*, u*; p) is carried as a constant "
          "disturbance.\n\n";
  }
  md += "| parameter | nominal | lower | upper |\n|---|---|---|---|\n";
  for (int k = 0; k < rr.box.size(); ++k) {
    md += fmt::format("| {} | {} | {} | {} |\n", rr.box.names[static_cast<std::size_t>(k)], Num(rr.box.nominal(k)),
                      Num(rr.box.lower(k)), Num(rr.box.upper(k)));
  }
  md += "\n" + report::RobustText(c) + ".\n\n";
  json entry = {{"phi_nominal", DoubleToJson(rr.phi_nominal)}, {"phi_box", DoubleToJson(c.phi)},
                {"sub_boxes", rr.linear.boxes}};
  if (const auto& e = rr.equilibrium) entry["equilibrium_displacement"] = DoubleToJson(e->displacement);
  if (const auto& m = rr.margin) {
    entry["margin"] = DoubleToJson(m->margin);
    entry["margin_limited_by"] = m->limited_by;
    entry["limiting_parameter"] = m->limiting_parameter;
  }
  if (!r.robust_scan.empty()) {
    report::PlotSpec plot;
    plot.title = "the certificate on the ranges scaled by s about the nominal values";
    plot.xlabel = "s (1 = the spec's ranges)";
    plot.ylabel = "relative to s = 0";
    report::PlotSeries phi, level;
    phi.title = "phi over the box / nominal phi";
    level.title = "certified level c / c at s = 0";
    const double phi0 = r.robust_scan.front().phi, c0 = r.robust_scan.front().region_c;
    for (const certify::RobustScalePoint& q : r.robust_scan) {
      phi.x.push_back(q.scale);
      phi.y.push_back(phi0 > 0 ? std::max(q.phi, 0.0) / phi0 : 0.0);
      level.x.push_back(q.scale);
      level.y.push_back(c0 > 0 ? q.region_c / c0 : 0.0);
    }
    plot.series = {phi, level};
    (*page->files)["robust_margin.svg"] = report::RenderSvg(plot);
    md += "![robust margin](robust_margin.svg)\n\n";
    md += "The plot redoes the certificate (R, ψ and K kept) on the box scaled by s: φ over the box and the largest "
          "level it certifies, both relative to the nominal certificate (s = 0); the margin is where no level is "
          "left.\n\n";
  }
  if (const std::optional<RobustStudy>& st = r.robust_study; st && st->checked) {
    std::string tightest;
    for (Eigen::Index k = 0; k < st->tightest_point.size(); ++k) {
      tightest += fmt::format("{}{} = {}", k ? ", " : "", rr.box.names[static_cast<std::size_t>(k)], Num(st->tightest_point(k)));
    }
    md += fmt::format("Against the runtime's controller on plants drawn from the box ({} runs: {} vertices, the "
                      "tightest point and {} uniform draws, {} {} each, starts on the boundary of Ω_c, disturbances: "
                      "{}): **{} of {}** stayed inside the proven sets (largest eᵀRe/c after the start {}{}).{}\n\n",
                      st->runs, st->vertices, st->runs - st->vertices - (st->tightest_point.size() > 0 ? 1 : 0),
                      Num(st->t_final), r.plant.spec.time_unit, st->disturbances, st->held, st->runs,
                      Num(st->max_level_ratio),
                      st->box_checked ? "; largest |e_k|/final_box_k after the finite time " + Num(st->max_box_ratio)
                                      : "; the final box lies below 1000 × the integrator's atol and is not checked",
                      st->failure.empty() ? "" : " A run did not finish: " + st->failure);
    if (!tightest.empty()) {
      md += fmt::format("At the tightest point ({}) the run reached eᵀRe/c = {}{}: how close the worst case of the bound "
                        "comes to a simulated trajectory (1 would be touching).\n\n",
                        tightest, Num(st->tightest_level_ratio),
                        st->box_checked ? fmt::format(" and |e_k|/final_box_k = {} after the finite time", Num(st->tightest_box_ratio))
                                        : "");
    }
    entry["runs"] = st->runs;
    entry["runs_inside"] = st->held;
    entry["max_level_ratio"] = DoubleToJson(st->max_level_ratio);
    entry["max_box_ratio"] = DoubleToJson(st->max_box_ratio);
  }
  (*page->summary)["robust"] = entry;
}

// The sampled certificate (issue 22) and the runtime's sampled controller against it.
void SampledSection(Page* page) {
  const StateFeedbackReport& r = page->report;
  if (!r.design.sampled) return;
  const certify::SampledCertificate& s = *r.design.sampled;
  const auto& names_x = r.plant.model->state_names();
  const std::string& tu = r.plant.spec.time_unit;
  const bool ranges = !r.plant.spec.UncertainParameters().empty();  // the runs below are nominal
  std::string& md = page->md;
  md += fmt::format("## Sampled controller (zero-order hold, Ts = {} {})\n\n", Num(s.sample_period), tu);
  md += "The certificate above is for the continuous law. The embedded controller computes u = u* − K(x(kTs) − x*) "
        "and holds it for Ts; this section certifies that loop (Φ = e^(ATs) − ΓBK, the shifted Stein equation "
        "ΦᵀRΦ − e^(−ψTs)R = −I, the hold's remainder, disturbances and inter-sample excursion bounded by interval "
        "enclosures; lib/stabilis/certify/sampled_certificate.hpp).\n\n";
  md += fmt::format("Status `{}`: {}{}\n\n", certify::SampledStatusToString(s.status), s.message,
                    s.verification.empty() ? "" : " — `stabilis verify`: **" + s.verification + "**");
  json entry = {{"status", certify::SampledStatusToString(s.status)}, {"certified", s.certified},
                {"sample_period", DoubleToJson(s.sample_period)},
                {"largest_sample_period", DoubleToJson(s.largest_sample_period)}};
  if (s.status != certify::SampledCertificate::Status::kNoSolution &&
      s.status != certify::SampledCertificate::Status::kNumericalFailure) {
    md += fmt::format("| ψ | ρ(Φ) | ‖Φ‖_R ≤ | μ | ζ̄ | region c | ball radius | finite time [{}] | attracting level | "
                      "ultimate level |\n|---|---|---|---|---|---|---|---|---|---|\n"
                      "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n\n",
                      tu, Num(s.psi), Num(s.spectral_radius), Num(s.contraction), Num(s.mu), Num(s.zeta_bar), Num(s.region_c),
                      Num(s.radius), Num(s.finite_time), Num(s.attracting_c), Num(s.ultimate_c));
  }
  if (s.certified) {
    std::vector<std::string> box;
    for (Eigen::Index k = 0; k < s.final_box.size(); ++k) {
      box.push_back(fmt::format("|{} − {}*| ≤ {}", names_x[static_cast<std::size_t>(k)], names_x[static_cast<std::size_t>(k)],
                                Num(s.final_box(k))));
    }
    md += fmt::format("**Proven for the sampled loop:** from every e(0) with eᵀRe ≤ {} (the ball ‖e‖ ≤ {} lies inside), "
                      "e(kTs) stays in that set, is inside eᵀRe ≤ {} after {} {}, and from then on, at every instant "
                      "and not only at the samples, {}{}.\n\n",
                      Num(s.region_c), Num(s.radius), Num(s.attracting_c), Num(s.finite_time), tu,
                      fmt::join(box, ", "), ranges ? "; for every plant of the spec's parameter box" : "");
  }
  if (s.largest_sample_period > 0) {
    md += fmt::format("Largest Ts this method certifies (bisection, ψ = ψ_max/2 at each Ts): **{} {}**, {} × the "
                      "controller's.\n\n",
                      Num(s.largest_sample_period), tu, Num(s.largest_sample_period / s.sample_period));
  }
  if (const std::optional<SampledStudy>& st = r.sampled_study) {
    if (st->checked) {
      md += fmt::format("Against the runtime's sampled controller on the nonlinear plant{} ({} {} each, disturbances: {}): "
                        "{} of {} runs from the boundary of the region stayed inside the proven sets (largest "
                        "eᵀRe/c at the samples after the start {}; {}).{}\n\n",
                        ranges ? " at the nominal parameters" : "", Num(st->t_final), tu, st->disturbances, st->held,
                        st->runs, Num(st->max_level_ratio),
                        st->box_checked ? "largest |e_k|/final_box_k after the finite time " + Num(st->max_box_ratio)
                                        : "the final box lies below 1000 × the integrator's atol and is not checked",
                        st->failure.empty() ? "" : " A run did not finish: " + st->failure);
    }
    if (st->diverging_period > 0) {
      md += fmt::format("The noise-free sampled loop still converges at Ts = {} {} and no longer at {} {}; the largest "
                        "certified Ts is **{}** of the latter (1 would be a perfect certificate).\n\n",
                        Num(st->converging_period), tu, Num(st->diverging_period), tu, Num(st->ratio));
    }
    entry["runs"] = st->runs;
    entry["box_checked"] = st->box_checked;
    entry["max_level_ratio"] = DoubleToJson(st->max_level_ratio);
    entry["max_box_ratio"] = DoubleToJson(st->max_box_ratio);
    entry["runs_inside"] = st->held;
    entry["diverging_period"] = DoubleToJson(st->diverging_period);
    entry["certified_to_diverging_ratio"] = DoubleToJson(st->ratio);
  }
  const Eigen::VectorXd& rate_limits = r.design.design.controller.rate_limits;
  if (rate_limits.size() > 0 && rate_limits.array().isFinite().any()) {
    md += "Not covered: the rate limits (they change the held command).\n\n";
  }
  (*page->summary)["sampled_certificate"] = entry;
}

// "uniform01 × 0.1/0.2 held 0.001 s", or "none" for a channel with no nonzero amplitude.
std::string ChannelText(const sim::DisturbanceChannel& c, const std::string& time_unit) {
  if (!c.active()) return "none";
  std::vector<std::string> amplitudes;
  for (double a : c.amplitude) amplitudes.push_back(Num(a));
  return fmt::format("{} × {} held {} {}", sim::DistributionToString(c.distribution), fmt::join(amplitudes, "/"),
                     Num(c.hold), time_unit);
}

void SimulationSection(Page* page) {
  const StateFeedbackReport& r = page->report;
  if (!r.simulation) return;
  const SimulationOutcome& s = *r.simulation;
  ReportFiles& files = *page->files;
  files["simulation.json"] = s.document.dump(1) + "\n";
  const ControllerRuns* smc = s.baseline ? &*s.baseline : nullptr;
  const std::string legend =
      smc ? " (proposed solid, sliding-mode baseline dashed)" : " (proposed)";
  const model::PlantSpec& spec = r.plant.spec;
  files["states.svg"] = report::RenderPanelsSvg(
      TrajectoryFigure("states" + legend, spec.states, r.plant.point.x, spec.time_unit, s.proposed, smc, false));
  files["inputs.svg"] = report::RenderPanelsSvg(
      TrajectoryFigure("inputs" + legend, spec.inputs, r.plant.point.u, spec.time_unit, s.proposed, smc, true));
  const auto& o = s.spec.options;
  std::string& md = page->md;
  md += "## Simulation\n\n";
  const sim::Integrator run_integrator = s.proposed.nominal.integrator;
  const sim::Integrator clean_integrator = s.proposed.noise_free.integrator;
  const std::string integrators =
      run_integrator == clean_integrator
          ? IntegratorName(run_integrator)
          : IntegratorName(run_integrator) + " (noise-free runs: " + IntegratorName(clean_integrator) + ")";
  const bool random = o.input.active() || o.state.active();
  md += fmt::format("x0 = ({}), {} {}, {} rtol {} atol {}; input disturbance {}; state disturbance {}; {}.\n\n",
                    fmt::join(s.spec.x0, ", "), Num(o.t_final), spec.time_unit, integrators, Num(o.rtol), Num(o.atol),
                    ChannelText(o.input, spec.time_unit), ChannelText(o.state, spec.time_unit),
                    random ? fmt::format("seed {}; Monte Carlo over {} seeds", s.spec.seed, s.proposed.monte_carlo.runs)
                           : std::string("no disturbance, so one run (every seed would give the same)"));
  md += "![states](states.svg)\n\n![inputs](inputs.svg)\n\n";
  const bool published = s.spec.published_proposed || s.spec.published_baseline;
  md += fmt::format(
      "RMSE, √((1/T)∫‖x − x*‖²dt):\n\n| controller | seed run | noise-free | "
      "Monte Carlo mean ± std | [min, max] |{}\n|---|---|---|---|---|{}\n",
      published ? " published |" : "", published ? "---|" : "");
  md += RmseRow("proposed", s.proposed, s.spec.published_proposed, published);
  if (smc) md += RmseRow("sliding mode (SMC)", *smc, s.spec.published_baseline, published);
  if (!s.spec.published_source.empty()) md += "\nPublished values: " + s.spec.published_source + ".\n";
  if (!s.spec.published_note.empty()) md += "\n" + s.spec.published_note + "\n";
  md += "\n";
  if (smc) {
    int wins = 0;
    for (size_t k = 0; k < s.proposed.monte_carlo.rmse_per_run.size(); ++k) {
      wins += s.proposed.monte_carlo.rmse_per_run[k] < smc->monte_carlo.rmse_per_run[k];
    }
    md += fmt::format("The proposed controller beats SMC on {} of {} seeds.\n\n", wins,
                      s.proposed.monte_carlo.runs);
  }
  if (s.spec.published_proposed) {
    const double pub = *s.spec.published_proposed, free = s.proposed.noise_free.rmse;
    if (pub < free) {
      md += fmt::format(
          "**The published value of the proposed controller {:.4f} is below the noise-free RMSE of "
          "these gains ({:.4f}).** "
          "The Monte Carlo minimum is {:.4f}.\n\n",
          pub, free, s.proposed.monte_carlo.rmse.min);
    } else {
      md += fmt::format(
          "The published value of the proposed controller {:.4f} lies above the noise-free RMSE "
          "({:.4f}).\n\n",
          pub, free);
    }
  }
  const auto& m = s.proposed.nominal_metrics;
  md += fmt::format("Proposed, seed run: settling ({}% band) {}, overshoot {:.2f} %, max |u| {}.\n\n",
                    Num(100 * s.spec.metrics.settling_band),
                    m.settled ? Num(m.settling_time) + " " + spec.time_unit : "not reached",
                    m.overshoot_percent, Num(m.max_abs_u));
  if (m.claim_checked) {
    md += fmt::format(
        "Certificate along the run: max eᵀRe/c = {}, max ‖e‖²/(μe^(−φt)‖e(0)‖² + ε_c) = {}: the "
        "claim **{}**.\n\n",
        Num(m.max_region_level), Num(m.max_envelope_ratio), m.claim_held ? "held" : "was violated");
  } else {
    md += "Certificate along the run: not checked — the design certifies no region, or x0 lies outside it.\n\n";
  }
  if (s.proposed.monte_carlo.claims_checked > 0) {
    md += fmt::format("Over the Monte Carlo: the certificate's claim was checked on {} runs and held on {}.\n\n",
                      s.proposed.monte_carlo.claims_checked, s.proposed.monte_carlo.claims_held);
  }
  const auto stat = [](const sim::Statistic& st) {
    return json{{"mean", DoubleToJson(st.mean)}, {"std", DoubleToJson(st.std)}, {"min", DoubleToJson(st.min)},
                {"max", DoubleToJson(st.max)}};
  };
  json& summary = *page->summary;
  summary["simulation"] = {{"proposed_rmse", stat(s.proposed.monte_carlo.rmse)},
                           {"proposed_noise_free_rmse", DoubleToJson(s.proposed.noise_free.rmse)},
                           {"proposed_seed_rmse", DoubleToJson(s.proposed.nominal.rmse)}};
  if (smc) {
    summary["simulation"]["baseline_rmse"] = stat(smc->monte_carlo.rmse);
    summary["simulation"]["baseline_noise_free_rmse"] = DoubleToJson(smc->noise_free.rmse);
  }
}

}  // namespace

bool StateFeedbackReport::ok() const {
  return design.accepted && (!design.certificate || (verification && verification->verified()));
}

StateFeedbackReport BuildStateFeedbackReport(LoadedPlant plant, const ReportRequest& request) {
  StateFeedbackReport r{std::move(plant), {}, {}, {}, {}, {}, {}, {}, {}};
  const LoadedPlant& p = r.plant;
  DesignRequest design_request;
  design_request.command = request.command;
  BeginStage(request.progress, "design and certificate");
  r.design = ComputeDesign(p, design_request);
  r.design_text = report::DesignArtifactToJson(r.design.artifact).dump(1) + "\n";
  if (r.design.certificate) {
    const certify::Certificate& c = *r.design.certificate;
    // The independent re-check runs on the design.json as written (its text), in memory.
    BeginStage(request.progress, "independent verification");
    r.verification = VerifyDesignText(p.spec, r.design_text, "design.json");
    // ε(ψ): the interval-proved certificate over ψ ∈ (0, ψ_max).
    const certify::CertificateSpec cs = CertificateSpecOf(p);
    certify::CertificateOptions search;
    search.psi = c.psi;
    search.eta_form = cs.eta_form;
    search.estimate = false;
    certify::PsiTuningOptions topt;
    topt.curve_points = 40;
    if (request.progress) {
      topt.progress = [&request](int done, int budget) { request.progress("eps_T(psi) scan", done, budget); };
    }
    r.eps_of_psi = certify::TunePsi(MakeClosedLoopModel(p, r.design.design), cs.S, search, topt);
  }
  if (sim::ReadSimulationSpec(p.spec)) {
    BeginStage(request.progress, "simulation");
    r.simulation = RunSimulations(p, r.design.artifact, {request.seeds, request.progress, request.command, {}});
  }
  if (r.design.certificate && r.design.certificate->robust && r.design.certificate->R.size() > 0 &&
      r.design.certificate->lambda_min_R > 0) {
    const certify::Certificate& c = *r.design.certificate;
    BeginStage(request.progress, "robustness over the parameter box");
    double top = 2.0;
    if (const auto& m = c.robust->margin) top = std::max(top, 1.25 * (std::isfinite(m->failed_at) ? m->failed_at : m->margin));
    std::vector<double> scales;
    for (int k = 0; k <= 24; ++k) scales.push_back(top * k / 24);
    certify::CertificateOptions options;
    options.psi = c.psi;
    certify::ClosedLoopModel loop = MakeClosedLoopModel(p, r.design.design);
    loop.moving_equilibrium = c.robust->equilibrium.has_value();
    r.robust_scan = certify::ScanRobustScale(loop, c, options, scales);
    if (c.certified) r.robust_study = StudyRobustLoop(p, r.design.artifact, c);
  }
  if (r.design.sampled) {
    BeginStage(request.progress, "sampled controller study");
    r.sampled_study = StudySampledLoop(p, r.design.artifact, *r.design.sampled);
  }
  return r;
}

ReportFiles RenderStateFeedbackReport(const StateFeedbackReport& r, const std::string& command) {
  const model::PlantSpec& spec = r.plant.spec;
  ReportFiles files;
  // time_unit: the unit of every time in the summary (the spec's `time_unit:`, e.g. finite_time).
  json summary = {{"schema", "stabilis.report-summary"}, {"schema_version", 1}, {"spec", spec.name},
                  {"time_unit", spec.time_unit}};
  Page page{r, &files, &summary, {}};
  std::string& md = page.md;
  md += fmt::format("# {} — Stabilis report\n\n", spec.title.empty() ? spec.name : spec.title);
  md += fmt::format("> GENERATED by stabilis {} — do not edit. Command: `{}`. Spec `{}`, sha256 `{}`.\n\n",
                    STABILIS_VERSION, command, spec.file, spec.hash);
  if (!spec.source.empty()) md += "Source: " + spec.source + "\n\n";
  md += Guarantee(r);
  if (!r.design.warnings.empty()) {
    md += "**Warnings:**\n\n";
    for (const std::string& w : r.design.warnings) md += "- " + w + "\n";
    md += "\n";
  }
  PlantSections(&page);
  files["design.json"] = r.design_text;
  GainsSection(&page);
  CertificateSection(&page);
  RobustSection(&page);
  SampledSection(&page);
  SimulationSection(&page);
  if (!spec.notes.empty()) md += "## Notes from the spec\n\n" + spec.notes + "\n";
  files["report.md"] = md;
  files["summary.json"] = summary.dump(1) + "\n";
  return files;
}

RenderedReport MakeReport(const model::PlantSpec& spec, const ReportRequest& request) {
  if (homotopy::IsHomotopySpec(spec)) {
    const HomotopyReport report = BuildHomotopyReport(spec, request.progress);
    return {RenderHomotopyReport(report, request.command), report.ok()};
  }
  const StateFeedbackReport report = BuildStateFeedbackReport(LoadPlant(spec, true), request);
  return {RenderStateFeedbackReport(report, request.command), report.ok()};
}

}  // namespace stabilis::pipeline
