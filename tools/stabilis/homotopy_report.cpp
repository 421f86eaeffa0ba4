// `stabilis report` for the homotopy problems (seed 2, Borisevich & Schullerus): see
// homotopy_report.hpp. Everything is rendered in memory and the files are written at the end.
#include "homotopy_report.hpp"

#include <fmt/core.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <regex>

#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/homotopy/affine_model.hpp"
#include "stabilis/homotopy/alpha_tuning.hpp"
#include "stabilis/homotopy/feedback_linearization.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/homotopy/outer_loop_certificate.hpp"
#include "stabilis/report/homotopy_design_json.hpp"
#include "stabilis/homotopy/sampled_simulation.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/report/json_values.hpp"
#include "stabilis/report/svg_plot.hpp"

namespace stabilis::cli {
namespace {

namespace fs = std::filesystem;
namespace hm = stabilis::homotopy;
using nlohmann::json;
using report::DoubleToJson;
using report::VectorToJson;

std::string Txt(const GiNaC::ex& e) { return model::PlantModel::ToText(e); }
// For a markdown table cell.
std::string Cell(const std::string& text) {
  std::string s;
  for (char c : text) {
    if (c == '|') s += '\\';
    s += c;
  }
  return s;
}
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

report::PlotSpec Plot(const std::string& title, const std::string& ylabel) {
  report::PlotSpec p;
  p.title = title;
  p.xlabel = "t [s]";
  p.ylabel = ylabel;
  return p;
}

json RunToJson(const hm::HomotopyRunResult& r) {
  json events = json::array();
  for (const auto& e : r.events) {
    events.push_back({{"t", DoubleToJson(e.t)},
                      {"from", hm::ControlModeToString(e.from)},
                      {"to", hm::ControlModeToString(e.to)}});
  }
  return {{"status", hm::HomotopyRunStatusToString(r.status)},
          {"arrived", r.arrived},
          {"t_arrival", r.arrived ? DoubleToJson(r.t_arrival) : json(nullptr)},
          {"t_end", DoubleToJson(r.t_end)},
          {"x_end", VectorToJson(r.x_end)},
          {"y_end", VectorToJson(r.y_end)},
          {"lambda_end", r.Lambda_end.size() > 0 ? DoubleToJson(r.Lambda_end(0)) : json(nullptr)},
          {"lambda_max", DoubleToJson(r.lambda_max)},
          {"max_abs_u", DoubleToJson(r.max_abs_u)},
          {"max_u_ratio", DoubleToJson(r.max_u_ratio)},
          {"arrivals", r.arrivals},
          {"restarts_at_zero", r.restarts_at_zero},
          {"events", events}};
}

std::string RunMd(const std::string& what, const hm::HomotopyRunResult& r, const std::vector<std::string>& names_x,
                  const std::vector<std::string>& names_y) {
  std::string s = fmt::format("**{}**: status `{}`, stopped at t = {} s", what, hm::HomotopyRunStatusToString(r.status),
                              Num(r.t_end));
  if (r.arrived) s += fmt::format(", λ = 1 first at t = {} s ({} landing(s), {} restart(s) at λ = 0)", Num(r.t_arrival),
                                  r.arrivals, r.restarts_at_zero);
  s += fmt::format("; final x = {} ({}), y = {} ({}); max λ = {}, max |u| = {}{}.\n\n", Vec(r.x_end),
                   fmt::join(names_x, ", "), Vec(r.y_end), fmt::join(names_y, ", "), Num(r.lambda_max),
                   Num(r.max_abs_u), r.max_u_ratio > 0 ? fmt::format(" (max |u|/u_max = {})", Num(r.max_u_ratio)) : "");
  if (!r.message.empty()) s += "> " + r.message + "\n\n";
  if (!r.events.empty()) {
    s += "| t [s] | from | to | reason | control jump |\n|---|---|---|---|---|\n";
    for (const auto& e : r.events) {
      s += fmt::format("| {} | {} | {} | {} | {} |\n", Num(e.t), hm::ControlModeToString(e.from),
                       hm::ControlModeToString(e.to), Cell(e.reason), Num(e.control_jump));
    }
    s += "\n";
  }
  return s;
}

// y(t), u(t), λ(t), σ_min(A) of one run, into `files` under prefix; returns the markdown.
std::string RunPlots(const std::string& prefix, const std::string& what, const hm::HomotopyRunResult& r,
                     const std::vector<std::string>& names_y, const std::vector<std::string>& names_u,
                     std::map<std::string, std::string>* files, bool with_measured = false) {
  std::string md;
  {
    report::PlotSpec p = Plot(what + ": outputs y(t)", "y");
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
    report::PlotSpec p = Plot(what + ": inputs u(t)", "u");
    for (size_t i = 0; i < names_u.size(); ++i) {
      const int ii = static_cast<int>(i);
      p.series.push_back(Series(r, names_u[i], [ii](const hm::HomotopySample& s) { return s.control.u()(ii); }));
    }
    (*files)[prefix + "_u.svg"] = report::RenderSvg(p);
  }
  {
    report::PlotSpec p = Plot(what + ": homotopy parameter lambda(t)", "lambda");
    p.series.push_back(Series(r, "lambda", [](const hm::HomotopySample& s) { return s.lambda(); }));
    (*files)[prefix + "_lambda.svg"] = report::RenderSvg(p);
  }
  {
    report::PlotSpec p = Plot(what + ": sigma_min of the homotopy matrix A (eq. 11)", "sigma_min");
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

json SampledToJson(const hm::SampledRunResult& r) {
  return {{"status", hm::SampledRunStatusToString(r.status)},
          {"sample_period", DoubleToJson(r.sample_period)},
          {"arrived", r.arrived},
          {"t_arrival", r.arrived ? DoubleToJson(r.t_arrival) : json(nullptr)},
          {"lambda_end", DoubleToJson(r.lambda_end)},
          {"x_end", VectorToJson(r.x_end)},
          {"y_end", VectorToJson(r.y_end)},
          {"max_abs_u", DoubleToJson(r.max_abs_u)},
          {"max_abs_command", DoubleToJson(r.max_abs_command)},
          {"faults", r.faults},
          {"arrivals", r.arrivals},
          {"restarts", r.restarts}};
}

std::string SampledRow(const std::string& what, const hm::SampledRunResult& r) {
  return fmt::format("| {} | `{}` | {} | {} | {} | {} | {} | 0x{:x} |\n", what, hm::SampledRunStatusToString(r.status),
                     r.arrived ? Num(r.t_arrival) + " s" : std::string("never"), Num(r.lambda_end), Vec(r.y_end),
                     Num(r.max_abs_command), Num(r.max_abs_u), r.faults);
}


// Steady-state accuracy of the motor: max relative errors of speed (y2) and flux (√y1) over
// the last second.
struct MotorErrors {
  double speed = 0, flux = 0, ramp_lag = 0;
};

// Over any run's samples: `point(sample)` gives (t, speed, flux); ramp_time ≤ 0: no ramp lag.
struct MotorPoint {
  double t, speed, flux;
};
template <class Samples, class Point>
MotorErrors MotorAccuracyOf(const Samples& samples, const Point& point, const Eigen::VectorXd& y_ref,
                            double t_final, double ramp_time) {
  MotorErrors e;
  const double speed_ref = y_ref(1), flux_ref = std::sqrt(y_ref(0));
  for (const auto& sample : samples) {
    const MotorPoint q = point(sample);
    if (ramp_time > 0 && q.t <= ramp_time)
      e.ramp_lag = std::max(e.ramp_lag, std::fabs(q.speed - speed_ref * q.t / ramp_time));
    if (q.t >= t_final - 1) {
      e.speed = std::max(e.speed, std::fabs(q.speed - speed_ref) / speed_ref);
      e.flux = std::max(e.flux, std::fabs(q.flux - flux_ref) / flux_ref);
    }
  }
  return e;
}

MotorErrors MotorAccuracy(const hm::HomotopyRunResult& r, const Eigen::VectorXd& y_ref, double t_final,
                          double ramp_time) {
  return MotorAccuracyOf(
      r.samples,
      [](const hm::HomotopySample& s) { return MotorPoint{s.t, s.y(1), std::sqrt(std::max(0.0, s.y(0)))}; },
      y_ref, t_final, ramp_time);
}

// A sampled run without a steady state to judge (failed or never at λ = 1) gets NaN errors.
MotorErrors MotorAccuracy(const hm::SampledRunResult& r, const Eigen::VectorXd& y_ref, double t_final,
                          double ramp_time) {
  if (r.status != hm::SampledRunStatus::kCompleted || !r.arrived) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return MotorErrors{nan, nan, nan};
  }
  return MotorAccuracyOf(
      r.samples,
      [](const hm::SampledSample& s) { return MotorPoint{s.t, s.y(1), std::sqrt(std::max(0.0, s.y(0)))}; },
      y_ref, t_final, ramp_time);
}

}  // namespace

bool SpecHasHomotopySection(const std::string& raw_text) {
  // A top-level key in block style (the stabilis spec format, problems/README.md); yaml-cpp is
  // private to stabilis_core, and ReadHomotopySpec checks the section itself.
  static const std::regex homotopy_key(R"((^|\n)homotopy[ \t]*:)");
  static const std::regex controller_key(R"((^|\n)controller[ \t]*:)");
  return std::regex_search(raw_text, homotopy_key) && !std::regex_search(raw_text, controller_key);
}

int RunHomotopyReport(const std::string& spec_path, const std::string& out_dir) {
  const model::PlantSpec spec = model::ReadPlantSpec(spec_path);
  const hm::HomotopyProblem problem = hm::LoadHomotopyProblem(spec);
  const hm::AffineModel plant = hm::MakeAffineModel(spec);  // outputs not shifted, for printing
  const hm::FeedbackLinearization& fl = problem.fl;
  const auto& names_x = plant.state_names;
  const auto& names_u = plant.input_names;
  const auto& names_y = plant.output_names;
  const int n = plant.n(), m = plant.m();
  const hm::HomotopySpec& hs = problem.settings;
  const bool is_fold = spec.name == "fold_scalar", is_mimo = spec.name == "mimo_example",
             is_motor = spec.name == "induction_motor";
  // The motor with the paper's cascade: the speed ramp of Sec. 5.3 as well (outputs (φ_r², ω/p)).
  const bool motor_like = is_motor || spec.name == "induction_motor_cascade";

  std::map<std::string, std::string> files;
  json summary = {{"schema", "stabilis.report-summary"}, {"schema_version", 1}, {"spec", spec.name},
                  {"kind", "homotopy"}};
  std::string md;
  md += fmt::format("# {} — Stabilis report (homotopy continuation)\n\n", spec.title.empty() ? spec.name : spec.title);
  md += fmt::format("> GENERATED by stabilis {} — do not edit. Command: `{}`. Spec `{}`, sha256 `{}`.\n\n",
                    STABILIS_VERSION, g_command_line, spec.file, spec.hash);
  if (!spec.source.empty()) md += "Source: " + spec.source + "\n\n";

  // Plant.
  md += "## Plant (affine: ẋ = f(x) + g(x) u, y = h(x))\n\n";
  md += fmt::format("{} states ({}), {} inputs ({}), {} outputs ({}); parameters replaced by their values.\n\n", n,
                    fmt::join(names_x, ", "), m, fmt::join(names_u, ", "), m, fmt::join(names_y, ", "));
  md += "| state | f(x) |";
  for (const auto& u : names_u) md += fmt::format(" g_{}(x) |", u);
  md += "\n|---|---|";
  for (int i = 0; i < m; ++i) md += "---|";
  md += "\n";
  for (int k = 0; k < n; ++k) {
    md += fmt::format("| {} | `{}` |", names_x[k], Txt(plant.f[k]));
    for (int i = 0; i < m; ++i) md += fmt::format(" `{}` |", Txt(plant.g(k, i)));
    md += "\n";
  }
  md += "\n| output | h(x) | set point |\n|---|---|---|\n";
  for (int j = 0; j < m; ++j) md += fmt::format("| {} | `{}` | {} |\n", names_y[j], Txt(plant.h[j]), Num(hs.y_ref(j)));

  // From here on: the model the homotopy controller is designed on, the whole plant or, with an
  // inner loop, the outer model whose inputs are the inner-loop states.
  const auto& ctl_x = problem.model.state_names;
  const auto& ctl_u = problem.model.input_names;
  const int n_ctl = problem.model.n();
  if (problem.cascade()) {
    md += fmt::format(
        "\n## Cascade (the spec's `homotopy.inner_loop`, the paper's Sec. 5.2 structure)\n\n"
        "The homotopy controller works on the outer model: states ({}) with the inner-loop states ({}) as its "
        "inputs (the paper's eq. (34)); it commands references for them. An inner PI loop per state, "
        "ν = kp (r − x_I) + ki ∫(r − x_I) with kp = {}, ki = {}, drives them through the exact decoupling "
        "u = g_I(x)⁻¹(ν − f_I(x)) (f_I, g_I: their rows of the plant above), so that ẋ_I = ν "
        "(`lib/stabilis/homotopy/sampled_simulation.hpp`). The continuous runs below treat the inner loop as "
        "ideal (x_I = command); the sampled run of the embedded controller closes both loops around the whole "
        "plant.\n\n",
        fmt::join(ctl_x, ", "), fmt::join(ctl_u, ", "), Vec(hs.inner_kp), Vec(hs.inner_ki));
  }

  // Feedback linearization.
  md += "\n## Feedback linearization (eqs. (2)-(4))\n\n";
  md += fmt::format("Analysis status: `{}`. Relative degrees r = ({}), Σ r_j = {}, r_max = {}.\n\n",
                    hm::FeedbackLinearizationStatusToString(fl.status), fmt::join(fl.relative_degrees(), ", "),
                    fl.total_degree, fl.max_degree);
  md += "Decoupling matrix A(x) (eq. (3)), A_ji = L_{g_i} L_f^{r_j−1} h_j:\n\n";
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < m; ++i) {
      md += fmt::format("- A[{}, {}] = `{}`\n", names_y[j], ctl_u[i], Txt(fl.A(j, i)));
    }
  }
  md += "\nDrift term B(x) = L_f^{r_j} h_j (eq. (4)):\n\n";
  for (int j = 0; j < m; ++j) md += fmt::format("- B[{}] = `{}`\n", names_y[j], Txt(fl.B[j]));
  md += fmt::format("\ndet A(x) = `{}`\n\n", Txt(fl.det_A));
  md += fmt::format("Singular set (plain feedback linearization (5) divides by zero there): `{} = 0`.\n\n",
                    Txt(fl.singular_condition));
  for (int j = 0; j < m; ++j) {
    const auto& od = fl.outputs[j];
    std::vector<std::string> eqs;
    for (const auto& e : od.drop_equations) eqs.push_back("`" + Txt(e) + " = 0`");
    md += fmt::format("- {}: relative degree {} except where {}\n", names_y[j], od.r,
                      eqs.empty() ? std::string("(nowhere)") : fmt::format("{}", fmt::join(eqs, " and ")));
  }
  md += fl.has_zero_dynamics
            ? fmt::format("\nZero dynamics: Σ r_j = {} < n = {}: {} internal state(s) are not controlled by the output "
                          "loop.\n\n",
                          fl.total_degree, n_ctl, fl.zero_dynamics_dimension)
            : fmt::format("\nZero dynamics: none (Σ r_j = n = {}).\n\n", n_ctl);
  json degrees = fl.relative_degrees();
  summary["relative_degrees"] = degrees;
  summary["zero_dynamics_dimension"] = fl.zero_dynamics_dimension;
  // The symbolic det A and singular set stay in report.md only: GiNaC's term order depends on
  // the order symbols were created in, so the text is not reproducible across runs.

  // Controller settings and switching rule.
  md += "## Controller (the spec's `homotopy` section)\n\n";
  md += fmt::format("α = {}, outer gains c = ({}) (v = −Σ c_k H^(k){}), x0 = {}, u_max = {}, σ_ref = {}.\n\n",
                    Num(hs.alpha), fmt::join(hs.outer_gain, ", "),
                    hs.outer_integral_gain > 0 ? fmt::format(" − k_I ∫H^(0), k_I = {}: a PI outer loop, eq. (37)",
                                                              Num(hs.outer_integral_gain))
                                               : std::string(),
                    Vec(hs.x0), Vec(hs.u_max), Num(problem.sigma_ref));
  md += "Switching rule (ours — the paper leaves what happens at λ = 1 unstated; "
        "`lib/stabilis/homotopy/homotopy_simulation.hpp`):\n\n"
        "1. Start with the homotopy law (13), z(0) = 0, Λ(0) = 0 (Theorem 1).\n"
        "2. Landing: once λ is within δ = 0.02 of 1 and moving toward it, with A_u and A(x) well conditioned "
        "(c ≥ 1e-2) and the plain law's |u_i| ≤ 0.9 u_max,i, λ is brought to 1 along a smooth profile (at most 1/α s); "
        "u and w stay continuous. The landing is abandoned if conditioning drops below 1e-3 or |u_plain,i| > u_max,i.\n"
        "3. Arrival: λ ≡ 1 and the controller is plain feedback linearization (5) while c(A(x)) ≥ 1e-3 and "
        "|u_i| ≤ u_max,i.\n"
        "4. Leaving plain FL (conditioning or |u| bound violated): the homotopy restarts from the current x with "
        "z = 0, Λ = 0 (a new continuation curve, Theorem 1 applies again).\n"
        "5. λ falling back to 0 stops the run (`returned_to_zero`); 6. the plant at rest away from the set point "
        "while λ < 1 stops it (`never_arrives`).\n\n"
        "Plain feedback linearization alone (λ ≡ 1 from t = 0) stops where c(A(x)) < 1e-6 (`singular_decoupling`).\n\n";
  summary["alpha_spec"] = DoubleToJson(hs.alpha);

  // The outer loop's certificate (homotopy/outer_loop_certificate.hpp).
  const hm::OuterLoopCertificate outer = hm::CertifyOuterLoop(problem);
  {
    const certify::Certificate& k = outer.certificate;
    md += "### Certificate of the outer loop\n\n"
          "Along the law H_j^(r_j) = v_j (Theorem 1, claim 1; eq. (5) in plain FL, where H = y − y_ref), so "
          "ζ = (H_j^(k)) obeys ζ̇ = A_C ζ with one companion block of the gains per output, in every mode. "
          "Shifted Lyapunov equation A_CᵀR + RA_C + ψR = −I with ψ = ψ_max/2 "
          "(`lib/stabilis/homotopy/outer_loop_certificate.hpp`), numbers rounded outward and re-proven by the "
          "independent verifier on the controller's doubles:\n\n";
    if (outer.certified()) {
      md += fmt::format("‖ζ(t)‖² ≤ μ e^(−φt) ‖ζ(0)‖² with μ = {}, φ = {} (ψ = {}, λ(R) ∈ [{}, {}]); {}. "
                        "Not covered: x itself (the zero dynamics, the path of λ) and the sampled controller, "
                        "whose hold breaks H^(r) = v by O(Ts). With Theorem 1's start z(0) = 0, H(0) = 0 and the "
                        "bound says H ≡ 0; it has content after a restart or a perturbation of H.\n\n",
                        Num(k.mu), Num(k.phi), Num(k.psi), Num(k.lambda_min_R), Num(k.lambda_max_R),
                        outer.verification.BriefReport());
    } else {
      md += "**Not certified:** " + outer.BriefReport() + "\n\n";
    }
    summary["outer_loop_certificate"] = {{"certified", outer.certified()},
                                         {"mu", DoubleToJson(k.mu)},
                                         {"phi", DoubleToJson(k.phi)},
                                         {"psi", DoubleToJson(k.psi)},
                                         {"verification", outer.verification.BriefReport()}};
  }

  hm::HomotopySimulator simulator(problem.model, problem.fl, hs.y_ref);
  const hm::HomotopyRunOptions base = hm::RunOptionsFromSpec(problem);
  const double t_final = is_fold ? 8 : is_mimo ? 3 : 4;
  std::function<Eigen::VectorXd(double)> ramp;  // motor: speed ramp 0 → ref in 2 s as a measured-output offset
  const double ramp_time = 2;
  if (motor_like) {
    const double speed_ref = hs.y_ref(1);
    ramp = [speed_ref, ramp_time](double t) {
      Eigen::VectorXd d(2);
      d << 0, speed_ref - speed_ref * std::min(t / ramp_time, 1.0);
      return d;
    };
  }

  // Plain FL alone.
  md += "## Plain feedback linearization alone\n\n";
  hm::HomotopyRunOptions plain_o = base;
  plain_o.start_mode = hm::ControlMode::kPlain;
  plain_o.t_final = is_fold ? 2 : t_final;
  if (motor_like) plain_o.output_perturbation = ramp;
  const hm::HomotopyRunResult plain = simulator.Run(plain_o);
  md += fmt::format("x0 = {}, {} s{}.\n\n", Vec(base.x0), Num(plain_o.t_final),
                    motor_like ? ", speed set point ramped 0 → 100 rad/s in 2 s (measured-output offset)" : "");
  md += RunMd("plain FL", plain, ctl_x, names_y);
  summary["plain_fl"] = RunToJson(plain);
  if (is_fold) {
    md += fmt::format("Plain FL follows ẏ = −y until h'(x) = 3x² − 1 = 0 at x = 1/√3 = {}; predicted failure time "
                      "−ln(1 − 2/(3√3)) = {} s.\n\n",
                      Num(1 / std::sqrt(3.0)), Num(-std::log(1 - 2 / (3 * std::sqrt(3.0)))));
  }
  if (is_motor) {
    md += fmt::format("A(x) ∝ φ_r is small but not singular at φ_r(0) = 1 mWb, so plain FL runs, but its voltages "
                      "reach max |u| = {} V against u_max = 400 V.\n\n",
                      Num(plain.max_abs_u));
  }

  // Homotopy run.
  md += "## Homotopy controller\n\n";
  hm::HomotopyRunOptions hom_o = base;
  hom_o.t_final = t_final;
  if (motor_like) hom_o.output_perturbation = ramp;
  const hm::HomotopyRunResult hom = simulator.Run(hom_o);
  md += fmt::format("x0 = {}, {} s, CVODE BDF rtol {} atol {}, samples every {} s{}.\n\n", Vec(base.x0),
                    Num(hom_o.t_final), Num(hom_o.rtol), Num(hom_o.atol), Num(hom_o.output_step),
                    motor_like ? ", speed set point ramped 0 → 100 rad/s in 2 s (measured-output offset), load 2 N m, "
                                 "no noise"
                               : "");
  md += RunMd("homotopy", hom, ctl_x, names_y);
  md += "(Paper Figs. 3–5: outputs, inputs, λ.)\n\n";
  md += RunPlots("homotopy", "homotopy", hom, names_y, ctl_u, &files);
  summary["homotopy"] = RunToJson(hom);
  bool ok = hom.arrived;

  if (is_mimo) {
    md += "### With the output perturbation Δy = (1, sin 20t) (Sec. 5.1)\n\n";
    hm::HomotopyRunOptions o = base;
    o.t_final = t_final;
    o.output_perturbation = [](double t) {
      Eigen::VectorXd dy(2);
      dy << 1, std::sin(20 * t);
      return dy;
    };
    const hm::HomotopyRunResult r = simulator.Run(o);
    md += RunMd("homotopy, Δy = (1, sin 20t)", r, ctl_x, names_y);
    double max_e1 = 0, max_e2 = 0;
    for (const auto& s : r.samples) {
      if (!r.arrived || s.t < r.t_arrival + 0.5) continue;
      max_e1 = std::max(max_e1, std::fabs(s.y(0) + s.dy(0)));
      max_e2 = std::max(max_e2, std::fabs(s.y(1) + s.dy(1)));
    }
    md += fmt::format("From 0.5 s after λ = 1 on, the controller regulates the measured y + Δy: max |y1 + Δy1| = {}, "
                      "max |y2 + Δy2| = {} (expected 20/√(100² + 20²) = {} for the first-order loop s/(s + 100) "
                      "driven by sin 20t). The true y1 settles at −1: a constant measurement offset cannot be told "
                      "from the output.\n\n",
                      Num(max_e1), Num(max_e2), Num(20 / std::sqrt(100.0 * 100 + 20 * 20)));
    md += RunPlots("perturbed", "dy = (1, sin 20t)", r, names_y, ctl_u, &files, true);
    summary["perturbed"] = RunToJson(r);
    summary["perturbed"]["max_abs_measured_error"] = {DoubleToJson(max_e1), DoubleToJson(max_e2)};
  }

  if (is_motor) {
    md += "### Steady-state accuracy (Sec. 5.3: speed error ≤ 0.2 %, flux error ≤ 2 %)\n\n";
    const MotorErrors clean = MotorAccuracy(hom, hs.y_ref, hom_o.t_final, ramp_time);
    // The paper's current noise: variance 0.005 A² on i_sd, i_sq, held 1 ms, seeded.
    hm::HomotopyRunOptions o = hom_o;
    const double hold = 1e-3, variance = 0.005;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> normal(0, std::sqrt(variance));
    std::vector<double> noise(2 * (static_cast<size_t>(o.t_final / hold) + 2));
    for (double& e : noise) e = normal(rng);
    o.perturbation_hold = hold;
    o.state_perturbation = [noise, hold, n](double t) {
      const auto k = static_cast<size_t>(t / hold + 1e-9);
      Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
      d(2) = noise[std::min(2 * k, noise.size() - 2)];
      d(3) = noise[std::min(2 * k + 1, noise.size() - 1)];
      return d;
    };
    const hm::HomotopyRunResult noisy = simulator.Run(o);
    const MotorErrors ne = MotorAccuracy(noisy, hs.y_ref, o.t_final, ramp_time);
    md += RunMd("homotopy with current noise", noisy, ctl_x, names_y);
    md += "Max relative errors over the last second of the 4 s run (speed = y2, flux = √y1):\n\n"
          "| run | speed error | flux error | max lag behind the ramp [rad/s] | meets 0.2 % / 2 % |\n|---|---|---|---|---|\n";
    auto row = [&](const char* who, const MotorErrors& e) {
      md += fmt::format("| {} | {:.4g} % | {:.4g} % | {} | {} |\n", who, 100 * e.speed, 100 * e.flux, Num(e.ramp_lag),
                        e.speed <= 2e-3 && e.flux <= 2e-2 ? "yes" : "no");
    };
    // The same noise with the faster outer loop of tests/homotopy/motor_simulation_test.cpp.
    hm::HomotopyRunOptions of = o;
    of.controller.outer_gain = {900, 60};
    const hm::HomotopyRunResult faster = simulator.Run(of);
    const MotorErrors fe = MotorAccuracy(faster, hs.y_ref, of.t_final, ramp_time);
    row("no noise", clean);
    row("current noise 0.005 A², held 1 ms (seed 7)", ne);
    row("same noise, outer gains (900, 60) instead of the spec's", fe);
    md += fmt::format("\nWith gains (900, 60): status `{}`, λ = 1 at t = {} s, max |u| = {} V.\n",
                      hm::HomotopyRunStatusToString(faster.status), faster.arrived ? Num(faster.t_arrival) : "—",
                      Num(faster.max_abs_u));
    md += "\nThe ramp enters as a measured-output offset with no feed-forward of its slope, hence a lag of about "
          "c₁·50/c₀ = 5 rad/s during the ramp (the paper reaches its speed by the same 2 s ramp, Fig. 7). The paper's "
          "outer loop is a PI loop on a reduced model behind a current loop; ours is (s + 20)² on the full "
          "voltage-input model, so the noise rejection differs.\n\n";
    md += RunPlots("noisy", "current noise", noisy, names_y, ctl_u, &files);
    summary["noisy"] = RunToJson(noisy);
    summary["accuracy"] = {{"no_noise", {{"speed_error", DoubleToJson(clean.speed)},
                                         {"flux_error", DoubleToJson(clean.flux)},
                                         {"ramp_lag", DoubleToJson(clean.ramp_lag)}}},
                           {"noise", {{"speed_error", DoubleToJson(ne.speed)},
                                      {"flux_error", DoubleToJson(ne.flux)},
                                      {"ramp_lag", DoubleToJson(ne.ramp_lag)}}},
                           {"noise_gains_900_60", {{"status", hm::HomotopyRunStatusToString(faster.status)},
                                                   {"speed_error", DoubleToJson(fe.speed)},
                                                   {"flux_error", DoubleToJson(fe.flux)},
                                                   {"max_abs_u", DoubleToJson(faster.max_abs_u)}}},
                           {"targets", {{"speed_error", 2e-3}, {"flux_error", 2e-2}}}};
  }

  // The embedded controller: the runtime library's sampled controller over the exported model
  // functions' tape, around the whole plant.
  {
    md += "## The embedded controller (sampled, runtime library)\n\n";
    hm::SampledHomotopySimulator sampled(problem);
    const double Ts = hs.sample_period;
    md += fmt::format(
        "The controller `stabilis export {} --format cpp-header` generates (`runtime::HomotopyController` over "
        "the generated model functions) is run here on the tape those functions are printed from — the same "
        "operations, bit for bit (`tests/homotopy_runtime`) — sampled with Ts = {} s (the spec's "
        "`sample_period`) and a zero-order hold, around the whole plant integrated between samples by Rodas4 "
        "(rtol 1e-9, exact Jacobian). {}z and Λ are advanced exactly over each sample; the switching rule is "
        "rules 1–5 above evaluated at the samples, with the retry delay and `max_switches`; rule 6 raises a fault bit "
        "(`kFaultNeverArrives`) instead of stopping; a "
        "measured-output perturbation Δy enters as in the continuous law.\n\n",
        spec.file, Num(Ts),
        problem.cascade() ? "The inner PI loops and the decoupling (`runtime::CascadeInnerLoop`, exported in the same "
                            "header) run at the same Ts; the command column is the outer controller's (the inner "
                            "references), max |u| is the plant input's. "
                          : "");
    hm::SampledRunOptions so;
    so.t_final = t_final;
    so.record_every = std::max(1, static_cast<int>(std::lround(1e-3 / Ts)));
    const double speed_ref = motor_like ? hs.y_ref(1) : 0;
    // The ramp as an offset of the measured ω equals the measured-output offset Δy₂ only where
    // no model function the controller evaluates depends on ω: true of the cascade's outer
    // model (ω̇ and φ̇_r do not contain ω), false of the voltage model (ω enters L_f² h through
    // the current equations), whose sampled run therefore regulates to the constant set point.
    const bool sampled_ramp = motor_like && problem.cascade();
    if (sampled_ramp) {
      const int omega_at = 0;  // ω electrical, y2 = ω/p with p = 2
      so.reference_offset = [speed_ref, ramp_time, omega_at, n](double t) {
        Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
        d(omega_at) = 2 * (speed_ref - speed_ref * std::min(t / ramp_time, 1.0));
        return d;
      };
    }
    const hm::SampledRunResult sr = sampled.Run(so);
    md += "| run | status | λ = 1 at | λ at the end | y at the end | max \\|command\\| | max \\|u\\| (plant) | faults |\n"
          "|---|---|---|---|---|---|---|---|\n";
    const std::string setpoint = sampled_ramp ? "speed ramp" : "constant set point";
    md += SampledRow(motor_like ? "sampled, " + setpoint + ", no noise" : std::string("sampled"), sr);
    summary["sampled"] = SampledToJson(sr);
    ok = ok && sr.arrived && sr.status == hm::SampledRunStatus::kCompleted;
    if (is_mimo) {  // Sec. 5.1's Δy, given to the runtime controller at every sample
      hm::SampledRunOptions po = so;
      po.output_perturbation = [](double t) {
        Eigen::VectorXd dy(2);
        dy << 1, std::sin(20 * t);
        return dy;
      };
      const hm::SampledRunResult pr = sampled.Run(po);
      md += SampledRow("sampled, Δy = (1, sin 20t)", pr);
      summary["sampled_output_perturbation"] = SampledToJson(pr);
    }
    if (!motor_like) {
      // Gap to the continuous run at the common instants.
      double gap = 0;
      for (const auto& c : hom.samples) {
        const long k = std::lround(c.t / Ts);
        if (std::fabs(k * Ts - c.t) > 1e-9 || k % so.record_every != 0) continue;
        const std::size_t at = static_cast<std::size_t>(k / so.record_every);
        if (at >= sr.samples.size()) break;
        gap = std::max(gap, (sr.samples[at].x - c.x).cwiseAbs().maxCoeff());
      }
      md += fmt::format("\nmax ‖x_sampled − x_continuous‖∞ over the run: {} (it shrinks in proportion to Ts: the "
                        "hold of u is the only approximation).\n\n",
                        Num(gap));
      summary["sampled"]["max_gap_to_continuous"] = DoubleToJson(gap);
    } else {
      hm::SampledRunOptions no = so;
      no.noise_stddev = Eigen::VectorXd::Zero(n);
      no.noise_stddev(2) = no.noise_stddev(3) = std::sqrt(0.005);
      no.seed = 7;
      const hm::SampledRunResult nr = sampled.Run(no);
      md += SampledRow("sampled, " + setpoint + ", current noise 0.005 A² (seed 7)", nr);
      const double lag_time = sampled_ramp ? ramp_time : 0;
      const MotorErrors ce = MotorAccuracy(sr, hs.y_ref, so.t_final, lag_time),
                        ne = MotorAccuracy(nr, hs.y_ref, so.t_final, lag_time);
      md += "\nSteady-state accuracy of the embedded controller, max relative errors over the last second "
            "(Sec. 5.3 targets: speed ≤ 0.2 %, flux ≤ 2 %); the current noise is redrawn every sample and seen by "
            "every loop:\n\n"
            "| run | speed error | flux error | max lag behind the ramp [rad/s] | meets 0.2 % / 2 % |\n|---|---|---|---|---|\n";
      for (const auto& [who, e] : {std::pair<const char*, MotorErrors>{"no noise", ce}, {"current noise (seed 7)", ne}}) {
        md += fmt::format("| {} | {:.4g} % | {:.4g} % | {} | {} |\n", who, 100 * e.speed, 100 * e.flux, Num(e.ramp_lag),
                          e.speed <= 2e-3 && e.flux <= 2e-2 ? "yes" : "no");  // NaN: no
      }
      md += "\n";
      summary["sampled_noisy"] = SampledToJson(nr);
      summary["sampled_accuracy"] = {{"no_noise", {{"speed_error", DoubleToJson(ce.speed)},
                                                   {"flux_error", DoubleToJson(ce.flux)},
                                                   {"ramp_lag", DoubleToJson(ce.ramp_lag)}}},
                                     {"noise", {{"speed_error", DoubleToJson(ne.speed)},
                                                {"flux_error", DoubleToJson(ne.flux)},
                                                {"ramp_lag", DoubleToJson(ne.ramp_lag)}}},
                                     {"targets", {{"speed_error", 2e-3}, {"flux_error", 2e-2}}}};
      const hm::SampledRunResult& pr = nr;
      {
        report::PlotSpec p = Plot("embedded controller, current noise: speed and flux", "speed [rad/s], flux x 100 [Wb]");
        p.series.push_back(SampledSeries(pr, "speed omega/p", [](const hm::SampledSample& q) { return q.y(1); }));
        p.series.push_back(SampledSeries(pr, "100 phi_r", [](const hm::SampledSample& q) { return 100 * q.x(1); }));
        files["sampled_y.svg"] = report::RenderSvg(p);
      }
      {
        report::PlotSpec p = Plot("embedded controller, current noise: plant inputs", "u");
        for (std::size_t i = 0; i < names_u.size(); ++i) {
          const int ii = static_cast<int>(i);
          p.series.push_back(SampledSeries(pr, names_u[i], [ii](const hm::SampledSample& q) { return q.u(ii); }));
        }
        files["sampled_u.svg"] = report::RenderSvg(p);
      }
      {
        report::PlotSpec p = Plot("embedded controller, current noise: states", "x");
        for (int i = 2; i < n; ++i) {
          p.series.push_back(SampledSeries(pr, names_x[static_cast<std::size_t>(i)], [i](const hm::SampledSample& q) { return q.x(i); }));
        }
        files["sampled_x.svg"] = report::RenderSvg(p);
      }
      md += "![sampled y](sampled_y.svg)\n\n![sampled u](sampled_u.svg)\n\n![sampled x](sampled_x.svg)\n\n";
    }
    {
      report::PlotSpec p = Plot("embedded controller: lambda at the samples", "lambda");
      p.series.push_back(SampledSeries(sr, "lambda", [](const hm::SampledSample& q) { return q.lambda; }));
      files["sampled_lambda.svg"] = report::RenderSvg(p);
      md += "![sampled lambda](sampled_lambda.svg)\n\n";
    }
  }

  // α trade-off.
  md += "## Choice of α (Remark 2): time to λ = 1 against max |u|\n\n";
  hm::AlphaTuningOptions topt;
  topt.sample_period = hs.sample_period;  // α·Ts < 1 for the exported controller
  const hm::AlphaTuningResult tune = hm::TuneAlpha(simulator, base, topt);
  md += fmt::format("Minimise the time at which λ ≡ 1 subject to max_i max_t |u_i|/u_max,i ≤ 1 over α ∈ [α/100, α·100] "
                    "({} log-spaced samples, then {}; {} simulations). Runs in which λ never reaches 1 are "
                    "infeasible and marked \"never\".{}\n\n",
                    topt.curve_points, tune.optimizer, tune.evaluations,
                    motor_like ? " The tuning runs use the spec's constant set points (no ramp, no noise), from the "
                               "spec's x0."
                             : "");
  {
    report::PlotSpec p;
    p.title = "alpha trade-off: time to lambda = 1 (never: drawn at the top)";
    p.xlabel = "log10 alpha";
    p.ylabel = "time to lambda = 1 [s]";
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
    files["alpha_tradeoff.svg"] = report::RenderSvg(p);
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
    if (!ratio.x.empty()) files["alpha_u.svg"] = report::RenderSvg(q);
    md += "![alpha trade-off](alpha_tradeoff.svg)\n\n";
    if (!ratio.x.empty()) md += "![max |u| / u_max](alpha_u.svg)\n\n";
  }
  md += "| α | time to λ = 1 | max \\|u\\| | max \\|u\\|/u_max | status | feasible | sample |\n|---|---|---|---|---|---|---|\n";
  json curve = json::array();
  for (const auto& s : tune.curve) {
    md += fmt::format("| {} | {} | {} | {:.4g} | {} | {} | {} |\n", Num(s.alpha),
                      s.arrived ? Num(s.t_arrival) + " s" : std::string("never"), Num(s.max_abs_u), s.max_u_ratio,
                      hm::HomotopyRunStatusToString(s.status), s.feasible ? "yes" : "no",
                      s.refinement ? "refinement" : "curve");
    curve.push_back(AlphaSampleToJson(s));
  }
  md += "\n" + tune.message + "\n\n";
  if (tune.ok) {
    md += fmt::format("**Chosen α = {}**: λ = 1 at t = {} s, max |u|/u_max = {} (the spec's α = {}).\n\n",
                      Num(tune.alpha_best), Num(tune.best.t_arrival), Num(tune.best.max_u_ratio), Num(hs.alpha));
  } else {
    md += "**No α satisfies the bound.**\n\n";
  }
  summary["alpha_tuning"] = {{"ok", tune.ok},
                             {"alpha_best", tune.ok ? DoubleToJson(tune.alpha_best) : json(nullptr)},
                             {"time_to_lambda_1", tune.ok ? DoubleToJson(tune.best.t_arrival) : json(nullptr)},
                             {"max_u_ratio", tune.ok ? DoubleToJson(tune.best.max_u_ratio) : json(nullptr)},
                             {"curve", curve}};
  ok = ok && tune.ok;

  // design.json (the homotopy controller's settings and the chosen α) and alpha_tuning.json.
  json design;
  design["schema"] = report::kHomotopyDesignSchema;
  design["schema_version"] = 1;
  design["generator"] = {{"program", "stabilis"}, {"version", STABILIS_VERSION}, {"command", g_command_line}};
  design["spec"] = {{"file", spec.file}, {"name", spec.name}, {"sha256", spec.hash}};
  design["controller"] = {{"law", "homotopy continuation (Borisevich & Schullerus eq. (13)), switching to eq. (5)"},
                          {"alpha_spec", DoubleToJson(hs.alpha)},
                          {"alpha_tuned", tune.ok ? DoubleToJson(tune.alpha_best) : json(nullptr)},
                          {"outer_gain", hs.outer_gain},
                          {"outer_integral_gain", DoubleToJson(hs.outer_integral_gain)},
                          {"x0", VectorToJson(hs.x0)},
                          {"y_ref", VectorToJson(hs.y_ref)},
                          {"u_max", VectorToJson(hs.u_max)},
                          {"sigma_ref", DoubleToJson(problem.sigma_ref)},
                          {"relative_degrees", degrees}};
  design["certificate"] = report::OuterLoopCertificateToJson(outer);
  files["design.json"] = design.dump(1) + "\n";
  json tuning_doc;
  tuning_doc["generator"] = design["generator"];
  tuning_doc["spec"] = design["spec"];
  tuning_doc["tuning"] = {{"param", "alpha"},  {"optimizer", tune.optimizer}, {"evaluations", tune.evaluations},
                          {"ok", tune.ok},     {"curve", curve},              {"message", tune.message},
                          {"u_max", VectorToJson(hs.u_max)}};
  if (tune.ok) tuning_doc["tuning"]["alpha_best"] = DoubleToJson(tune.alpha_best);
  files["alpha_tuning.json"] = tuning_doc.dump(1) + "\n";

  if (!spec.notes.empty()) md += "## Notes from the spec\n\n" + spec.notes + "\n";
  files["report.md"] = md;
  files["summary.json"] = summary.dump(1) + "\n";
  CreateOutputFolder(out_dir);
  for (const auto& [name, text] : files) WriteFileAtomically((fs::path(out_dir) / name).string(), text);
  std::cout << "wrote " << files.size() << " files to " << out_dir << "\n";
  return ok ? kSuccess : kNegativeVerdict;
}

nlohmann::json AlphaSampleToJson(const homotopy::AlphaSample& s) {
  return {{"alpha", DoubleToJson(s.alpha)},
          {"time_to_lambda_1", s.arrived ? DoubleToJson(s.t_arrival) : json("never")},
          {"max_abs_u", DoubleToJson(s.max_abs_u)},
          {"max_u_ratio", DoubleToJson(s.max_u_ratio)},
          {"status", hm::HomotopyRunStatusToString(s.status)},
          {"feasible", s.feasible},
          {"refinement", s.refinement}};
}

}  // namespace stabilis::cli
