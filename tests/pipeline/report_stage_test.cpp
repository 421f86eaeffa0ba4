// The report as a library call (lib/stabilis/pipeline/report_stage.hpp, homotopy_report.hpp):
// the model's numbers are the ones the rendered files show, the rendered design.json is the text
// the verifier proved, the command line enters only the banner and the generator fields, and a
// report model can be moved without losing its scenarios.
#include "stabilis/pipeline/report_stage.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"
#include "stabilis/pipeline/homotopy_report.hpp"
#include "stabilis/report/markdown.hpp"

namespace stabilis::pipeline {
namespace {

using nlohmann::json;

std::string ProblemFile(const std::string& name) {
  return std::string(STABILIS_SOURCE_DIR) + "/problems/" + name + ".yaml";
}

int Occurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(StateFeedbackReport, TheRenderedNumbersAreTheModels) {
  std::map<std::string, int> progress_total;  // the Monte Carlo bars
  std::vector<std::string> stages;             // progress.hpp: total 0 begins a stage
  ReportRequest request;
  request.seeds = 3;
  request.command = "test one";
  request.progress = [&](const std::string& label, int done, int total) {
    EXPECT_LE(done, total);
    if (total == 0) {
      stages.push_back(label);
    } else if (label != "eps_T(psi) scan") {
      progress_total[label] = total;
    }
  };
  const StateFeedbackReport r = BuildStateFeedbackReport(LoadPlant(ProblemFile("fuel_cell_certified"), true), request);
  ASSERT_TRUE(r.design.certificate.has_value());
  ASSERT_TRUE(r.verification.has_value());
  EXPECT_TRUE(r.verification->verified()) << r.verification->report.BriefReport();
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.design.controllability.controllable);
  ASSERT_TRUE(r.eps_of_psi.has_value());
  EXPECT_EQ(r.eps_of_psi->eps_curve.size(), 40u);
  ASSERT_TRUE(r.simulation.has_value());
  EXPECT_EQ(r.simulation->proposed.monte_carlo.runs, 3);
  for (const auto& [label, total] : progress_total) EXPECT_EQ(total, 3) << label;
  EXPECT_EQ(progress_total.size(), r.simulation->baseline ? 2u : 1u);
  EXPECT_EQ(stages, (std::vector<std::string>{"design and certificate", "independent verification", "simulation"}));

  const ReportFiles files = RenderStateFeedbackReport(r, request.command);
  EXPECT_EQ(files.at("design.json"), r.design_text);  // the proven text is the written text
  const json summary = json::parse(files.at("summary.json"));
  EXPECT_EQ(summary["verified"], true);
  EXPECT_EQ(summary["certificate"]["eps"].get<double>(), r.design.certificate->eps);
  EXPECT_EQ(summary["certificate"]["region_c"].get<double>(), r.design.certificate->region_c);
  EXPECT_EQ(summary["simulation"]["proposed_rmse"]["mean"].get<double>(), r.simulation->proposed.monte_carlo.rmse.mean);
  EXPECT_EQ(json::parse(files.at("simulation.json")), r.simulation->document);
  const std::string& md = files.at("report.md");
  EXPECT_EQ(Occurrences(md, "**Guarantee, proven**"), 2) << "the headline and the certificate's section";
  EXPECT_NE(md.find("Command: `test one`"), std::string::npos);

  // Another command line changes the banner and the generator fields, nothing else.
  const ReportFiles again = RenderStateFeedbackReport(r, "test two");
  EXPECT_EQ(again.at("summary.json"), files.at("summary.json"));
  EXPECT_EQ(json::parse(again.at("simulation.json"))["generator"]["command"], "test one")
      << "simulation.json is the simulate stage's, made with the request's command";
  EXPECT_EQ(json::parse(again.at("design.json"))["generator"]["command"], "test one");
  EXPECT_NE(again.at("report.md").find("Command: `test two`"), std::string::npos);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Issue #17: with nothing random the Monte Carlo is one run and the report says what the
// simulation had (no amplitude-less "uniform01 × held" line, no legend for a missing baseline).
TEST(StateFeedbackReport, NothingRandomIsOneRunAndSaysSo) {
  std::string text = ReadText(ProblemFile("fuel_cell_certified"));
  const std::string input = "    input: {distribution: uniform01, amplitude: 0.2, hold: 1e-3}\n";
  const std::string state = "    state: {distribution: uniform01, amplitude: 5, hold: 1e-3}\n";
  ASSERT_NE(text.find(input), std::string::npos);
  ASSERT_NE(text.find(state), std::string::npos);
  const std::string noisy_text = text;
  text.replace(text.find(input), input.size(), "    input: {distribution: uniform01, amplitude: 0, hold: 1e-3}\n");
  text.replace(text.find(state), state.size(), "");

  ReportRequest request;
  request.seeds = 7;
  request.command = "test";
  const StateFeedbackReport quiet = BuildStateFeedbackReport(LoadPlant(model::ParsePlantSpec(text, "quiet.yaml"), true), request);
  ASSERT_TRUE(quiet.simulation.has_value());
  EXPECT_EQ(quiet.simulation->proposed.monte_carlo.runs, 1);
  EXPECT_EQ(quiet.simulation->document["setup"]["random"], false);
  EXPECT_EQ(quiet.simulation->document["setup"]["monte_carlo_runs"], 1);
  const ReportFiles files = RenderStateFeedbackReport(quiet, request.command);
  const std::string& md = files.at("report.md");
  EXPECT_NE(md.find("input disturbance none; state disturbance none; no disturbance, so one run"), std::string::npos) << md;
  EXPECT_EQ(md.find("held 0.001"), std::string::npos);
  EXPECT_FALSE(quiet.simulation->baseline.has_value());
  EXPECT_NE(files.at("states.svg").find("states (proposed)"), std::string::npos);
  EXPECT_EQ(files.at("states.svg").find("SMC"), std::string::npos);

  request.seeds = 2;
  const StateFeedbackReport noisy =
      BuildStateFeedbackReport(LoadPlant(model::ParsePlantSpec(noisy_text, "noisy.yaml"), true), request);
  EXPECT_EQ(noisy.simulation->proposed.monte_carlo.runs, 2);
  const std::string noisy_md = RenderStateFeedbackReport(noisy, request.command).at("report.md");
  EXPECT_NE(noisy_md.find("input disturbance uniform01 × 0.2/0.2/0.2 held 0.001 s; state disturbance uniform01 × "
                          "5/5/5 held 0.001 s; seed 1; Monte Carlo over 2 seeds"),
            std::string::npos)
      << noisy_md;
}

// The sampled controller's section (issue 22): at the embedded fuel cell's Ts the runs stay inside
// the proven sets and the held loop's limit is found above the largest certified Ts; at a Ts
// beyond the limit nothing is certified and the section says so (no R to start runs from).
TEST(StateFeedbackReport, TheSampledSectionChecksTheRuntimeAgainstTheCertificate) {
  ReportRequest request;
  request.seeds = 2;
  const StateFeedbackReport r = BuildStateFeedbackReport(LoadPlant(ProblemFile("fuel_cell_embedded"), true), request);
  ASSERT_TRUE(r.design.sampled.has_value());
  ASSERT_TRUE(r.design.sampled->certified) << r.design.sampled->message;
  ASSERT_TRUE(r.sampled_study.has_value());
  const SampledStudy& st = *r.sampled_study;
  EXPECT_TRUE(st.checked);
  EXPECT_EQ(st.held, st.runs);
  EXPECT_GT(st.runs, 0);
  EXPECT_LE(st.max_level_ratio, 1.0);
  EXPECT_TRUE(st.box_checked);
  EXPECT_LE(st.max_box_ratio, 1.0);
  EXPECT_GT(st.max_box_ratio, 0.0);
  EXPECT_GT(st.diverging_period, r.design.sampled->largest_sample_period);
  EXPECT_GT(st.ratio, 0.9);
  EXPECT_LT(st.ratio, 1.0);
  const ReportFiles files = RenderStateFeedbackReport(r, "t");
  const json summary = json::parse(files.at("summary.json"));
  EXPECT_EQ(summary["sampled_certificate"]["runs_inside"], st.held);
  EXPECT_NE(files.at("report.md").find("## Sampled controller (zero-order hold, Ts = 0.0002 s)"), std::string::npos);

  std::string text = ReadText(ProblemFile("fuel_cell_embedded"));
  text.replace(text.find("sample_period: 2e-4"), 19, "sample_period: 2e-3");
  const StateFeedbackReport slow = BuildStateFeedbackReport(LoadPlant(model::ParsePlantSpec(text, "slow.yaml"), true), request);
  ASSERT_TRUE(slow.design.sampled.has_value());
  EXPECT_EQ(slow.design.sampled->status, certify::SampledCertificate::Status::kNoSolution);
  ASSERT_TRUE(slow.sampled_study.has_value());
  EXPECT_FALSE(slow.sampled_study->checked);
  const std::string md = RenderStateFeedbackReport(slow, "t").at("report.md");
  EXPECT_NE(md.find("Status `no_solution`"), std::string::npos) << md;
}

// A toy CSTR-like plant whose states and inputs have different units and scales (T ≈ 350 K beside
// C_A ≈ 0.5 mol/L) and whose time runs in minutes, with a sliding-mode baseline.
const char* kMixedUnits = R"(stabilis: 1
name: mixed_units
time_unit: min
states:
  - {name: T, unit: K}
  - {name: CA, unit: mol/L}
inputs:
  - {name: Tc, unit: K}
  - {name: q, unit: L/min}
dynamics:
  T: -(T - 350) + (Tc - 300)
  CA: -2*(CA - 0.5) + (q - 1)
operating_point:
  states: [350, 0.5]
  inputs: [300, 1]
uncertainty:
  input: [0.01, 0.01]
controller:
  structure: {Tc: [T], q: [CA]}
  gains: {Tc: {T: 1}, q: {CA: 2}}
certificate:
  psi: 0.1
  S: identity
simulation:
  x0: [352, 0.6]
  t_final: 5
  output_step: 1e-2
  seed: 1
  monte_carlo: 1
baseline:
  sliding_mode:
    surfaces: {Tc: {T: 1}, q: {CA: 2}}
    switching_gain: [2, 0.2]
    boundary_layer: [2, 0.2]
)";

// Issue #17: one panel per state and per input, each labelled "name [unit]", the proposed and the
// baseline run in each, the operating point as a reference line, and the time axis in the spec's
// time_unit; the markdown and the JSON documents never call the plant's time "s".
TEST(StateFeedbackReport, OnePanelPerQuantityInTheSpecsUnits) {
  ReportRequest request;
  request.seeds = 1;
  const StateFeedbackReport r =
      BuildStateFeedbackReport(LoadPlant(model::ParsePlantSpec(kMixedUnits, "mixed.yaml"), true), request);
  ASSERT_TRUE(r.simulation.has_value());
  ASSERT_TRUE(r.simulation->baseline.has_value());
  const ReportFiles files = RenderStateFeedbackReport(r, "t");
  const std::string& states = files.at("states.svg");
  const std::string& inputs = files.at("inputs.svg");
  // gnuplot names the first curve of the k-th panel of a multiplot gnuplot_plot_1a, _1b, ...
  EXPECT_EQ(Occurrences(states, "<g id=\"gnuplot_plot_1"), 2) << "one panel per state";
  EXPECT_EQ(Occurrences(inputs, "<g id=\"gnuplot_plot_1"), 2) << "one panel per input";
  for (const char* label : {"T [K]", "CA [mol/L]"}) EXPECT_EQ(Occurrences(states, std::string(">") + label + "<"), 1) << label;
  for (const char* label : {"Tc [K]", "q [L/min]"}) EXPECT_EQ(Occurrences(inputs, std::string(">") + label + "<"), 1) << label;
  for (const std::string* svg : {&states, &inputs}) {
    EXPECT_EQ(Occurrences(*svg, "<title>proposed</title>"), 2);
    EXPECT_EQ(Occurrences(*svg, "<title>SMC</title>"), 2);
    EXPECT_EQ(Occurrences(*svg, ">t [min]<"), 1) << "one shared time axis, in minutes";
    EXPECT_EQ(svg->find("[s]"), std::string::npos);
  }
  EXPECT_NE(states.find("states (proposed solid, sliding-mode baseline dashed)"), std::string::npos);
  EXPECT_NE(states.find("<title>T*</title>"), std::string::npos) << "x* as a reference line";
  EXPECT_NE(inputs.find("<title>q*</title>"), std::string::npos) << "u* as a reference line";
  // The same colour for a quantity's two runs, another for the next quantity.
  const auto stroke_after = [&](const std::string& svg, std::size_t from) {
    const std::size_t at = svg.find("stroke='", from);  // the curve's path: stroke='rgb(  0, 114, 178)'
    return at == std::string::npos ? std::string() : svg.substr(at, svg.find('\'', at + 8) - at);
  };
  const std::size_t pc_a = states.find("<title>proposed</title>"), smc_a = states.find("<title>SMC</title>");
  const std::size_t pc_b = states.find("<title>proposed</title>", pc_a + 1);
  EXPECT_EQ(stroke_after(states, pc_a), stroke_after(states, smc_a));
  EXPECT_NE(stroke_after(states, pc_a), stroke_after(states, pc_b));

  const std::string& md = files.at("report.md");
  EXPECT_NE(md.find("| τ [min] |"), std::string::npos) << md;
  EXPECT_NE(md.find("x0 = (352, 0.6), 5 min,"), std::string::npos) << md;
  EXPECT_EQ(md.find("[s]"), std::string::npos) << md;
  EXPECT_FALSE(std::regex_search(md, std::regex("[0-9] s\\b"))) << md;
  if (r.design.certificate && r.design.certificate->certified) {
    EXPECT_NE(md.find(" min it is inside"), std::string::npos) << "the guarantee's finite time";
  }
  EXPECT_EQ(json::parse(files.at("summary.json"))["time_unit"], "min");
  EXPECT_EQ(json::parse(files.at("simulation.json"))["setup"]["time_unit"], "min");
  EXPECT_EQ(json::parse(files.at("design.json"))["spec"]["time_unit"], "min");
}

// Without a baseline the panels and the legend name none.
TEST(StateFeedbackReport, PanelsWithoutABaselineNameNone) {
  std::string text = kMixedUnits;
  text = text.substr(0, text.find("baseline:"));
  ReportRequest request;
  request.seeds = 1;
  const StateFeedbackReport r =
      BuildStateFeedbackReport(LoadPlant(model::ParsePlantSpec(text, "mixed.yaml"), true), request);
  ASSERT_FALSE(r.simulation->baseline.has_value());
  const ReportFiles files = RenderStateFeedbackReport(r, "t");
  for (const char* name : {"states.svg", "inputs.svg"}) {
    EXPECT_EQ(files.at(name).find("SMC"), std::string::npos) << name;
    EXPECT_EQ(Occurrences(files.at(name), "<title>proposed</title>"), 2) << name;
  }
  EXPECT_NE(files.at("states.svg").find("states (proposed)"), std::string::npos);
}

// Issue #17: a user's report speaks of the user's plant. The methods are named for what they do,
// not by the equation and remark numbers of the papers the bundled problems come from; the
// "published" column appears only when the spec gives published values; and the two bounds on
// ‖e‖² that were both called ε are named apart: the level bound ε_c (from Ω_c, from t = 0) and the
// finite-time bound ε_T (after the descent), the one the ε_T(ψ) scan and plot show.
TEST(StateFeedbackReport, AUsersReportHasNoPaperWordsAndNamesBothBounds) {
  ReportRequest request;
  request.seeds = 1;
  const StateFeedbackReport r =
      BuildStateFeedbackReport(LoadPlant(model::ParsePlantSpec(kMixedUnits, "mixed.yaml"), true), request);
  ASSERT_TRUE(r.design.certificate && r.design.certificate->certified) << r.design.certificate->message;
  const ReportFiles files = RenderStateFeedbackReport(r, "t");
  const std::string& md = files.at("report.md");
  for (const char* word : {"Rubio", "Borisevich", "paper", "Paper", "eq. (", "eq. ", "Remark", "Theorem", "Fig",
                           "DESIGN.md", "(PC)", "PC ", "published"}) {
    EXPECT_EQ(md.find(word), std::string::npos) << "'" << word << "' in\n" << md;
  }
  const certify::Certificate& c = *r.design.certificate;
  ASSERT_GT(c.eps_attracting, 0.0);
  ASSERT_LT(c.eps_attracting, c.eps) << "the test needs the two bounds to differ";
  EXPECT_NE(md.find("| level bound ε_c |"), std::string::npos) << md;
  EXPECT_NE(md.find("| finite-time bound ε_T |"), std::string::npos) << md;
  EXPECT_NE(md.find("level bound eps_c = "), std::string::npos) << "the status line names ε_c";
  EXPECT_NE(md.find("finite-time bound eps_T = "), std::string::npos) << "and ε_T";
  EXPECT_NE(md.find("### The finite-time bound ε_T(ψ)"), std::string::npos) << md;
  EXPECT_EQ(md.find("ε = "), std::string::npos) << "no bare ε left: " << md;
  EXPECT_EQ(md.find("eps = "), std::string::npos) << md;
  EXPECT_EQ(md.find("eps there"), std::string::npos) << md;
  // gnuplot draws eps_T with T as a subscript.
  EXPECT_NE(files.at("eps_psi.svg").find("certified finite-time bound eps"), std::string::npos);
  // The curve is ε_T: its best point is the certificate's ε_T at that ψ, not its ε_c.
  const certify::PsiTuningResult& t = *r.eps_of_psi;
  ASSERT_TRUE(t.ok);
  EXPECT_NE(md.find("with ε_T = " + report::Num(t.eps_best)), std::string::npos) << md;
  EXPECT_DOUBLE_EQ(t.eps_best, t.best.eps_attracting);
}

TEST(HomotopyReport, AMovedModelRendersTheSameFiles) {
  HomotopyReport built = BuildHomotopyReport(model::ReadPlantSpec(ProblemFile("fold_scalar")));
  ASSERT_EQ(built.scenarios.size(), built.problem->scenarios.size());
  const ReportFiles before = RenderHomotopyReport(built, "c");
  const HomotopyReport moved = std::move(built);
  const ReportFiles after = RenderHomotopyReport(moved, "c");
  EXPECT_EQ(before, after);

  bool every_scenario_ok = true;
  for (const auto& s : moved.scenarios) every_scenario_ok = every_scenario_ok && s.ok();
  EXPECT_EQ(moved.ok(), every_scenario_ok && moved.tuning.ok);
  const json summary = json::parse(after.at("summary.json"));
  EXPECT_EQ(summary["kind"], "homotopy");
  EXPECT_EQ(summary["scenarios"].size(), moved.scenarios.size());
  ASSERT_TRUE(moved.tuning.ok);
  EXPECT_EQ(summary["alpha_tuning"]["alpha_best"].get<double>(), moved.tuning.alpha_best);
  const json design = json::parse(after.at("design.json"));
  EXPECT_EQ(design["controller"]["alpha_tuned"].get<double>(), moved.tuning.alpha_best);
  EXPECT_EQ(design["certificate"]["certified"], moved.outer.certified());
  const json tuning = json::parse(after.at("alpha_tuning.json"));
  EXPECT_EQ(tuning["tuning"]["curve"].size(), moved.tuning.curve.size());
}

TEST(MakeReport, ASpecWithNeitherControllerNorHomotopyIsBadInput) {
  const model::PlantSpec spec = model::ParsePlantSpec(
      "stabilis: 1\nname: bare\nstates: [x]\ninputs: [u]\ndynamics:\n  x: -x + u\noperating_point:\n  states: [0]\n  inputs: [0]\n",
      "bare.yaml");
  try {
    MakeReport(spec, {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no 'controller' section"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace stabilis::pipeline
