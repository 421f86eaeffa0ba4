// simulate() of a state-feedback problem (`stabilis simulate`): the designed controller (the
// runtime library's code) and the spec's sliding-mode baseline, each a recorded run, a noise-free
// run and a Monte Carlo over seeds; arrays t (samples), x (samples × n), u (samples × m).
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "problem.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/pipeline/simulate_stage.hpp"

namespace stabilis::python {
namespace {

py::dict TrajectoryToPython(const sim::SimulationResult& run) {
  py::dict d;
  const sim::Trajectory& tr = run.trajectory;
  d["t"] = ToNumpy(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(tr.t.data(), static_cast<Eigen::Index>(tr.t.size()))));
  d["x"] = RowsToNumpy(tr.x, static_cast<size_t>(tr.n));
  d["u"] = RowsToNumpy(tr.u, static_cast<size_t>(tr.m));
  d["rmse"] = run.rmse;
  d["ise"] = run.ise;
  d["max_abs_u"] = run.max_abs_u;
  d["t_end"] = run.t_end;
  d["ok"] = run.status == sim::SimulationResult::Status::kOk;
  d["message"] = run.message;
  return d;
}

py::dict RunsToPython(const pipeline::ControllerRuns& runs) {
  py::dict d = TrajectoryToPython(runs.nominal);
  d["description"] = runs.description;
  const sim::RunMetrics& m = runs.nominal_metrics;
  py::dict metrics;
  metrics["rmse"] = m.rmse;
  metrics["settled"] = m.settled;
  metrics["settling_time"] = m.settling_time;
  metrics["overshoot_percent"] = m.overshoot_percent;
  metrics["max_abs_u"] = m.max_abs_u;
  metrics["claim_checked"] = m.claim_checked;
  metrics["claim_held"] = m.claim_held;
  metrics["max_region_level"] = m.max_region_level;
  metrics["max_envelope_ratio"] = m.max_envelope_ratio;
  d["metrics"] = metrics;
  d["noise_free"] = TrajectoryToPython(runs.noise_free);
  d["rmse_per_run"] = runs.monte_carlo.rmse_per_run;
  return d;
}

// Progress from the Monte Carlo's worker threads (serialised by the library): the callable runs
// with the GIL taken here. An exception it raises cannot cross the worker thread: the first one is
// kept (as text) and raised when the run is over; later calls are skipped.
struct Progress {
  std::function<void(const std::string&, int, int)> callback;
  std::shared_ptr<std::string> failure = std::make_shared<std::string>();
};

Progress ProgressCallback(const py::object& progress) {
  Progress out;
  if (progress.is_none()) return out;
  auto callable = std::make_shared<py::object>(progress);
  auto failure = out.failure;
  out.callback = [callable, failure](const std::string& label, int done, int total) {
    py::gil_scoped_acquire acquire;
    if (!failure->empty()) return;
    try {
      (*callable)(label, done, total);
    } catch (py::error_already_set& e) {
      *failure = e.what();
    }
  };
  return out;
}

py::dict Simulate(const Problem& problem, const std::shared_ptr<Design>& given, int runs, const py::object& progress,
                  const std::optional<std::vector<double>>& x0, const std::optional<double>& t_final) {
  std::shared_ptr<Design> design = given;
  if (!design) {
    const nlohmann::json document = WithCore([&] {
      pipeline::DesignRequest request;
      request.command = "stabilis (python) simulate";
      return report::DesignArtifactToJson(pipeline::ComputeDesign(problem.Plant(), request).artifact);
    });
    design = Design::FromText(document.dump(1) + "\n", "<design of " + problem.spec().name + ">");
  }
  if (!design->parsed) throw py::value_error("simulate(): a homotopy design is simulated from its problem alone");
  const Progress bar = ProgressCallback(progress);
  pipeline::SimulateRequest request{runs, bar.callback, "stabilis (python) simulate", {}};
  // Checked by stabilis.simulate (one value per state, t_final > 0).
  if (x0) request.overrides.x0 = Eigen::Map<const Eigen::VectorXd>(x0->data(), static_cast<Eigen::Index>(x0->size()));
  request.overrides.t_final = t_final;
  std::unique_ptr<pipeline::SimulationOutcome> out = WithCore([&] {
    pipeline::RequireDesignOfSpec(*design->parsed, problem.spec(), design->name);
    return std::make_unique<pipeline::SimulationOutcome>(pipeline::RunSimulations(problem.Plant(), *design->parsed, request));
  });
  if (!bar.failure->empty()) throw std::runtime_error("simulate(): the progress callback raised: " + *bar.failure);
  py::dict d;
  d["document"] = ToPython(out->document);
  d["proposed"] = RunsToPython(out->proposed);
  d["baseline"] = out->baseline ? py::object(RunsToPython(*out->baseline)) : py::object(py::none());
  d["ok"] = out->ok();
  d["design"] = design;
  return d;
}

}  // namespace

void BindSimulate(py::module_& m) {
  m.def("_simulate", &Simulate, py::arg("problem"), py::arg("design") = nullptr, py::arg("runs") = 0,
        py::arg("progress") = py::none(), py::arg("x0") = py::none(), py::arg("t_final") = py::none());
}

}  // namespace stabilis::python
