#include "stabilis/report/design_json.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "stabilis/report/json_values.hpp"
#include "stabilis/report/markdown.hpp"

namespace stabilis::report {
namespace {

using nlohmann::json;

json MaskToJson(const design::GainMask& mask) {
  json rows = json::array();
  for (Eigen::Index j = 0; j < mask.rows(); ++j) {
    json row = json::array();
    for (Eigen::Index i = 0; i < mask.cols(); ++i) row.push_back(static_cast<bool>(mask(j, i)));
    rows.push_back(row);
  }
  return rows;
}

json SpectrumToJson(const analysis::Spectrum& spectrum) {
  json modes = json::array();
  for (const auto& mode : spectrum.modes) {
    modes.push_back({{"re", DoubleToJson(mode.eigenvalue.real())},
                     {"im", DoubleToJson(mode.eigenvalue.imag())},
                     {"damping_ratio", DoubleToJson(mode.damping_ratio)},
                     {"time_constant", DoubleToJson(mode.time_constant)},
                     {"natural_frequency", DoubleToJson(mode.natural_frequency)}});
  }
  return {{"modes", modes},
          {"spectral_abscissa", DoubleToJson(spectrum.spectral_abscissa)},
          {"status", analysis::SpectrumInfoToString(spectrum.info)}};
}

// What the embedded controller enforces: command bounds from the inputs' `bounds`, the rate
// limits and sample period from the controller section.
json LimitsToJson(const model::PlantSpec& spec, const design::Design& d) {
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(spec.m(), -inf);
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(spec.m(), inf);
  for (int j = 0; j < spec.m(); ++j) {
    if (spec.inputs[j].bounds) {
      lower(j) = spec.inputs[j].bounds->lower;
      upper(j) = spec.inputs[j].bounds->upper;
    }
  }
  Eigen::VectorXd rate = d.controller.rate_limits.size() == spec.m()
                             ? d.controller.rate_limits
                             : Eigen::VectorXd::Constant(spec.m(), inf);
  return {{"u_min", VectorToJson(lower)},
          {"u_max", VectorToJson(upper)},
          {"rate_limit", VectorToJson(rate)},
          {"sample_period", DoubleToJson(d.controller.sample_period)}};
}

json ControllerToJson(const design::Design& d) {
  json c = {{"structure", design::StructureKindToString(d.controller.structure)},
            {"mode", design::DesignModeToString(d.controller.mode)},
            {"mask", MaskToJson(d.mask)},
            {"K", MatrixToJson(d.K)},
            {"accepted", d.accepted},
            {"message", d.message}};
  if (!d.mask_rule.empty()) c["mask_rule"] = d.mask_rule;
  if (d.controller.mode == design::DesignMode::kEigenvalues) {
    c["requested_eigenvalues"] = ComplexVectorToJson(d.controller.eigenvalues);
  }
  if (d.placement) {
    const auto& p = *d.placement;
    c["placement"] = {{"method", p.path == design::PlacementPath::kSchur ? "Schur-method placement (Varga 1981)"
                                                                          : "robust full-K placement"},
                      {"path", design::ToString(p.path)},
                      {"achieved", ComplexVectorToJson(p.achieved)},
                      {"max_relative_pole_error", DoubleToJson(p.max_relative_pole_error)},
                      {"eigenvector_condition", DoubleToJson(p.eigenvector_condition)},
                      {"abs_det_X", DoubleToJson(p.abs_det_X)},
                      {"iterations", p.iterations},
                      {"converged", p.converged},
                      {"message", p.message}};
    if (p.path == design::PlacementPath::kSchur) c["placement"]["fallback_reason"] = p.fallback_reason;
    if (!p.repeated_poles.empty()) {
      nlohmann::json repeated = nlohmann::json::array();
      for (const auto& r : p.repeated_poles) {
        repeated.push_back({{"pole", {DoubleToJson(r.pole.real()), DoubleToJson(r.pole.imag())}},
                            {"algebraic_multiplicity", r.algebraic_multiplicity},
                            {"geometric_multiplicity", r.geometric_multiplicity},
                            {"jordan_block_sizes", r.jordan_block_sizes}});
      }
      c["placement"]["repeated_poles"] = repeated;
      c["placement"]["defective"] = p.defective;
      c["placement"]["jordan_rank_tolerance"] = DoubleToJson(p.jordan_rank_tolerance);
    }
    c["placement"]["char_poly_relative_error"] = DoubleToJson(p.char_poly_relative_error);
  }
  if (d.structured) {
    const auto& s = *d.structured;
    c["structured_placement"] = {{"method", "Ceres least squares over the free entries, multistart"},
                                 {"achieved", ComplexVectorToJson(s.achieved)},
                                 {"max_relative_pole_error", DoubleToJson(s.max_relative_pole_error)},
                                 {"residual_norm", DoubleToJson(s.residual_norm)},
                                 {"residual_max", DoubleToJson(s.residual_max)},
                                 {"reachable", s.reachable},
                                 {"starts_used", s.starts_used},
                                 {"iterations", s.iterations},
                                 {"message", s.message}};
  }
  if (d.pick) {
    const auto& p = *d.pick;
    c["pick"] = {{"objective", design::PickObjectiveToString(p.objective)},
                 {"optimizer", p.optimizer},
                 {"evaluations", p.evaluations},
                 {"objective_before", DoubleToJson(p.objective_before)},
                 {"objective_after", DoubleToJson(p.objective_after)},
                 {"abscissa_before", DoubleToJson(p.abscissa_before)},
                 {"abscissa_after", DoubleToJson(p.abscissa_after)},
                 {"bounds_respected", p.bounds_respected},
                 {"improved", p.improved},
                 {"message", p.message}};
  }
  return c;
}

// 1-based byte offset of the first character of the number that makes json::parse(text) throw
// out_of_range (406, a number that overflows a double).
size_t NumberOverflowOffset(const std::string& text) {
  struct Locator : nlohmann::json_sax<json> {
    size_t offset = 0;
    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override { return true; }
    bool key(string_t&) override { return true; }
    bool end_object() override { return true; }
    bool start_array(std::size_t) override { return true; }
    bool end_array() override { return true; }
    bool parse_error(std::size_t position, const std::string& token,
                     const nlohmann::detail::exception&) override {
      offset = position >= token.size() ? position - token.size() + 1 : 1;
      return false;
    }
  } locator;
  json::sax_parse(text, &locator);
  return locator.offset;
}

std::vector<double> DoublesFromJson(const json& v) {
  const Eigen::VectorXd x = VectorFromJson(v);
  return std::vector<double>(x.data(), x.data() + x.size());
}

// The verifier's view of the document (certify::verify::DesignClaim); the common fields were
// read into `d` already.
void ReadClaim(const json& doc, const std::string& path, DesignDocument* d) {
  certify::verify::DesignClaim& claim = d->claim;
  const Eigen::Index n = static_cast<Eigen::Index>(d->states.size());
  const Eigen::Index m = static_cast<Eigen::Index>(d->inputs.size());
  claim.source = path;
  claim.spec_sha256 = d->spec_sha256;
  claim.states = d->states;
  claim.inputs = d->inputs;
  claim.x_star = d->x_star;
  claim.u_star = d->u_star;
  claim.A = d->A;
  claim.B = d->B;
  claim.K = d->K;
  claim.A_C = d->A_C;
  const json& op = doc["operating_point"];
  if (op.contains("residual")) {
    claim.residual = VectorFromJson(op["residual"]);
    if (claim.residual->size() != n) BadField(path, "operating_point.residual", "needs one entry per state");
  }
  const json& controller = doc["controller"];
  claim.structure = controller.value("structure", std::string());
  claim.mode = controller.value("mode", std::string());
  if (controller.contains("mask")) {
    for (const json& row : controller["mask"]) claim.mask.push_back(row.get<std::vector<bool>>());
  }
  claim.has_limits = doc.contains("limits");
  claim.u_min = d->u_min;
  claim.u_max = d->u_max;
  claim.rate_limit = d->rate_limit;
  claim.sample_period = d->sample_period;
  if (doc.contains("uncertainty")) {
    const json& u = doc["uncertainty"];
    claim.has_uncertainty = true;
    claim.input_norm = DoubleFromJson(RequiredField(u, "input_norm", path, "uncertainty."));
    claim.state_norm = DoubleFromJson(RequiredField(u, "state_norm", path, "uncertainty."));
    claim.input = DoublesFromJson(RequiredField(u, "input", path, "uncertainty."));
    claim.state = DoublesFromJson(RequiredField(u, "state", path, "uncertainty."));
    if (!claim.input.empty() && claim.input.size() != static_cast<std::size_t>(m)) {
      BadField(path, "uncertainty.input", "needs one entry per input, or none");
    }
    if (!claim.state.empty() && claim.state.size() != static_cast<std::size_t>(n)) {
      BadField(path, "uncertainty.state", "needs one entry per state, or none");
    }
  }
  if (doc.contains("sampled_certificate")) {
    const json& sc = doc["sampled_certificate"];
    const std::string p = "sampled_certificate.", pr = "sampled_certificate.region.";
    certify::verify::ClaimedSampledCertificate& s = claim.sampled.emplace();
    s.status = RequiredField(sc, "status", path, p).get<std::string>();
    s.certified = RequiredField(sc, "certified", path, p).get<bool>();
    s.sample_period = DoubleFromJson(RequiredField(sc, "sample_period", path, p));
    s.psi = DoubleFromJson(RequiredField(sc, "psi", path, p));
    s.R = MatrixFromJson(RequiredField(sc, "R", path, p));
    if (s.R.size() > 0 && (s.R.rows() != n || s.R.cols() != n)) BadField(path, p + "R", "must be n×n");
    s.lambda_min_R = DoubleFromJson(RequiredField(sc, "lambda_min_R", path, p));
    s.lambda_max_R = DoubleFromJson(RequiredField(sc, "lambda_max_R", path, p));
    s.mu = DoubleFromJson(RequiredField(sc, "mu", path, p));
    s.contraction = DoubleFromJson(RequiredField(sc, "contraction", path, p));
    s.log_norm = DoubleFromJson(RequiredField(sc, "log_norm", path, p));
    s.hold_gain = DoubleFromJson(RequiredField(sc, "hold_gain", path, p));
    s.zeta_bar = DoubleFromJson(RequiredField(sc, "zeta_bar", path, p));
    s.excursion = DoublesFromJson(RequiredField(sc, "excursion", path, p));
    const json& region = RequiredField(sc, "region", path, p);
    s.c = DoubleFromJson(RequiredField(region, "c", path, pr));
    s.radius = DoubleFromJson(RequiredField(region, "radius", path, pr));
    s.chain = DoublesFromJson(RequiredField(region, "chain", path, pr));
    for (const json& r : RequiredField(region, "excursions", path, pr)) s.chain_excursion.push_back(DoublesFromJson(r));
    s.attracting_c = DoubleFromJson(RequiredField(region, "attracting_c", path, pr));
    s.ultimate_c = DoubleFromJson(RequiredField(region, "ultimate_c", path, pr));
    s.finite_time = DoubleFromJson(RequiredField(region, "finite_time", path, pr));
    s.final_box = DoublesFromJson(RequiredField(region, "final_box", path, pr));
  }
  if (!d->has_certificate) return;
  const json& c = doc["certificate"];
  const json& region = RequiredField(c, "region", path, "certificate.");
  certify::verify::ClaimedCertificate& cert = claim.certificate.emplace();
  cert.status = RequiredField(c, "status", path, "certificate.").get<std::string>();
  cert.certified = d->certified;
  cert.psi = d->psi;
  cert.R = d->R;
  cert.lambda_min_R = d->lambda_min_R;
  cert.lambda_max_R = d->lambda_max_R;
  cert.mu = d->mu;
  cert.phi = d->phi;
  cert.eta = d->eta;
  cert.eps = d->eps;
  cert.delta_bar = d->delta_bar;
  cert.eta_form = RequiredField(c, "eta_form", path, "certificate.").get<std::string>();
  cert.bound = d->bound;
  const std::string r = "certificate.region.";
  cert.c = d->region_c;
  cert.radius = DoubleFromJson(RequiredField(region, "radius", path, r));
  cert.ultimate_c = DoubleFromJson(RequiredField(region, "ultimate_c", path, r));
  cert.attracting_c = DoubleFromJson(RequiredField(region, "attracting_c", path, r));
  cert.c_proof = DoubleFromJson(RequiredField(region, "c_proof", path, r));
  if (region.contains("chain")) cert.chain = DoublesFromJson(region["chain"]);
  auto optional = [&](const char* key, std::optional<double>* out) {
    if (region.contains(key)) *out = DoubleFromJson(region[key]);
  };
  optional("finite_time", &cert.finite_time);
  optional("stay_radius", &cert.stay_radius);
  optional("final_radius", &cert.final_radius);
  optional("attracting_delta_bar", &cert.attracting_delta_bar);
  optional("eps_attracting", &cert.eps_attracting);
  if (region.contains("final_box")) {
    cert.final_box = DoublesFromJson(region["final_box"]);
    if (cert.final_box.size() != static_cast<std::size_t>(n)) BadField(path, r + "final_box", "needs one entry per state");
  }
}

}  // namespace

json SampledCertificateToJson(const certify::SampledCertificate& s) {
  json chain = json::array(), excursions = json::array();
  for (double level : s.chain) chain.push_back(DoubleToJson(level));
  for (const Eigen::VectorXd& r : s.chain_excursion) excursions.push_back(VectorToJson(r));
  const Eigen::VectorXd none;
  return {{"status", certify::SampledStatusToString(s.status)},
          {"certified", s.certified},
          {"sample_period", DoubleToJson(s.sample_period)},
          {"psi", DoubleToJson(s.psi)},
          {"psi_max", DoubleToJson(s.psi_max)},
          {"spectral_radius", DoubleToJson(s.spectral_radius)},
          {"R", MatrixToJson(s.R)},
          {"lambda_min_R", DoubleToJson(s.lambda_min_R)},
          {"lambda_max_R", DoubleToJson(s.lambda_max_R)},
          {"mu", DoubleToJson(s.mu)},
          {"contraction", DoubleToJson(s.contraction)},
          {"log_norm", DoubleToJson(s.log_norm)},
          {"hold_gain", DoubleToJson(s.hold_gain)},
          {"zeta_bar", DoubleToJson(s.zeta_bar)},
          {"excursion", VectorToJson(s.excursion.size() > 0 ? s.excursion : none)},
          {"region",
           {{"c", DoubleToJson(s.region_c)},
            {"radius", DoubleToJson(s.radius)},
            {"chain", chain},
            {"excursions", excursions},
            {"attracting_c", DoubleToJson(s.attracting_c)},
            {"ultimate_c", DoubleToJson(s.ultimate_c)},
            {"finite_time", DoubleToJson(s.finite_time)},
            {"final_box", VectorToJson(s.final_box)}}},
          {"largest_sample_period", DoubleToJson(s.largest_sample_period)},
          {"message", s.message},
          {"verification", s.verification}};
}

json CertificateToJson(const certify::Certificate& c) {
  json chain = json::array();
  for (double level : c.chain) chain.push_back(DoubleToJson(level));
  json region = {{"c", DoubleToJson(c.region_c)},
                 {"radius", DoubleToJson(c.region_radius)},
                 {"ultimate_c", DoubleToJson(c.ultimate_c)},
                 {"attracting_c", DoubleToJson(c.attracting_c)},
                 {"c_proof", DoubleToJson(c.region_c_proof)},
                 {"c_estimate", DoubleToJson(c.region_c_estimate)}};
  if (c.min_eta_ratio > 0) {  // no region: how far the best scanned level missed
    region["min_eta_ratio"] = DoubleToJson(c.min_eta_ratio);
    region["min_eta_ratio_c"] = DoubleToJson(c.min_eta_ratio_c);
  }
  if (c.region_c > 0 && std::isfinite(c.region_c)) {
    region["chain"] = chain;
    region["finite_time"] = DoubleToJson(c.finite_time);
    region["stay_radius"] = DoubleToJson(c.stay_radius);
    region["final_radius"] = DoubleToJson(c.final_radius);
    region["final_box"] = VectorToJson(c.final_box);
    region["attracting_delta_bar"] = DoubleToJson(c.attracting_delta_bar);
    region["eps_attracting"] = DoubleToJson(c.eps_attracting);
  }
  json out = {{"status", certify::CertificateStatusToString(c.status)},
              {"certified", c.certified},
              {"psi", DoubleToJson(c.psi)},
              {"psi_max", DoubleToJson(c.psi_max)},
              {"R", MatrixToJson(c.R)},
              {"S", MatrixToJson(c.S)},
              {"lambda_min_R", DoubleToJson(c.lambda_min_R)},
              {"lambda_max_R", DoubleToJson(c.lambda_max_R)},
              {"mu", DoubleToJson(c.mu)},
              {"phi", DoubleToJson(c.phi)},
              {"eta", DoubleToJson(c.eta)},
              {"eps", DoubleToJson(c.eps)},
              {"eta_form", certify::EtaFormToString(c.eta_form)},
              {"delta_bar", DoubleToJson(c.delta_bar)},
              {"region", region},
              {"bound", certify::CertificateBoundToString(c.bound)},
              {"lyapunov_residual", DoubleToJson(c.lyapunov_residual)},
              {"proof", c.proof},
              {"message", c.message},
              {"claim", "for the continuous law u = u* - K (x - x*) and the spec's disturbances: e(0) in Omega_c = "
                        "{e'Re <= c} stays in Omega_c, ||e(t)||^2 <= mu*exp(-phi*t)*||e(0)||^2 + eps, and e(t) is "
                        "in Omega_attracting_c for t >= finite_time"}};
  if (!c.verification.empty()) out["verification"] = c.verification;
  return out;
}

json BuildDesignDocument(const DesignDocumentInput& in) {
  const auto& spec = *in.spec;
  const auto& op = *in.point;
  const auto& lin = *in.linearization;
  const auto& d = *in.design;
  json doc;
  doc["schema"] = kDesignSchema;
  doc["schema_version"] = kDesignSchemaVersion;
  doc["generator"] = GeneratorToJson(in.command);
  doc["spec"] = {{"file", spec.file}, {"name", spec.name}, {"title", spec.title}, {"sha256", spec.hash}};
  doc["plant"] = {{"states", in.model->state_names()}, {"inputs", in.model->input_names()}};
  doc["operating_point"] = {{"x", VectorToJson(op.x)},
                            {"u", VectorToJson(op.u)},
                            {"residual", VectorToJson(op.residual)},
                            {"is_equilibrium", op.is_equilibrium}};
  doc["linearization"] = {{"A", MatrixToJson(lin.A)}, {"B", MatrixToJson(lin.B)}, {"exact", lin.exact}};
  doc["controller"] = ControllerToJson(d);
  if (const certify::CertifiedPickResult* r = in.certified_pick) {
    doc["controller"]["certified_pick"] = {{"objective", in.certified_objective},
                                           {"optimizer", r->optimizer},
                                           {"evaluations", r->evaluations},
                                           {"objective_before", DoubleToJson(r->objective_before)},
                                           {"objective_after", DoubleToJson(r->objective_after)},
                                           {"improved", r->improved},
                                           {"psi", DoubleToJson(r->psi)},
                                           {"message", r->message}};
  }
  doc["closed_loop"] = {{"A_C", MatrixToJson(d.A_C)}, {"spectrum", SpectrumToJson(d.spectrum)}};
  doc["limits"] = LimitsToJson(spec, d);
  const model::UncertaintySpec& u = spec.uncertainty;
  doc["uncertainty"] = {{"input_norm", DoubleToJson(u.input_norm)},
                        {"state_norm", DoubleToJson(u.state_norm)},
                        {"input", VectorToJson(Eigen::Map<const Eigen::VectorXd>(u.input_components.data(),
                                                                                 static_cast<Eigen::Index>(u.input_components.size())))},
                        {"state", VectorToJson(Eigen::Map<const Eigen::VectorXd>(u.state_components.data(),
                                                                                 static_cast<Eigen::Index>(u.state_components.size())))}};
  if (in.certificate) doc["certificate"] = CertificateToJson(*in.certificate);
  if (in.sampled) doc["sampled_certificate"] = SampledCertificateToJson(*in.sampled);
  if (!in.warnings.empty()) doc["warnings"] = in.warnings;
  return doc;
}

DesignDocument ParseDesignDocument(const std::string& text, const std::string& path) {
  DesignDocument d;
  // nlohmann reports a byte offset: turn it into line:column.
  auto at = [&](size_t byte) -> SourcePosition {
    size_t line = 1, column = 1;
    for (size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    return {path, static_cast<int>(line), static_cast<int>(column)};
  };
  try {
    d.raw = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(at(e.byte), std::string("JSON syntax: ") + e.what());
  } catch (const json::out_of_range& e) {
    // A number too large for a double (1e999): the exception has no position, the SAX
    // interface has (found by fuzzing).
    throw InputError(at(NumberOverflowOffset(text)), std::string("JSON number: ") + e.what());
  }
  const json& doc = d.raw;
  try {
    if (!doc.is_object() || doc.value("schema", std::string()) != kDesignSchema) {
      BadField(path, "schema", "this is not a Stabilis design document");
    }
    // Read as a JSON number, not with value<int>(): converting 1e300 to int is undefined
    // behaviour (see tools/fuzz/RESULTS.md).
    const auto version = doc.find("schema_version");
    if (version == doc.end() || !version->is_number() ||
        version->get<double>() != kDesignSchemaVersion) {
      BadField(path, "schema_version", "unsupported version (this Stabilis reads 1)");
    }
    const json& spec = RequiredField(doc, "spec", path, "");
    d.spec_file = RequiredField(spec, "file", path, "spec.").get<std::string>();
    d.spec_name = RequiredField(spec, "name", path, "spec.").get<std::string>();
    d.spec_sha256 = RequiredField(spec, "sha256", path, "spec.").get<std::string>();
    const json& plant = RequiredField(doc, "plant", path, "");
    d.states = RequiredField(plant, "states", path, "plant.").get<std::vector<std::string>>();
    d.inputs = RequiredField(plant, "inputs", path, "plant.").get<std::vector<std::string>>();
    const json& op = RequiredField(doc, "operating_point", path, "");
    d.x_star = VectorFromJson(RequiredField(op, "x", path, "operating_point."));
    d.u_star = VectorFromJson(RequiredField(op, "u", path, "operating_point."));
    const json& lin = RequiredField(doc, "linearization", path, "");
    d.A = MatrixFromJson(RequiredField(lin, "A", path, "linearization."));
    d.B = MatrixFromJson(RequiredField(lin, "B", path, "linearization."));
    const json& controller = RequiredField(doc, "controller", path, "");
    d.K = MatrixFromJson(RequiredField(controller, "K", path, "controller."));
    if (controller.contains("accepted")) d.accepted = controller["accepted"].get<bool>();
    if (controller.contains("message")) d.controller_message = controller["message"].get<std::string>();
    d.A_C = MatrixFromJson(RequiredField(RequiredField(doc, "closed_loop", path, ""), "A_C", path, "closed_loop."));
    const Eigen::Index n = static_cast<Eigen::Index>(d.states.size());
    const Eigen::Index m = static_cast<Eigen::Index>(d.inputs.size());
    if (d.x_star.size() != n || d.u_star.size() != m || d.A.rows() != n || d.A.cols() != n ||
        d.B.rows() != n || d.B.cols() != m || d.K.rows() != m || d.K.cols() != n ||
        d.A_C.rows() != n || d.A_C.cols() != n) {
      BadField(path, "plant", "matrix sizes do not match the numbers of states and inputs");
    }
    const double inf = std::numeric_limits<double>::infinity();
    d.u_min = Eigen::VectorXd::Constant(m, -inf);
    d.u_max = Eigen::VectorXd::Constant(m, inf);
    d.rate_limit = Eigen::VectorXd::Constant(m, inf);
    if (doc.contains("limits")) {
      const json& l = doc["limits"];
      d.u_min = VectorFromJson(RequiredField(l, "u_min", path, "limits."));
      d.u_max = VectorFromJson(RequiredField(l, "u_max", path, "limits."));
      d.rate_limit = VectorFromJson(RequiredField(l, "rate_limit", path, "limits."));
      d.sample_period = DoubleFromJson(RequiredField(l, "sample_period", path, "limits."));
      if (d.u_min.size() != m || d.u_max.size() != m || d.rate_limit.size() != m) {
        BadField(path, "limits", "needs one entry per input in u_min, u_max and rate_limit");
      }
      for (Eigen::Index j = 0; j < m; ++j) {
        if (!(d.u_min(j) <= d.u_max(j))) BadField(path, "limits", "u_min must not exceed u_max");
        if (!(d.rate_limit(j) > 0)) BadField(path, "limits.rate_limit", "rate limits must be > 0");
      }
      if (!(d.sample_period >= 0) || !std::isfinite(d.sample_period)) {
        BadField(path, "limits.sample_period", "must be a finite number >= 0");
      }
    }
    if (doc.contains("certificate")) {
      const json& c = doc["certificate"];
      d.has_certificate = true;
      d.psi = DoubleFromJson(RequiredField(c, "psi", path, "certificate."));
      d.R = MatrixFromJson(RequiredField(c, "R", path, "certificate."));
      d.S = MatrixFromJson(RequiredField(c, "S", path, "certificate."));
      d.lambda_min_R = DoubleFromJson(RequiredField(c, "lambda_min_R", path, "certificate."));
      d.lambda_max_R = DoubleFromJson(RequiredField(c, "lambda_max_R", path, "certificate."));
      d.mu = DoubleFromJson(RequiredField(c, "mu", path, "certificate."));
      d.phi = DoubleFromJson(RequiredField(c, "phi", path, "certificate."));
      d.eta = DoubleFromJson(RequiredField(c, "eta", path, "certificate."));
      d.eps = DoubleFromJson(RequiredField(c, "eps", path, "certificate."));
      d.delta_bar = DoubleFromJson(RequiredField(c, "delta_bar", path, "certificate."));
      const json& region = RequiredField(c, "region", path, "certificate.");
      d.region_c = DoubleFromJson(RequiredField(region, "c", path, "certificate.region."));
      // Written for no_region only (and absent from documents written before them).
      if (region.contains("min_eta_ratio")) d.min_eta_ratio = DoubleFromJson(region["min_eta_ratio"]);
      if (region.contains("min_eta_ratio_c")) d.min_eta_ratio_c = DoubleFromJson(region["min_eta_ratio_c"]);
      d.bound = RequiredField(c, "bound", path, "certificate.").get<std::string>();
      d.certified = RequiredField(c, "certified", path, "certificate.").get<bool>();
      // A certificate without a solution (no_solution, numerical_failure) stores no R.
      const bool no_r = d.R.size() == 0 && !d.certified;
      if (!no_r && (d.R.rows() != n || d.R.cols() != n)) BadField(path, "certificate.R", "must be n×n");
    }
    ReadClaim(doc, path, &d);
  } catch (const json::exception& e) {
    throw InputError({path, 0, 0}, std::string("design.json has a field of the wrong type: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError({path, 0, 0}, std::string("design.json: ") + e.what());
  }
  return d;
}

DesignDocument ReadDesignDocument(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0, 0}, "cannot read the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseDesignDocument(buffer.str(), path);
}

}  // namespace stabilis::report
