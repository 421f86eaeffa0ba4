// The homotopy report (homotopy_report.hpp): the numbers first (BuildHomotopyReport), then the
// text, plots and documents (RenderHomotopyReport), all in memory.
#include "stabilis/pipeline/homotopy_report.hpp"

#include <fmt/core.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "stabilis/homotopy/affine_model.hpp"
#include "stabilis/homotopy/feedback_linearization.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/homotopy/sampled_simulation.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/pipeline/homotopy_target.hpp"
#include "stabilis/report/homotopy_design_json.hpp"
#include "stabilis/report/homotopy_runs_json.hpp"
#include "stabilis/report/json_values.hpp"
#include "stabilis/report/markdown.hpp"
#include "stabilis/report/svg_plot.hpp"

namespace stabilis::pipeline {
namespace {

namespace hm = stabilis::homotopy;
using nlohmann::json;
using report::DoubleToJson;
using report::MarkdownCell;
using report::Num;
using report::VectorToJson;

std::string Txt(const GiNaC::ex& e) { return model::PlantModel::ToText(e); }
std::string Vec(const Eigen::VectorXd& v) {
  std::vector<std::string> s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s.push_back(Num(v(i)));
  return "(" + fmt::format("{}", fmt::join(s, ", ")) + ")";
}

using SampleValue = std::function<double(const hm::HomotopySample&)>;

// At most ~1500 points a series: every sample of the first 2 %, then thinned.
report::PlotSeries Series(const hm::HomotopyRunResult& r, const std::string& title, const SampleValue& value,
                          bool dashed = false) {
  report::PlotSeries s;
  s.title = title;
  s.dashed = dashed;
  const auto& samples = r.samples;
  const size_t head = samples.size() / 50, stride = std::max<size_t>(1, samples.size() / 1500);
  for (size_t k = 0; k < samples.size(); ++k) {
    if (k > head && k % stride != 0 && k + 1 != samples.size()) continue;
    const double v = value(samples[k]);
    if (!std::isfinite(v)) continue;
    s.x.push_back(samples[k].t);
    s.y.push_back(v);
  }
  return s;
}

// `time_unit`: the spec's (model::PlantSpec::time_unit), in every time label of this file.
report::PlotSpec Plot(const std::string& title, const std::string& ylabel, const std::string& time_unit) {
  report::PlotSpec p;
  p.title = title;
  p.xlabel = "t [" + time_unit + "]";
  p.ylabel = ylabel;
  return p;
}

std::string RunMd(const std::string& what, const hm::HomotopyRunResult& r, const std::vector<std::string>& names_x,
                  const std::vector<std::string>& names_y, const std::string& tu) {
  std::string s = fmt::format("**{}**: status `{}`, stopped at t = {} {}", what, hm::HomotopyRunStatusToString(r.status),
                              Num(r.t_end), tu);
  if (r.arrived) s += fmt::format(", λ = 1 first at t = {} {} ({} landing(s), {} restart(s) at λ = 0)", Num(r.t_arrival),
                                  tu, r.arrivals, r.restarts_at_zero);
  s += fmt::format("; final x = {} ({}), y = {} ({}); max λ = {}, max |u| = {}{}.\n\n", Vec(r.x_end),
                   fmt::join(names_x, ", "), Vec(r.y_end), fmt::join(names_y, ", "), Num(r.lambda_max),
                   Num(r.max_abs_u), r.max_u_ratio > 0 ? fmt::format(" (max |u|/u_max = {})", Num(r.max_u_ratio)) : "");
  if (!r.message.empty()) s += "> " + r.message + "\n\n";
  if (!r.events.empty()) {
    s += "| t [" + tu + "] | from | to | reason | control jump |\n|---|---|---|---|---|\n";
    for (const auto& e : r.events) {
      s += fmt::format("| {} | {} | {} | {} | {} |\n", Num(e.t), hm::ControlModeToString(e.from),
                       hm::ControlModeToString(e.to), MarkdownCell(e.reason), Num(e.control_jump));
    }
    s += "\n";
  }
  return s;
}

// y(t), u(t), λ(t), σ_min(A) of one run, into `files` under prefix; returns the markdown.
std::string RunPlots(const std::string& prefix, const std::string& what, const hm::HomotopyRunResult& r,
                     const std::vector<std::string>& names_y, const std::vector<std::string>& names_u,
                     const std::string& tu, std::map<std::string, std::string>* files, bool with_measured = false) {
  std::string md;
  {
    report::PlotSpec p = Plot(what + ": outputs y(t)", "y", tu);
    for (size_t j = 0; j < names_y.size(); ++j) {
      const int jj = static_cast<int>(j);
      p.series.push_back(Series(r, names_y[j], [jj](const hm::HomotopySample& s) { return s.y(jj); }));
      if (with_measured) {
        p.series.push_back(Series(
            r, names_y[j] + " + Δy (measured)",
            [jj](const hm::HomotopySample& s) { return s.y(jj) + (s.dy.size() > jj ? s.dy(jj) : 0.0); }, true));
      }
    }
    (*files)[prefix + "_y.svg"] = report::RenderSvg(p);
  }
  {
    report::PlotSpec p = Plot(what + ": inputs u(t)", "u", tu);
    for (size_t i = 0; i < names_u.size(); ++i) {
      const int ii = static_cast<int>(i);
      p.series.push_back(Series(r, names_u[i], [ii](const hm::HomotopySample& s) { return s.control.u()(ii); }));
    }
    (*files)[prefix + "_u.svg"] = report::RenderSvg(p);
  }
  {
    report::PlotSpec p = Plot(what + ": homotopy parameter lambda(t)", "lambda", tu);
    p.series.push_back(Series(r, "lambda", [](const hm::HomotopySample& s) { return s.lambda(); }));
    (*files)[prefix + "_lambda.svg"] = report::RenderSvg(p);
  }
  {
    report::PlotSpec p = Plot(what + ": sigma_min of the homotopy matrix A (eq. 11)", "sigma_min", tu);
    p.log_y = true;
    p.series.push_back(Series(r, "sigma_min(A)", [](const hm::HomotopySample& s) {
      return s.control.kernel.sigma_min > 0 ? s.control.kernel.sigma_min : NAN;
    }));
    (*files)[prefix + "_sigma.svg"] = report::RenderSvg(p);
  }
  md += fmt::format("![y]({0}_y.svg)\n\n![u]({0}_u.svg)\n\n![lambda]({0}_lambda.svg)\n\n![sigma_min]({0}_sigma.svg)\n\n",
                    prefix);
  return md;
}


// A series of a sampled run, thinned to about 1500 points.
report::PlotSeries SampledSeries(const hm::SampledRunResult& r, const std::string& title,
                                 const std::function<double(const hm::SampledSample&)>& value) {
  report::PlotSeries s;
  s.title = title;
  const std::size_t stride = std::max<std::size_t>(1, r.samples.size() / 1500);
  for (std::size_t k = 0; k < r.samples.size(); k += stride) {
    s.x.push_back(r.samples[k].t);
    s.y.push_back(value(r.samples[k]));
  }
  return s;
}

std::string SampledRow(const std::string& what, const hm::SampledRunResult& r, const std::string& tu) {
  return fmt::format("| {} | `{}` | {} | {} | {} | {} | {} | 0x{:x} |\n", what, hm::SampledRunStatusToString(r.status),
                     r.arrived ? Num(r.t_arrival) + " " + tu : std::string("never"), Num(r.lambda_end), Vec(r.y_end),
                     Num(r.max_abs_command), Num(r.max_abs_u), r.faults);
}


// What a report section needs of the problem: the model the controller is designed on and the
// whole plant (with unshifted outputs, for printing).
struct Context {
  const HomotopyReport& report;
  const model::PlantSpec& spec;
  const hm::HomotopyProblem& problem;
  const hm::AffineModel& plant;  // outputs not shifted, for printing
  ReportFiles* files;
  json* summary;
  std::string md;
};

void PlantSection(Context* c) {
  const hm::AffineModel& plant = c->plant;
  const hm::HomotopySpec& hs = c->problem.settings;
  const int n = plant.n(), m = plant.m();
  std::string& md = c->md;
  md += "## Plant (affine: ẋ = f(x) + g(x) u, y = h(x))\n\n";
  md += fmt::format("{} states ({}), {} inputs ({}), {} outputs ({}); parameters replaced by their values.\n\n", n,
                    fmt::join(plant.state_names, ", "), m, fmt::join(plant.input_names, ", "), m,
                    fmt::join(plant.output_names, ", "));
  md += "| state | f(x) |";
  for (const auto& u : plant.input_names) md += fmt::format(" g_{}(x) |", u);
  md += "\n|---|---|";
  for (int i = 0; i < m; ++i) md += "---|";
  md += "\n";
  for (int k = 0; k < n; ++k) {
    md += fmt::format("| {} | `{}` |", plant.state_names[k], Txt(plant.f[k]));
    for (int i = 0; i < m; ++i) md += fmt::format(" `{}` |", Txt(plant.g(k, i)));
    md += "\n";
  }
  md += "\n| output | h(x) | set point |\n|---|---|---|\n";
  for (int j = 0; j < m; ++j) {
    md += fmt::format("| {} | `{}` | {} |\n", plant.output_names[j], Txt(plant.h[j]), Num(hs.y_ref(j)));
  }
  if (c->problem.cascade()) {
    md += fmt::format(
        "\n## Cascade (the spec's `homotopy.inner_loop`)\n\n"
        "The homotopy controller works on the outer model: states ({}) with the inner-loop states ({}) as its "
        "inputs; it commands references for them. An inner PI loop per state, "
        "ν = kp (r − x_I) + ki ∫(r − x_I) with kp = {}, ki = {}, drives them through the exact decoupling "
        "u = g_I(x)⁻¹(ν − f_I(x)) (f_I, g_I: their rows of the plant above), so that ẋ_I = ν "
        "(`lib/stabilis/homotopy/sampled_simulation.hpp`). The continuous runs below treat the inner loop as "
        "ideal (x_I = command); the sampled runs of the embedded controller close both loops around the whole "
        "plant.\n\n",
        fmt::join(c->problem.model.state_names, ", "), fmt::join(c->problem.model.input_names, ", "),
        Vec(hs.inner_kp), Vec(hs.inner_ki));
  }
}

void FeedbackLinearizationSection(Context* c) {
  const hm::FeedbackLinearization& fl = c->problem.fl;
  const auto& names_y = c->plant.output_names;
  const auto& ctl_u = c->problem.model.input_names;
  const int m = c->plant.m();
  std::string& md = c->md;
  md += "\n## Feedback linearization (eqs. (2)-(4))\n\n";
  md += fmt::format("Analysis status: `{}`. Relative degrees r = ({}), Σ r_j = {}, r_max = {}.\n\n",
                    hm::FeedbackLinearizationStatusToString(fl.status), fmt::join(fl.relative_degrees(), ", "),
                    fl.total_degree, fl.max_degree);
  md += "Decoupling matrix A(x), A_ji = L_{g_i} L_f^{r_j−1} h_j:\n\n";
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < m; ++i) md += fmt::format("- A[{}, {}] = `{}`\n", names_y[j], ctl_u[i], Txt(fl.A(j, i)));
  }
  md += "\nDrift term B(x) = L_f^{r_j} h_j:\n\n";
  for (int j = 0; j < m; ++j) md += fmt::format("- B[{}] = `{}`\n", names_y[j], Txt(fl.B[j]));
  md += fmt::format("\ndet A(x) = `{}`\n\n", Txt(fl.det_A));
  md += fmt::format("Singular set (plain feedback linearization (5) divides by zero there): `{} = 0`.\n\n",
                    Txt(fl.singular_condition));
  for (int j = 0; j < m; ++j) {
    const auto& od = fl.outputs[j];
    std::vector<std::string> eqs;
    for (const auto& e : od.drop_equations) eqs.push_back(fmt::format("`{} = 0`", Txt(e)));
    md += fmt::format("- {}: relative degree {} except where {}\n", names_y[j], od.r,
                      eqs.empty() ? std::string("(nowhere)") : fmt::format("{}", fmt::join(eqs, " and ")));
  }
  md += fl.has_zero_dynamics
            ? fmt::format("\nZero dynamics: Σ r_j = {} < n = {}: {} internal state(s) are not controlled by the output "
                          "loop.\n\n",
                          fl.total_degree, c->problem.model.n(), fl.zero_dynamics_dimension)
            : fmt::format("\nZero dynamics: none (Σ r_j = n = {}).\n\n", c->problem.model.n());
  (*c->summary)["relative_degrees"] = fl.relative_degrees();
  (*c->summary)["zero_dynamics_dimension"] = fl.zero_dynamics_dimension;
  // The symbolic det A and singular set stay in report.md only: GiNaC's term order depends on
  // the order symbols were created in, so the text is not reproducible across runs.
}

void ControllerSection(Context* c) {
  const hm::HomotopySpec& hs = c->problem.settings;
  std::string& md = c->md;
  md += "## Controller (the spec's `homotopy` section)\n\n";
  md += fmt::format("α = {}, outer gains c = ({}) (v = −Σ c_k H^(k){}), x0 = {}, u_max = {}, σ_ref = {}.\n\n",
                    Num(hs.alpha), fmt::join(hs.outer_gain, ", "),
                    hs.outer_integral_gain > 0 ? fmt::format(" − k_I ∫H^(0), k_I = {}: a PI outer loop",
                                                              Num(hs.outer_integral_gain))
                                               : std::string(),
                    Vec(hs.x0), Vec(hs.u_max), Num(c->problem.sigma_ref));
  const hm::SwitchingOptions rule;  // the defaults (runtime::SwitchingDefaults) every run here uses
  md += fmt::format(
      "Switching rule (Stabilis's own: the method leaves what happens at λ = 1 open; "
      "`lib/stabilis/homotopy/homotopy_simulation.hpp`):\n\n"
      "1. Start with the homotopy law, z(0) = 0, Λ(0) = 0.\n"
      "2. Landing: once λ is within δ = {0} of 1 and moving toward it, with A_u and A(x) well conditioned "
      "(c ≥ {1}) and the plain law's |u_i| ≤ {2} u_max,i, λ is brought to 1 along a smooth profile (at most 1/α {5}); "
      "u and w stay continuous. The landing is abandoned if conditioning drops below {3} or |u_plain,i| > u_max,i.\n"
      "3. Arrival: λ ≡ 1 and the controller is plain feedback linearization u = A(x)⁻¹(v − B(x)) while c(A(x)) ≥ {3} and "
      "|u_i| ≤ u_max,i.\n"
      "4. Leaving plain FL (conditioning or |u| bound violated): the homotopy restarts from the current x with "
      "z = 0, Λ = 0 (a new continuation curve, started as in 1).\n"
      "5. λ falling back to 0 stops the run (`returned_to_zero`); 6. the plant at rest away from the set point "
      "while λ < 1 stops it (`never_arrives`).\n\n"
      "Plain feedback linearization alone (λ ≡ 1 from t = 0) stops where c(A(x)) < {4} (`singular_decoupling`).\n\n",
      Num(rule.landing_band), Num(rule.enter_conditioning), Num(rule.u_margin), Num(rule.leave_conditioning),
      Num(rule.singular_conditioning), c->spec.time_unit);
  (*c->summary)["alpha_spec"] = DoubleToJson(hs.alpha);
}

// "scenario `homotopy` (continuous, homotopy controller): `diverged`, stopped at t = 1.37 s — …", for
// a run that failed (homotopy::ScenarioResult::failed).
std::string FailedRunLine(const hm::ScenarioResult& r, const std::string& tu) {
  const hm::Scenario& s = *r.scenario;
  std::string what, status, message;
  double t_end = 0;
  if (r.continuous) {
    what = s.controller == hm::ScenarioController::kPlain ? "continuous, plain FL alone" : "continuous, homotopy controller";
    status = hm::HomotopyRunStatusToString(r.continuous->status);
    t_end = r.continuous->t_end;
    message = r.continuous->message;
  } else {
    what = "sampled runtime controller";
    status = hm::SampledRunStatusToString(r.sampled->status);
    t_end = r.sampled->samples.empty() ? 0 : r.sampled->samples.back().t;
    message = r.sampled->message;
  }
  std::string line = fmt::format("scenario `{}` ({}): `{}`, stopped at t = {} {}", s.name, what, status, Num(t_end), tu);
  if (!r.ok()) line += ", and it must arrive (λ = 1) but " + std::string(r.arrived() ? "did not complete" : "never did");
  if (!message.empty()) line += " — " + MarkdownCell(message);
  return line;
}

// The outer loop's certificate (homotopy/outer_loop_certificate.hpp). Runs that failed come first,
// and the verdict's line says what the certificate does not cover, so that VERIFIED next to a
// diverging run cannot be read as "this run is fine".
void CertificateSection(Context* c) {
  const hm::OuterLoopCertificate& outer = c->report.outer;
  const certify::Certificate& k = outer.certificate;
  std::string& md = c->md;
  md += "### Certificate of the outer loop\n\n";
  std::vector<std::string> failed;
  for (const hm::ScenarioResult& r : c->report.scenarios) {
    if (r.failed()) failed.push_back(FailedRunLine(r, c->spec.time_unit));
  }
  if (!failed.empty()) {
    md += fmt::format("**{} of {} run(s) of this report FAILED** (details under Scenarios); read the certificate "
                      "below against them:\n\n",
                      failed.size(), c->report.scenarios.size());
    for (const std::string& line : failed) md += "- " + line + "\n";
    md += "\n";
  }
  md += "Along the law H_j^(r_j) = v_j (what the homotopy law enforces, and plain FL, where H = y − y_ref), so "
        "ζ = (H_j^(k)) obeys ζ̇ = A_C ζ with one companion block of the gains per output, in every mode. "
        "Shifted Lyapunov equation A_CᵀR + RA_C + ψR = −I with ψ = ψ_max/2 "
        "(`lib/stabilis/homotopy/outer_loop_certificate.hpp`), numbers rounded outward and re-proven by the "
        "independent verifier on the controller's doubles:\n\n";
  if (outer.certified()) {
    md += fmt::format("**Outer loop {}{}**: {}. ‖ζ(t)‖² ≤ μ e^(−φt) ‖ζ(0)‖² with μ = {}, φ = {} (ψ = {}, λ(R) ∈ [{}, {}]). "
                      "Not covered either: the path of λ and the sampled controller. Its hold "
                      "breaks the chain between samples: with u held at u_k (computed from x_k), "
                      "H^(r)(t) = v_k + (a(x(t)) − a(x_k)) + (A(x(t)) − A(x_k)) u_k, a disturbance of the chain "
                      "proportional to the excursion of x during the hold, on top of v held at v_k; bounding it "
                      "as the state-feedback sampled certificate bounds its hold (an a-priori box and Lipschitz "
                      "enclosures of a and A over it) is not done. From the start z(0) = 0, H(0) = 0 and the "
                      "bound says H ≡ 0; it has content after a restart or a perturbation of H.\n\n",
                      outer.verification.BriefReport(), failed.empty() ? "" : " (while the runs listed above failed)",
                      hm::OuterLoopCertificateScope(), Num(k.mu), Num(k.phi), Num(k.psi), Num(k.lambda_min_R),
                      Num(k.lambda_max_R));
  } else {
    md += "**Not certified:** " + outer.BriefReport() + "\n\n";
  }
  (*c->summary)["outer_loop_certificate"] = {{"certified", outer.certified()},
                                             {"mu", DoubleToJson(k.mu)},
                                             {"phi", DoubleToJson(k.phi)},
                                             {"psi", DoubleToJson(k.psi)},
                                             {"verification", outer.verification.BriefReport()}};
}

// How the two simulators run, once before the scenarios.
void ScenarioIntro(Context* c) {
  const hm::HomotopyProblem& problem = c->problem;
  bool any_sampled = false;
  for (const auto& s : problem.scenarios) any_sampled = any_sampled || s.simulator == hm::ScenarioSimulator::kSampled;
  const hm::HomotopyRunOptions defaults;
  std::string& md = c->md;
  md += "## Scenarios (the spec's `scenarios`)\n\n";
  md += fmt::format("Continuous runs: CVODE BDF rtol {} atol {}, samples every {} {}, on the model the controller is "
                    "designed on{}.",
                    Num(defaults.rtol), Num(defaults.atol), Num(defaults.output_step), c->spec.time_unit,
                    problem.cascade() ? " (the cascade's inner loop ideal)" : "");
  if (any_sampled) {
    md += fmt::format(
        " Sampled runs: the controller `stabilis export {} --format cpp-header` generates "
        "(`runtime::HomotopyController` over the generated model functions) is run on the tape those functions "
        "are printed from — the same operations, bit for bit (`tests/homotopy_runtime`) — sampled with Ts = {} {} "
        "(the spec's `sample_period`) and a zero-order hold, around the whole plant integrated between samples "
        "by Rodas4 (rtol 1e-9, exact Jacobian). {}z and Λ are advanced exactly over each sample; the switching "
        "rule is rules 1–5 above evaluated at the samples, with the retry delay and `max_switches`; rule 6 raises "
        "a fault bit (`kFaultNeverArrives`) instead of stopping; a measured-output perturbation Δy enters as in "
        "the continuous law.",
        c->spec.file, Num(problem.settings.sample_period), c->spec.time_unit,
        problem.cascade() ? "The inner PI loops and the decoupling (`runtime::CascadeInnerLoop`, exported in the "
                            "same header) run at the same Ts; the command column is the outer controller's (the "
                            "inner references), max |u| is the plant input's. "
                          : "");
  }
  md += "\n\n";
}

// One line saying what a scenario runs.
std::string ScenarioSetup(const hm::HomotopyProblem& problem, const hm::Scenario& s) {
  std::vector<std::string> parts;
  const bool sampled = s.simulator == hm::ScenarioSimulator::kSampled;
  parts.push_back(sampled ? "sampled runtime controller"
                          : (s.controller == hm::ScenarioController::kPlain ? "continuous, plain FL alone"
                                                                            : "continuous, homotopy controller"));
  parts.push_back("x0 = " + Vec(s.x0 ? *s.x0 : problem.settings.x0));
  const std::string& tu = problem.spec.time_unit;
  parts.push_back(Num(s.duration) + " " + tu);
  if (!s.outer_gain.empty()) parts.push_back(fmt::format("outer gains ({})", fmt::join(s.outer_gain, ", ")));
  auto offsets = [](const hm::VectorSignal& v, const std::vector<std::string>& names) {
    std::vector<std::string> on;
    for (std::size_t i = 0; i < v.components.size(); ++i)
      if (v.components[i]) on.push_back(names[i]);
    return fmt::format("{}", fmt::join(on, ", "));
  };
  if (!s.output_offset.empty()) parts.push_back("measured-output offset on " + offsets(s.output_offset, problem.plant.output_names));
  if (!s.measured_state_offset.empty()) {
    parts.push_back("measured-state offset on " + offsets(s.measured_state_offset, problem.plant.state_names));
  }
  if (s.noise) {
    parts.push_back(fmt::format("Gaussian noise σ = {} on {}{}, seed {}", Num(s.noise->stddev),
                                fmt::join(s.noise->state_names, ", "),
                                sampled ? std::string(", redrawn every sample") : ", held " + Num(s.noise->hold) + " " + tu,
                                s.noise->seed));
  }
  return fmt::format("{}.\n\n", fmt::join(parts, ", "));
}

// Plots of a sampled run: outputs, plant inputs, states and λ at the samples.
std::string SampledPlots(const std::string& prefix, const hm::SampledRunResult& r, const hm::HomotopyProblem& problem,
                         std::map<std::string, std::string>* files) {
  const auto& plant = problem.plant;
  auto plot = [&](const std::string& what, const std::string& ylabel, const std::vector<std::string>& names,
                  const std::function<double(const hm::SampledSample&, int)>& value) {
    report::PlotSpec p = Plot(prefix + ": " + what, ylabel, problem.spec.time_unit);
    for (std::size_t i = 0; i < names.size(); ++i) {
      const int ii = static_cast<int>(i);
      p.series.push_back(SampledSeries(r, names[i], [&value, ii](const hm::SampledSample& q) { return value(q, ii); }));
    }
    return report::RenderSvg(p);
  };
  (*files)[prefix + "_y.svg"] = plot("outputs y at the samples", "y", plant.output_names,
                                     [](const hm::SampledSample& q, int j) { return q.y(j); });
  (*files)[prefix + "_u.svg"] = plot("plant inputs u at the samples", "u", plant.input_names,
                                     [](const hm::SampledSample& q, int i) { return q.u(i); });
  (*files)[prefix + "_x.svg"] = plot("states x at the samples", "x", plant.state_names,
                                     [](const hm::SampledSample& q, int i) { return q.x(i); });
  (*files)[prefix + "_lambda.svg"] = plot("lambda at the samples", "lambda", {"lambda"},
                                          [](const hm::SampledSample& q, int) { return q.lambda; });
  return fmt::format("![y]({0}_y.svg)\n\n![u]({0}_u.svg)\n\n![x]({0}_x.svg)\n\n![lambda]({0}_lambda.svg)\n\n", prefix);
}

std::string AccuracyTable(const hm::Scenario& s, const std::vector<hm::AccuracyResult>& rows, const std::string& tu) {
  std::string md = fmt::format("Steady-state accuracy, max relative error over the last {} {} of the run:\n\n"
                               "| quantity | value | error | tolerance | meets | max deviation from its track |\n"
                               "|---|---|---|---|---|---|\n",
                               Num(s.accuracy->window), tu);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& q = s.accuracy->quantities[k];
    const auto& r = rows[k];
    md += fmt::format("| {} | `{}` | {:.4g} % | {:.4g} % | {} | {} |\n", q.label, MarkdownCell(q.value_text), 100 * r.error,
                      100 * r.tolerance, r.meets() ? "yes" : "no",
                      q.track ? fmt::format("{} (t ≤ {} {})", Num(r.track_error), Num(q.track_until), tu) : "—");
  }
  return md + "\n";
}

void ScenarioSection(Context* c, const hm::ScenarioResult& r) {
  const hm::Scenario& s = *r.scenario;
  const hm::HomotopyProblem& problem = c->problem;
  const std::string& tu = c->spec.time_unit;
  std::string& md = c->md;
  md += fmt::format("### Scenario `{}`\n\n", s.name);
  md += ScenarioSetup(problem, s);
  if (r.continuous) {
    md += RunMd(s.name, *r.continuous, problem.model.state_names, c->plant.output_names, tu);
    if (s.plots) {
      md += RunPlots(s.name, s.name, *r.continuous, c->plant.output_names, problem.model.input_names, tu, c->files,
                     !s.output_offset.empty());
    }
  } else {
    md += "| run | status | λ = 1 at | λ at the end | y at the end | max \\|command\\| | max \\|u\\| (plant) | faults |\n"
          "|---|---|---|---|---|---|---|---|\n";
    md += SampledRow(s.name, *r.sampled, tu) + "\n";
    if (!r.sampled->message.empty()) md += "> " + r.sampled->message + "\n\n";
    if (s.plots) md += SampledPlots(s.name, *r.sampled, problem, c->files);
  }
  if (!s.caption.empty()) md += s.caption + "\n\n";
  if (s.measured_error_after_arrival >= 0) {
    if (r.max_abs_measured_error.empty()) {
      md += "λ never reached 1: no measured-output error after arrival.\n\n";
    } else {
      std::vector<std::string> parts;
      for (std::size_t j = 0; j < r.max_abs_measured_error.size(); ++j) {
        parts.push_back(fmt::format("max |{0} + Δ{0}| = {1}", c->plant.output_names[j], Num(r.max_abs_measured_error[j])));
      }
      md += fmt::format("From {} {} after λ = 1 on: {}.\n\n", Num(s.measured_error_after_arrival), tu,
                        fmt::join(parts, ", "));
    }
  }
  if (s.accuracy) md += AccuracyTable(s, r.accuracy, tu);
  if (r.gap_to_continuous) {
    md += fmt::format("max ‖x_sampled − x_continuous‖∞ against scenario `{}`: {} (it shrinks in proportion to Ts where "
                      "the two runs take the same path: the hold of u is the only approximation).\n\n",
                      s.compare_to, Num(*r.gap_to_continuous));
  }
  (*c->summary)["scenarios"][s.name] = report::ScenarioResultToJson(r);
}
// α trade-off (Remark 2).
void AlphaSection(Context* c) {
  const hm::HomotopySpec& hs = c->problem.settings;
  const hm::AlphaTuningOptions& topt = c->report.tuning_options;
  const hm::AlphaTuningResult& tune = c->report.tuning;
  std::string& md = c->md;
  md += "## Choice of α: time to λ = 1 against max |u|\n\n";
  md += fmt::format("Minimise the time at which λ ≡ 1 subject to max_i max_t |u_i|/u_max,i ≤ 1 over α ∈ [α/100, α·100] "
                    "({} log-spaced samples, then {}; {} simulations). Runs in which λ never reaches 1 are "
                    "infeasible and marked \"never\". The tuning runs use the `homotopy` section alone (its "
                    "constant set points, no offsets or noise), from its x0.\n\n",
                    topt.curve_points, tune.optimizer, tune.evaluations);
  {
    report::PlotSpec p;
    p.title = "alpha trade-off: time to lambda = 1 (never: drawn at the top)";
    p.xlabel = "log10 alpha";
    p.ylabel = "time to lambda = 1 [" + c->spec.time_unit + "]";
    p.log_y = true;
    report::PlotSeries arrived, never, ratio;
    arrived.title = "time to lambda = 1";
    never.title = "never arrives";
    never.dashed = true;
    double t_top = 0;
    for (const auto& s : tune.curve) if (s.arrived) t_top = std::max(t_top, s.t_arrival);
    t_top = t_top > 0 ? 2 * t_top : 1;
    for (const auto& s : tune.curve) {
      if (s.arrived) {
        arrived.x.push_back(std::log10(s.alpha));
        arrived.y.push_back(s.t_arrival);
      } else {
        never.x.push_back(std::log10(s.alpha));
        never.y.push_back(t_top);
      }
    }
    p.series.push_back(arrived);
    if (!never.x.empty()) p.series.push_back(never);
    (*c->files)["alpha_tradeoff.svg"] = report::RenderSvg(p);
    report::PlotSpec q;
    q.title = "alpha trade-off: max |u| / u_max";
    q.xlabel = "log10 alpha";
    q.ylabel = "max |u| / u_max";
    q.log_y = true;
    ratio.title = "max |u| / u_max";
    for (const auto& s : tune.curve) {
      if (s.max_u_ratio > 0) {
        ratio.x.push_back(std::log10(s.alpha));
        ratio.y.push_back(s.max_u_ratio);
      }
    }
    q.series.push_back(ratio);
    if (!ratio.x.empty()) (*c->files)["alpha_u.svg"] = report::RenderSvg(q);
    md += "![alpha trade-off](alpha_tradeoff.svg)\n\n";
    if (!ratio.x.empty()) md += "![max |u| / u_max](alpha_u.svg)\n\n";
  }
  md += "| α | time to λ = 1 | max \\|u\\| | max \\|u\\|/u_max | status | feasible | sample |\n|---|---|---|---|---|---|---|\n";
  json curve = json::array();
  for (const auto& s : tune.curve) {
    md += fmt::format("| {} | {} | {} | {:.4g} | {} | {} | {} |\n", Num(s.alpha),
                      s.arrived ? Num(s.t_arrival) + " " + c->spec.time_unit : std::string("never"), Num(s.max_abs_u), s.max_u_ratio,
                      hm::HomotopyRunStatusToString(s.status), s.feasible ? "yes" : "no",
                      s.refinement ? "refinement" : "curve");
    curve.push_back(report::AlphaSampleToJson(s));
  }
  md += "\n" + tune.message + "\n\n";
  if (tune.ok) {
    md += fmt::format("**Chosen α = {}**: λ = 1 at t = {} {}, max |u|/u_max = {} (the spec's α = {}).\n\n",
                      Num(tune.alpha_best), Num(tune.best.t_arrival), c->spec.time_unit, Num(tune.best.max_u_ratio),
                      Num(hs.alpha));
  } else {
    md += "**No α satisfies the bound.**\n\n";
  }
  (*c->summary)["alpha_tuning"] = {{"ok", tune.ok},
                                   {"alpha_best", tune.ok ? DoubleToJson(tune.alpha_best) : json(nullptr)},
                                   {"time_to_lambda_1", tune.ok ? DoubleToJson(tune.best.t_arrival) : json(nullptr)},
                                   {"max_u_ratio", tune.ok ? DoubleToJson(tune.best.max_u_ratio) : json(nullptr)},
                                   {"curve", curve}};
}

}  // namespace

bool HomotopyReport::ok() const {
  bool ok = tuning.ok;
  for (const hm::ScenarioResult& r : scenarios) ok = ok && r.ok();
  return ok;
}

HomotopyReport BuildHomotopyReport(const model::PlantSpec& spec, const Progress& progress) {
  HomotopyReport r;
  r.problem = std::make_unique<const hm::HomotopyProblem>(hm::LoadHomotopyProblem(spec));  // the whole spec first
  const hm::HomotopyProblem& problem = *r.problem;
  BeginStage(progress, "target and outer-loop certificate");
  r.target = DiagnoseHomotopyTarget(problem);
  r.outer = hm::CertifyOuterLoop(problem);
  BeginStage(progress, "scenarios");
  r.scenarios = hm::RunScenarios(problem);
  r.tuning_options.sample_period = problem.settings.sample_period;  // α·Ts < 1 for the exported controller
  BeginStage(progress, "choice of alpha");
  hm::AlphaTuningOptions run_options = r.tuning_options;  // the report keeps no callback
  if (progress) {
    run_options.progress = [&progress](int done, int budget) { progress("alpha tuning", done, budget); };
  }
  hm::HomotopySimulator simulator(problem.model, problem.fl, problem.settings.y_ref);
  r.tuning = hm::TuneAlpha(simulator, hm::RunOptionsFromSpec(problem), run_options);
  return r;
}

ReportFiles RenderHomotopyReport(const HomotopyReport& report, const std::string& command) {
  const hm::HomotopyProblem& problem = *report.problem;
  const model::PlantSpec& spec = problem.spec;
  ReportFiles files;
  json summary = {{"schema", "stabilis.report-summary"}, {"schema_version", 2}, {"spec", spec.name},
                  {"kind", "homotopy"}};
  Context c{report, spec, problem, problem.plant, &files, &summary, {}};
  c.md += fmt::format("# {} — Stabilis report (homotopy continuation)\n\n", spec.title.empty() ? spec.name : spec.title);
  c.md += fmt::format("> GENERATED by stabilis {} — do not edit. Command: `{}`. Spec `{}`, sha256 `{}`.\n\n",
                      STABILIS_VERSION, command, spec.file, spec.hash);
  if (!spec.source.empty()) c.md += "Source: " + spec.source + "\n\n";
  if (report.target) {
    c.md += TargetDiagnosisToMarkdown(*report.target, problem);
    const hm::TargetDiagnosis& t = *report.target;
    if (TargetWarning(t)) {
      // A run that ends at λ = 1 on y = y_ref anyway did so at another point with the same outputs.
      for (const hm::ScenarioResult& r : report.scenarios) {
        if (!r.continuous || !r.continuous->arrived || r.failed()) continue;
        const Eigen::VectorXd miss = r.continuous->y_end - t.y_ref;
        if (!(miss.cwiseAbs().array() <= 1e-6 * t.y_ref.cwiseAbs().array().max(1.0)).all()) continue;
        c.md += fmt::format("Run `{}` below reached λ = 1 and y = y_ref nonetheless, at another point: it ends at {} = {}, "
                            "y = {}.\n\n",
                            r.scenario->name, fmt::format("({})", fmt::join(problem.model.state_names, ", ")),
                            Vec(r.continuous->x_end), Vec(r.continuous->y_end));
      }
    }
    summary["target"] = {{"status", hm::TargetStatusToString(t.status)},
                         {"reachable", !TargetUnreachable(t)},
                         {"on_target", t.on_target},
                         {"rank", t.rank},
                         {"singular_values", VectorToJson(t.singular_values)},
                         {"tolerance", DoubleToJson(t.tolerance)}};
  }
  PlantSection(&c);
  FeedbackLinearizationSection(&c);
  ControllerSection(&c);
  CertificateSection(&c);
  ScenarioIntro(&c);
  summary["scenarios"] = json::object();
  for (const hm::ScenarioResult& r : report.scenarios) ScenarioSection(&c, r);
  AlphaSection(&c);
  if (!spec.notes.empty()) c.md += "## Notes from the spec\n\n" + spec.notes + "\n";
  files["design.json"] = report::HomotopyDesignToJson(problem, report.outer, &report.tuning, command).dump(1) + "\n";
  files["alpha_tuning.json"] = report::AlphaTuningToJson(problem, report.tuning, command).dump(1) + "\n";
  files["report.md"] = c.md;
  files["summary.json"] = summary.dump(1) + "\n";
  return files;
}

}  // namespace stabilis::pipeline
