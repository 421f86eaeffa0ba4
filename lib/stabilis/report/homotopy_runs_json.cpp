#include "stabilis/report/homotopy_runs_json.hpp"

#include <fmt/core.h>

#include <cmath>

#include "stabilis/report/json_values.hpp"
#include "stabilis/report/markdown.hpp"

namespace stabilis::report {

using nlohmann::json;
namespace hm = homotopy;

json HomotopyRunToJson(const hm::HomotopyRunResult& r) {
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

json SampledRunToJson(const hm::SampledRunResult& r) {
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

json ScenarioResultToJson(const hm::ScenarioResult& r) {
  const hm::Scenario& s = *r.scenario;
  json doc = r.continuous ? HomotopyRunToJson(*r.continuous) : SampledRunToJson(*r.sampled);
  doc["simulator"] = hm::ScenarioSimulatorToString(s.simulator);
  doc["failed"] = r.failed();  // homotopy::ScenarioResult::failed: diverged, a failed law or solver, a missed must_arrive
  if (s.measured_error_after_arrival >= 0) {
    json errors = json::array();
    for (double e : r.max_abs_measured_error) errors.push_back(DoubleToJson(e));
    doc["max_abs_measured_error"] = errors;
  }
  if (s.accuracy) {
    json accuracy = json::object();
    for (const auto& q : r.accuracy) {
      accuracy[q.label] = {{"error", DoubleToJson(q.error)},
                           {"tolerance", DoubleToJson(q.tolerance)},
                           {"meets", q.meets()},
                           {"track_error", std::isnan(q.track_error) ? json(nullptr) : DoubleToJson(q.track_error)}};
    }
    doc["accuracy"] = accuracy;
  }
  if (r.gap_to_continuous) doc["max_gap_to_continuous"] = DoubleToJson(*r.gap_to_continuous);
  return doc;
}

json HomotopySimulationToJson(const hm::HomotopyProblem& problem, const std::vector<hm::ScenarioResult>& results) {
  json scenarios = json::object();
  for (const auto& r : results) scenarios[r.scenario->name] = ScenarioResultToJson(r);
  return {{"schema", kHomotopySimulationSchema},
          {"schema_version", 1},
          {"spec", SpecReferenceToJson(problem.spec)},
          {"scenarios", scenarios}};
}

std::string ScenarioTrajectoryCsv(const hm::HomotopyProblem& problem, const hm::ScenarioResult& r) {
  const bool sampled = r.sampled.has_value();
  const auto& states = sampled ? problem.plant.state_names : problem.model.state_names;
  const auto& inputs = sampled ? problem.plant.input_names : problem.model.input_names;
  std::string csv = "t,lambda";
  for (const auto& x : states) csv += "," + x;
  for (const auto& y : problem.plant.output_names) csv += "," + y;
  for (const auto& u : inputs) csv += "," + u;
  csv += "\n";
  auto row = [&csv](double t, double lambda, const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                    const Eigen::VectorXd& u) {
    csv += fmt::format("{:.17g},{:.17g}", t, lambda);
    for (const Eigen::VectorXd* v : {&x, &y, &u}) {
      for (Eigen::Index i = 0; i < v->size(); ++i) csv += fmt::format(",{:.17g}", (*v)(i));
    }
    csv += "\n";
  };
  if (sampled) {
    for (const auto& q : r.sampled->samples) row(q.t, q.lambda, q.x, q.y, q.u);
  } else {
    for (const auto& q : r.continuous->samples) row(q.t, q.lambda(), q.x, q.y, q.control.u());
  }
  return csv;
}

}  // namespace stabilis::report
