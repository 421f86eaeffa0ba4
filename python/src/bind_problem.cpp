// stabilis.Problem (a spec read and checked once) and Problem.check() (`stabilis check`).
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "problem.hpp"
#include "stabilis/pipeline/check_stage.hpp"

namespace stabilis::python {

std::mutex& CoreMutex() {
  static std::mutex mutex;
  return mutex;
}

Problem::Problem(model::PlantSpec spec) : spec_(std::move(spec)) {
  pipeline::CheckStageSections(spec_);
  is_homotopy_ = homotopy::IsHomotopySpec(spec_);
}

std::shared_ptr<Problem> Problem::Load(const std::string& path) {
  return WithCore([&] { return std::shared_ptr<Problem>(new Problem(model::ReadPlantSpec(path)), &Problem::Delete); });
}

std::shared_ptr<Problem> Problem::FromYaml(const std::string& text, const std::string& name) {
  return WithCore(
      [&] { return std::shared_ptr<Problem>(new Problem(model::ParsePlantSpec(text, name)), &Problem::Delete); });
}

void Problem::Delete(Problem* problem) {
  if (PyGILState_Check()) {
    WithCore([&] {
      delete problem;
      return 0;
    });
  } else {
    std::lock_guard<std::mutex> lock(CoreMutex());
    delete problem;
  }
}

const pipeline::LoadedPlant& Problem::Plant() const {
  if (is_homotopy_) {
    throw InputError({spec_.file, 0, 0}, "this is a homotopy spec (a 'homotopy' section and no 'controller'): it has no "
                                         "state-feedback design; simulate() runs its scenarios");
  }
  if (!plant_) plant_ = std::make_shared<pipeline::LoadedPlant>(pipeline::LoadPlant(spec_, true));
  return *plant_;
}

const homotopy::HomotopyProblem& Problem::Homotopy() const {
  if (!is_homotopy_) {
    throw InputError({spec_.file, 0, 0}, "not a homotopy spec: it needs a 'homotopy' section and no 'controller' section");
  }
  if (!homotopy_) homotopy_ = std::make_shared<homotopy::HomotopyProblem>(homotopy::LoadHomotopyProblem(spec_));
  return *homotopy_;
}

namespace {

// What check() returns, copied out of the CheckResult (which holds GiNaC expressions and so is
// made and destroyed under the core lock).
struct CheckData {
  nlohmann::json document;
  std::string text;
  bool ok = false, trim_failed = false, is_equilibrium = false, exact = false;
  Eigen::VectorXd x, u, residual;
  double residual_norm = 0;
  Eigen::MatrixXd A, B;
  Eigen::VectorXcd eigenvalues;
  analysis::ControllabilityReport controllability;
  analysis::TrimSummary trim;
};

// The trim's summary (check --json's operating_point.trim), with the other steady states' x and u
// as numpy arrays; None for an explicit operating point.
py::object TrimToPython(const analysis::TrimSummary& trim, const nlohmann::json& document) {
  if (!trim.attempted) return py::none();
  py::dict out = ToPython(document).cast<py::dict>();
  py::list others;
  for (const analysis::SteadyState& s : trim.other_steady_states) {
    py::dict state;
    state["x"] = ToNumpy(s.x);
    state["u"] = ToNumpy(s.u);
    state["stable"] = s.stable;
    state["spectral_abscissa"] = s.spectral_abscissa;
    others.append(state);
  }
  out["other_steady_states"] = others;
  return out;
}

py::dict Check(const Problem& problem) {
  const CheckData data = WithCore([&] {
    const pipeline::CheckResult result = pipeline::CheckPlant(problem.spec());
    const pipeline::LoadedPlant& plant = result.plant;
    return CheckData{pipeline::CheckToJson(result), pipeline::CheckToText(result), result.ok(),
                     result.trim_failed(), plant.point.is_equilibrium, plant.lin.exact, plant.point.x, plant.point.u,
                     plant.point.residual, plant.point.residual_norm, plant.lin.A, plant.lin.B,
                     result.spectrum.Eigenvalues(), result.controllability, plant.point.trim};
  });
  const nlohmann::json& point = data.document["operating_point"];
  py::dict out;
  out["document"] = ToPython(data.document);
  out["text"] = data.text;
  out["ok"] = data.ok;
  out["trim_failed"] = data.trim_failed;
  out["x"] = ToNumpy(data.x);
  out["u"] = ToNumpy(data.u);
  out["residual"] = ToNumpy(data.residual);
  out["residual_norm"] = data.residual_norm;
  out["is_equilibrium"] = data.is_equilibrium;
  // The operating point's findings (issue 17), as keys of their own: whether the spec declares
  // the point an equilibrium, the verdict on it (equilibrium, declared_non_equilibrium,
  // undeclared_non_equilibrium, ...), the warnings and notes check prints, explicit or trim, and
  // the trim's summary (free directions, method, other steady states and their stability).
  out["declared_equilibrium"] = point["declared_equilibrium"].get<bool>();
  out["equilibrium_status"] = point["equilibrium_status"].get<std::string>();
  out["warnings"] = point["warnings"].get<std::vector<std::string>>();
  out["point_kind"] = point["kind"].get<std::string>();
  out["trim"] = point.contains("trim") ? TrimToPython(data.trim, point["trim"]) : py::none();
  out["A"] = ToNumpy(data.A);
  out["B"] = ToNumpy(data.B);
  out["exact"] = data.exact;
  out["eigenvalues"] = ToNumpy(data.eigenvalues);
  out["controllability"] = ControllabilityReportToPython(data.controllability);
  return out;
}

std::vector<std::string> Names(const std::vector<model::Variable>& variables) {
  std::vector<std::string> names;
  for (const auto& v : variables) names.push_back(v.name);
  return names;
}

std::vector<std::string> Units(const std::vector<model::Variable>& variables) {
  std::vector<std::string> units;
  for (const auto& v : variables) units.push_back(v.unit);
  return units;
}

}  // namespace

void BindProblem(py::module_& m) {
  py::class_<Problem, std::shared_ptr<Problem>>(m, "Problem",
                                                "A plant spec, read and checked once (every section, before anything is "
                                                "computed). Build with Problem.load(path) or Problem.from_yaml(text).")
      .def_static("load", &Problem::Load, py::arg("path"), "Reads and checks a spec file (raises InputError).")
      .def_static("from_yaml", &Problem::FromYaml, py::arg("text"), py::arg("name") = "<string>",
                  "Reads and checks a spec from text; `name` stands for the file in error messages.")
      .def_property_readonly("name", [](const Problem& p) { return p.spec().name; })
      .def_property_readonly("title", [](const Problem& p) { return p.spec().title; })
      .def_property_readonly("source", [](const Problem& p) { return p.spec().source; })
      .def_property_readonly("file", [](const Problem& p) { return p.spec().file; })
      .def_property_readonly("sha256", [](const Problem& p) { return p.spec().hash; }, "SHA-256 of the spec's text")
      .def_property_readonly("text", [](const Problem& p) { return p.spec().raw_text; })
      .def_property_readonly("states", [](const Problem& p) { return Names(p.spec().states); })
      .def_property_readonly("state_units", [](const Problem& p) { return Units(p.spec().states); })
      .def_property_readonly("inputs", [](const Problem& p) { return Names(p.spec().inputs); })
      .def_property_readonly("input_units", [](const Problem& p) { return Units(p.spec().inputs); })
      .def_property_readonly("outputs", [](const Problem& p) { return p.spec().output_names; })
      .def_property_readonly("sections", [](const Problem& p) { return p.spec().sections; })
      .def_property_readonly("is_homotopy", &Problem::is_homotopy,
                             "a 'homotopy' section and no 'controller' section (Borisevich & Schullerus)")
      .def("_check", &Check)
      .def("__repr__", [](const Problem& p) { return "<stabilis.Problem " + p.spec().name + " (" + p.spec().file + ")>"; });
}

}  // namespace stabilis::python
