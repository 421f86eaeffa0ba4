// stabilis.Design and the stages that make or read one: design (`stabilis design`), verify
// (`stabilis verify`: the independent verifier, which trusts nothing but the spec and K), tune
// (`stabilis tune`) and export (`stabilis export`). A Design is design.json's text exactly as the
// CLI writes it, so a design made here verifies, simulates and exports like one from the CLI.
#include <pybind11/stl.h>

#include <fstream>
#include <sstream>

#include "bindings.hpp"
#include "convert.hpp"
#include "problem.hpp"
#include "stabilis/certify/psi_tuning.hpp"
#include "stabilis/homotopy/outer_loop_certificate.hpp"
#include "stabilis/model/sha256.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/pipeline/tune_stage.hpp"
#include "stabilis/pipeline/verify_stage.hpp"
#include "stabilis/report/export.hpp"
#include "stabilis/report/homotopy_design_json.hpp"

namespace stabilis::python {

std::shared_ptr<Design> Design::FromText(std::string text, std::string name, std::vector<std::string> warnings) {
  auto design = std::make_shared<Design>();
  // Parsed once: the homotopy schema is told apart on the tree, and the state-feedback artifact
  // read from it.
  nlohmann::json document = report::ParseJsonDocument(text, name);
  if (!document.is_object()) throw InputError({name, 0, 0}, "not a JSON design document");
  design->homotopy = document.value("schema", "") == report::kHomotopyDesignSchema;
  if (!design->homotopy) {
    design->parsed = std::make_shared<report::DesignArtifact>(report::DesignArtifactFromJson(document, name));
  }
  design->document = std::move(document);
  design->text = std::move(text);
  design->name = std::move(name);
  design->warnings = std::move(warnings);
  return design;
}

namespace {

std::string DocumentText(const nlohmann::json& document) { return document.dump(1) + "\n"; }

const report::DesignArtifact& Parsed(const Design& d) {
  if (!d.parsed) throw py::value_error("a homotopy design has no state-feedback gain K (see .document['controller'])");
  return *d.parsed;
}

std::shared_ptr<Design> ComputeDesign(const Problem& problem, double psi, bool allow_approximate, bool certificate) {
  struct Made {
    nlohmann::json document;
    std::vector<std::string> warnings;
  };
  const Made made = WithCore([&] {
    if (problem.is_homotopy()) {
      const homotopy::HomotopyProblem& h = problem.Homotopy();
      const homotopy::OuterLoopCertificate outer = homotopy::CertifyOuterLoop(h, psi);
      return Made{report::HomotopyDesignToJson(h, outer, nullptr, "stabilis (python) design"), {}};
    }
    pipeline::DesignRequest request{psi, allow_approximate, certificate, "stabilis (python) design"};
    pipeline::DesignOutcome outcome = pipeline::ComputeDesign(problem.Plant(), request);
    return Made{report::DesignArtifactToJson(outcome.artifact), std::move(outcome.warnings)};
  });
  return Design::FromText(DocumentText(made.document), "<design of " + problem.spec().name + ">", made.warnings);
}

nlohmann::json Verify(const Design& design, const Problem& problem, const std::string& method) {
  using Choice = certify::verify::VerifyOptions::MethodChoice;
  certify::verify::VerifyOptions options;
  if (method == "exact") options.method = Choice::kExact;
  else if (method == "rigorous") options.method = Choice::kRigorous;
  else if (method != "auto") throw py::value_error("method must be 'auto', 'exact' or 'rigorous', got '" + method + "'");
  return WithCore([&] {
    const pipeline::VerifyStageResult result = pipeline::VerifyDesignText(problem.spec(), design.text, design.name, options);
    return pipeline::VerifyStageResultToJson(result);
  });
}

std::shared_ptr<Design> Tune(const Problem& problem, const std::string& param, const std::string& objective) {
  if (param != "psi" && param != "eigenvalues" && param != "region") {
    throw py::value_error("param must be 'psi', 'region' or 'eigenvalues' (tune_alpha() tunes a homotopy problem's "
                          "alpha), got '" + param + "'");
  }
  pipeline::TuneRequest request;
  request.parameter = param == "psi"      ? pipeline::TuneParameter::kPsi
                      : param == "region" ? pipeline::TuneParameter::kRegion
                                          : pipeline::TuneParameter::kEigenvalues;
  if (!certify::StringToPsiObjective(objective, &request.objective)) {
    throw py::value_error("objective must be 'min_eps' or 'max_region', got '" + objective + "'");
  }
  request.command = "stabilis (python) tune";
  const nlohmann::json document =
      WithCore([&] { return report::DesignArtifactToJson(pipeline::TuneDesign(problem.Plant(), request).artifact); });
  return Design::FromText(DocumentText(document), "<tuned design of " + problem.spec().name + ">");
}

py::dict TuneSamplePeriod(const Problem& problem, int points) {
  if (points < 3) throw py::value_error("points must be >= 3, got " + std::to_string(points));
  const nlohmann::json document = WithCore([&] {
    return pipeline::TuneSamplePeriod(problem.Plant(), {points, "stabilis (python) tune_sample_period", {}}).document;
  });
  return ToPython(document);
}

py::dict TuneAlpha(const Problem& problem, double alpha_min, double alpha_max, int points) {
  const nlohmann::json document = WithCore([&] {
    return pipeline::TuneHomotopyAlpha(problem.Homotopy(), {alpha_min, alpha_max, points, "stabilis (python) tune_alpha", {}})
        .document;
  });
  return ToPython(document);
}

std::string Export(const Design& design, const std::string& format_text) {
  report::ExportFormat format;
  if (!report::StringToExportFormat(format_text, &format)) {
    throw py::value_error("format must be 'c-header', 'cpp-header' or 'json', got '" + format_text + "'");
  }
  const report::DesignArtifact& doc = Parsed(design);
  const report::ExportInput input{&doc, model::Sha256Hex(design.text), "stabilis (python) export"};
  return report::ExportDesign(input, format);
}

}  // namespace

void BindDesign(py::module_& m) {
  py::class_<Design, std::shared_ptr<Design>>(
      m, "Design", "design.json as `stabilis design` writes it: gains, closed loop and certificate.")
      .def_static(
          "load",
          [](const std::string& path) {
            std::ifstream in(path, std::ios::binary);
            if (!in) throw InputError({path, 0, 0}, "cannot read the file");
            std::stringstream bytes;
            bytes << in.rdbuf();
            return Design::FromText(bytes.str(), path);
          },
          py::arg("path"))
      .def_static("from_json", &Design::FromText, py::arg("text"), py::arg("name") = "<string>",
                  py::arg("warnings") = std::vector<std::string>{})
      .def_readonly("text", &Design::text, "design.json's text")
      .def_readonly("name", &Design::name)
      .def_readonly("is_homotopy", &Design::homotopy)
      .def_readonly("warnings", &Design::warnings)
      .def_property_readonly("document", [](const Design& d) { return ToPython(d.document); })
      // Read off the stored document: converting all of it (R, S, per-state tables) for one field
      // would be work done on every access.
      .def_property_readonly("accepted",
                             [](const Design& d) {
                               const auto& c = d.document.value("controller", nlohmann::json::object());
                               return c.value("accepted", true);
                             })
      .def_property_readonly("certified",
                             [](const Design& d) {
                               const auto& c = d.document.value("certificate", nlohmann::json::object());
                               return c.is_object() && c.value("certified", false);
                             })
      .def_property_readonly(
          "sampled_certificate",
          [](const Design& d) -> py::object {
            const auto it = d.document.find("sampled_certificate");
            if (it == d.document.end() || it->is_null()) return py::none();
            return ToPython(*it);
          },
          "design.json's sampled_certificate section (the zero-order-hold loop at controller.sample_period, issue "
          "22) as a dict, or None when the controller is continuous")
      .def_property_readonly("_certificate_section",
                             [](const Design& d) -> py::object {
                               const auto it = d.document.find("certificate");
                               if (it == d.document.end() || it->is_null()) return py::none();
                               return ToPython(*it);
                             })
      .def_property_readonly(
          "eigenvalues",
          [](const Design& d) {
            Parsed(d);  // a homotopy design has no closed-loop matrix
            const auto& modes = d.document.at("closed_loop").at("spectrum").at("modes");
            Eigen::VectorXcd out(static_cast<Eigen::Index>(modes.size()));
            for (size_t k = 0; k < modes.size(); ++k)
              out(static_cast<Eigen::Index>(k)) = {modes[k].at("re").get<double>(), modes[k].at("im").get<double>()};
            return ToNumpy(out);
          },
          "closed-loop eigenvalues (most damped first)")
      .def_property_readonly("K", [](const Design& d) { return ToNumpy(Parsed(d).controller.K); }, "m x n, u = u* - K (x - x*)")
      .def_property_readonly("A", [](const Design& d) { return ToNumpy(Parsed(d).A); })
      .def_property_readonly("B", [](const Design& d) { return ToNumpy(Parsed(d).B); })
      .def_property_readonly("A_C", [](const Design& d) { return ToNumpy(Parsed(d).A_C); }, "A - B K")
      .def_property_readonly("x_star", [](const Design& d) { return ToNumpy(Parsed(d).x_star); })
      .def_property_readonly("u_star", [](const Design& d) { return ToNumpy(Parsed(d).u_star); })
      .def_property_readonly(
          "R",
          [](const Design& d) {
            const report::DesignArtifact& a = Parsed(d);
            return ToNumpy(a.certificate ? a.certificate->R : Eigen::MatrixXd());
          },
          "the certificate's R (empty without one)")
      .def_property_readonly("S", [](const Design& d) {
        const report::DesignArtifact& a = Parsed(d);
        return ToNumpy(a.certificate ? a.certificate->S : Eigen::MatrixXd());
      });
  m.def("_design", &ComputeDesign, py::arg("problem"), py::arg("psi") = 0.0, py::arg("allow_approximate") = false,
        py::arg("certificate") = true);
  m.def(
      "_verify", [](const Design& d, const Problem& p, const std::string& method) { return ToPython(Verify(d, p, method)); },
      py::arg("design"), py::arg("problem"), py::arg("method") = "auto");
  m.def("_tune", &Tune, py::arg("problem"), py::arg("param") = "psi", py::arg("objective") = "min_eps");
  m.def("_tune_sample_period", &TuneSamplePeriod, py::arg("problem"), py::arg("points") = 16);
  m.def("_tune_alpha", &TuneAlpha, py::arg("problem"), py::arg("alpha_min") = 0.0, py::arg("alpha_max") = 0.0,
        py::arg("points") = 13);
  m.def("_export", &Export, py::arg("design"), py::arg("format") = "c-header");
}

}  // namespace stabilis::python
