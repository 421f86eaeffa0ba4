// Homotopy problems (Borisevich & Schullerus): the analysis of the affine model (relative degrees,
// decoupling matrix at the operating point, outer loop) and the spec's scenarios run by the
// continuous simulator or the sampled runtime controller, with λ(t), x, u and y as arrays.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "problem.hpp"
#include "stabilis/homotopy/scenario_run.hpp"
#include "stabilis/report/homotopy_export.hpp"
#include "stabilis/report/homotopy_runs_json.hpp"

namespace stabilis::python {
namespace {

// Columns of per-sample vectors (samples × width; width 0 gives an empty samples × 0 array).
template <class Sample, class Get>
py::array_t<double> Stack(const std::vector<Sample>& samples, Get get) {
  size_t width = samples.empty() ? 0 : static_cast<size_t>(get(samples.front()).size());
  std::vector<double> flat;
  flat.reserve(samples.size() * width);
  for (const Sample& s : samples) {
    const Eigen::VectorXd v = get(s);
    for (size_t k = 0; k < width; ++k) flat.push_back(k < static_cast<size_t>(v.size()) ? v(static_cast<Eigen::Index>(k)) : NAN);
  }
  return RowsToNumpy(flat, width);
}

template <class Sample, class Get>
py::array_t<double> Column(const std::vector<Sample>& samples, Get get) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(samples.size()));
  for (size_t k = 0; k < samples.size(); ++k) out(static_cast<Eigen::Index>(k)) = get(samples[k]);
  return ToNumpy(out);
}

py::dict ScenarioToPython(const homotopy::ScenarioResult& r, int m) {
  py::dict d;
  d["name"] = r.scenario->name;
  d["caption"] = r.scenario->caption;
  d["arrived"] = r.arrived();
  d["ok"] = r.ok();
  if (r.continuous) {
    const auto& s = r.continuous->samples;
    d["simulator"] = "continuous";
    d["t"] = Column(s, [](const homotopy::HomotopySample& x) { return x.t; });
    d["lambda_"] = Column(s, [](const homotopy::HomotopySample& x) { return x.lambda(); });
    d["x"] = Stack(s, [](const homotopy::HomotopySample& x) { return x.x; });
    d["u"] = Stack(s, [m](const homotopy::HomotopySample& x) -> Eigen::VectorXd { return x.control.control.head(m); });
    d["y"] = Stack(s, [](const homotopy::HomotopySample& x) { return x.y; });
    d["message"] = r.continuous->message;
  } else {
    const auto& s = r.sampled->samples;
    d["simulator"] = "sampled";
    d["t"] = Column(s, [](const homotopy::SampledSample& x) { return x.t; });
    d["lambda_"] = Column(s, [](const homotopy::SampledSample& x) { return x.lambda; });
    d["x"] = Stack(s, [](const homotopy::SampledSample& x) { return x.x; });
    d["u"] = Stack(s, [](const homotopy::SampledSample& x) { return x.u; });
    d["y"] = Stack(s, [](const homotopy::SampledSample& x) { return x.y; });
    d["message"] = r.sampled->message;
  }
  d["document"] = ToPython(report::ScenarioResultToJson(r));
  return d;
}

py::dict SimulateHomotopy(const Problem& problem) {
  struct Runs {
    nlohmann::json document;
    std::vector<homotopy::ScenarioResult> results;
    int m = 0;
  };
  // ScenarioResult points into the problem's scenarios, which the Problem keeps alive.
  const Runs runs = WithCore([&] {
    const homotopy::HomotopyProblem& h = problem.Homotopy();
    Runs out;
    out.results = homotopy::RunScenarios(h);
    out.document = report::HomotopySimulationToJson(h, out.results);
    out.m = h.plant.m();
    return out;
  });
  py::dict d;
  d["document"] = ToPython(runs.document);
  py::dict scenarios;
  bool ok = true;
  for (const auto& r : runs.results) {
    scenarios[py::str(r.scenario->name)] = ScenarioToPython(r, runs.m);
    ok = ok && r.ok();
  }
  d["scenarios"] = scenarios;
  d["ok"] = ok;
  return d;
}

}  // namespace

void BindHomotopy(py::module_& m) {
  m.def("_simulate_homotopy", &SimulateHomotopy, py::arg("problem"));
  m.def(
      "_export_homotopy",
      [](const Problem& problem, double sample_period) {
        return WithCore([&] {
          const homotopy::HomotopyProblem& h = problem.Homotopy();
          const double Ts = sample_period > 0 ? sample_period : h.settings.sample_period;
          return report::ExportHomotopyHeader({&h, Ts, "stabilis (python) export"});
        });
      },
      py::arg("problem"), py::arg("sample_period") = 0.0);
}

}  // namespace stabilis::python
