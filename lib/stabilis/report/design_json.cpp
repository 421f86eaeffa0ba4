#include "stabilis/report/design_json.hpp"

#include "stabilis/certify/decrease_region.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "stabilis/report/json_values.hpp"
#include "stabilis/report/markdown.hpp"

namespace stabilis::report {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The entries of v, as the verifier's claim and the spec's uncertainty hold them.
std::vector<double> StdVector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

// ---- small readers: a field's value, or its default when the document has none --------------

// The reading context: the document's path and the JSON path of the object being read.
struct FieldReader {
  const json& object;
  const std::string& path;
  std::string where;  // "certificate.region."

  const json& Required(const std::string& key) const { return RequiredField(object, key, path, where); }
  bool Has(const std::string& key) const { return object.is_object() && object.contains(key); }
  FieldReader Section(const std::string& key) const { return {Required(key), path, where + key + "."}; }

  double Double(const std::string& key) const { return DoubleFromJson(Required(key)); }
  double Double(const std::string& key, double fallback) const { return Has(key) ? Double(key) : fallback; }
  std::string String(const std::string& key) const { return Required(key).get<std::string>(); }
  std::string String(const std::string& key, const std::string& fallback) const {
    return Has(key) ? String(key) : fallback;
  }
  bool Bool(const std::string& key) const { return Required(key).get<bool>(); }
  bool Bool(const std::string& key, bool fallback) const { return Has(key) ? Bool(key) : fallback; }
  int Int(const std::string& key, int fallback) const {
    if (!Has(key)) return fallback;
    // Read as a number first: converting 1e300 to int is undefined behaviour.
    const double v = Required(key).get<double>();
    if (!(std::abs(v) <= 2147483647.0) || v != std::floor(v)) BadField(path, where + key, "must be an integer");
    return static_cast<int>(v);
  }
  Eigen::VectorXd Vector(const std::string& key) const { return VectorFromJson(Required(key)); }
  Eigen::MatrixXd Matrix(const std::string& key) const { return MatrixFromJson(Required(key)); }
  std::vector<double> Doubles(const std::string& key) const { return StdVector(Vector(key)); }
  // An enum by its StringToX parser.
  template <typename Enum>
  Enum Choice(const std::string& key, bool (*parse)(const std::string&, Enum*)) const {
    Enum value{};
    if (!parse(String(key), &value)) BadField(path, where + key, "unknown value '" + String(key) + "'");
    return value;
  }
};

json DoublesToJson(const std::vector<double>& values) {
  json out = json::array();
  for (double v : values) out.push_back(DoubleToJson(v));
  return out;
}

json ComplexToJson(std::complex<double> z) { return {DoubleToJson(z.real()), DoubleToJson(z.imag())}; }

// ---- controller ----------------------------------------------------------------------------

json MaskToJson(const design::GainMask& mask) {
  json rows = json::array();
  for (Eigen::Index j = 0; j < mask.rows(); ++j) {
    json row = json::array();
    for (Eigen::Index i = 0; i < mask.cols(); ++i) row.push_back(static_cast<bool>(mask(j, i)));
    rows.push_back(row);
  }
  return rows;
}

design::GainMask MaskFromJson(const FieldReader& r, const std::string& key) {
  const json& rows = r.Required(key);
  if (!rows.is_array()) BadField(r.path, r.where + key, "must be an array of rows");
  design::GainMask mask(static_cast<Eigen::Index>(rows.size()), rows.empty() ? 0 : static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const std::vector<bool> row = rows[j].get<std::vector<bool>>();
    if (static_cast<Eigen::Index>(row.size()) != mask.cols()) BadField(r.path, r.where + key, "rows of different lengths");
    for (std::size_t i = 0; i < row.size(); ++i) mask(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = row[i];
  }
  return mask;
}

json PlacementToJson(const design::PolePlacementResult& p) {
  json out = {{"method", p.path == design::PlacementPath::kSchur ? "Schur-method placement (Varga 1981)"
                                                                  : "robust full-K placement"},
              {"path", design::ToString(p.path)},
              {"achieved", ComplexVectorToJson(p.achieved)},
              {"max_relative_pole_error", DoubleToJson(p.max_relative_pole_error)},
              {"eigenvector_condition", DoubleToJson(p.eigenvector_condition)},
              {"abs_det_X", DoubleToJson(p.abs_det_X)},
              {"iterations", p.iterations},
              {"converged", p.converged},
              {"message", p.message},
              {"char_poly_relative_error", DoubleToJson(p.char_poly_relative_error)}};
  if (p.path == design::PlacementPath::kSchur) out["fallback_reason"] = p.fallback_reason;
  if (!p.repeated_poles.empty()) {
    json repeated = json::array();
    for (const auto& r : p.repeated_poles) {
      repeated.push_back({{"pole", ComplexToJson(r.pole)},
                          {"algebraic_multiplicity", r.algebraic_multiplicity},
                          {"geometric_multiplicity", r.geometric_multiplicity},
                          {"jordan_block_sizes", r.jordan_block_sizes}});
    }
    out["repeated_poles"] = repeated;
    out["defective"] = p.defective;
    out["jordan_rank_tolerance"] = DoubleToJson(p.jordan_rank_tolerance);
  }
  return out;
}

design::PolePlacementResult PlacementFromJson(const FieldReader& r) {
  design::PolePlacementResult p;
  p.path = r.Choice("path", design::StringToPlacementPath);
  p.achieved = ComplexVectorFromJson(r.Required("achieved"));
  p.max_relative_pole_error = r.Double("max_relative_pole_error");
  p.eigenvector_condition = r.Double("eigenvector_condition");
  p.abs_det_X = r.Double("abs_det_X");
  p.iterations = r.Int("iterations", 0);
  p.converged = r.Bool("converged");
  p.message = r.String("message");
  p.char_poly_relative_error = r.Double("char_poly_relative_error", 0);
  p.fallback_reason = r.String("fallback_reason", "");
  if (r.Has("repeated_poles")) {
    for (const json& entry : r.Required("repeated_poles")) {
      const FieldReader e{entry, r.path, r.where + "repeated_poles[]."};
      design::RepeatedPoleStructure s;
      const json& pole = e.Required("pole");
      if (!pole.is_array() || pole.size() != 2) BadField(r.path, e.where + "pole", "must be [re, im]");
      s.pole = {DoubleFromJson(pole[0]), DoubleFromJson(pole[1])};
      s.algebraic_multiplicity = e.Int("algebraic_multiplicity", 0);
      s.geometric_multiplicity = e.Int("geometric_multiplicity", 0);
      s.jordan_block_sizes = e.Required("jordan_block_sizes").get<std::vector<int>>();
      p.repeated_poles.push_back(std::move(s));
    }
    p.defective = r.Bool("defective");
    p.jordan_rank_tolerance = r.Double("jordan_rank_tolerance");
  }
  return p;
}

json StructuredToJson(const design::StructuredPlacementResult& s) {
  return {{"method", "Ceres least squares over the free entries, multistart"},
          {"achieved", ComplexVectorToJson(s.achieved)},
          {"max_relative_pole_error", DoubleToJson(s.max_relative_pole_error)},
          {"residual_norm", DoubleToJson(s.residual_norm)},
          {"residual_max", DoubleToJson(s.residual_max)},
          {"reachable", s.reachable},
          {"starts_used", s.starts_used},
          {"iterations", s.iterations},
          {"message", s.message}};
}

design::StructuredPlacementResult StructuredFromJson(const FieldReader& r) {
  design::StructuredPlacementResult s;
  s.achieved = ComplexVectorFromJson(r.Required("achieved"));
  s.max_relative_pole_error = r.Double("max_relative_pole_error");
  s.residual_norm = r.Double("residual_norm");
  s.residual_max = r.Double("residual_max");
  s.reachable = r.Bool("reachable");
  s.starts_used = r.Int("starts_used", 0);
  s.iterations = r.Int("iterations", 0);
  s.message = r.String("message");
  return s;
}

json PickToJson(const design::PickResult& p) {
  return {{"objective", design::PickObjectiveToString(p.objective)},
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

design::PickResult PickFromJson(const FieldReader& r) {
  design::PickResult p;
  p.objective = r.Choice("objective", design::StringToPickObjective);
  p.optimizer = r.String("optimizer");
  p.evaluations = r.Int("evaluations", 0);
  p.objective_before = r.Double("objective_before");
  p.objective_after = r.Double("objective_after");
  p.abscissa_before = r.Double("abscissa_before");
  p.abscissa_after = r.Double("abscissa_after");
  p.bounds_respected = r.Bool("bounds_respected");
  p.improved = r.Bool("improved");
  p.message = r.String("message");
  return p;
}

json CertifiedPickToJson(const CertifiedPickRecord& c) {
  const certify::CertifiedPickResult& r = c.result;
  json out = {{"objective", c.objective},
              {"optimizer", r.optimizer},
              {"evaluations", r.evaluations},
              {"objective_before", DoubleToJson(r.objective_before)},
              {"objective_after", DoubleToJson(r.objective_after)},
              {"improved", r.improved},
              {"psi", DoubleToJson(r.psi)},
              {"message", r.message}};
  if (r.equilibrium_shift_limits.size() > 0) {
    // Per state: the spec's limit on sup |x_e(p) − x*| over the box, and the proven sup for K.
    out["equilibrium_shift"] = {{"limits", VectorToJson(r.equilibrium_shift_limits)},
                                {"proven", VectorToJson(r.equilibrium_shift)}};
  }
  return out;
}

CertifiedPickRecord CertifiedPickFromJson(const FieldReader& r) {
  CertifiedPickRecord c;
  c.objective = r.String("objective");
  c.result.optimizer = r.String("optimizer");
  c.result.evaluations = r.Int("evaluations", 0);
  c.result.objective_before = r.Double("objective_before");
  c.result.objective_after = r.Double("objective_after");
  c.result.improved = r.Bool("improved");
  c.result.psi = r.Double("psi");
  c.result.message = r.String("message");
  if (r.Has("equilibrium_shift")) {
    const FieldReader shift = r.Section("equilibrium_shift");
    c.result.equilibrium_shift_limits = shift.Vector("limits");
    c.result.equilibrium_shift = shift.Vector("proven");
  }
  return c;
}

json ControllerToJson(const ControllerRecord& c) {
  json out = {{"structure", design::StructureKindToString(c.structure)},
              {"mode", design::DesignModeToString(c.mode)},
              {"mask", MaskToJson(c.mask)},
              {"K", MatrixToJson(c.K)},
              {"accepted", c.accepted},
              {"message", c.message}};
  if (!c.mask_rule.empty()) out["mask_rule"] = c.mask_rule;
  if (c.mode == design::DesignMode::kEigenvalues) out["requested_eigenvalues"] = ComplexVectorToJson(c.requested_eigenvalues);
  if (c.placement) out["placement"] = PlacementToJson(*c.placement);
  if (c.structured) out["structured_placement"] = StructuredToJson(*c.structured);
  if (c.pick) out["pick"] = PickToJson(*c.pick);
  if (c.certified_pick) out["certified_pick"] = CertifiedPickToJson(*c.certified_pick);
  return out;
}

ControllerRecord ControllerFromJson(const FieldReader& r) {
  ControllerRecord c;
  c.K = r.Matrix("K");
  c.structure = r.Choice("structure", design::StringToStructureKind);
  c.mode = r.Choice("mode", design::StringToDesignMode);
  c.mask = MaskFromJson(r, "mask");
  // Optional on reading (documents of earlier versions lack some).
  c.mask_rule = r.String("mask_rule", "");
  c.accepted = r.Bool("accepted", true);
  c.message = r.String("message", "");
  if (r.Has("requested_eigenvalues")) c.requested_eigenvalues = ComplexVectorFromJson(r.Required("requested_eigenvalues"));
  if (r.Has("placement")) c.placement = PlacementFromJson(r.Section("placement"));
  if (r.Has("structured_placement")) c.structured = StructuredFromJson(r.Section("structured_placement"));
  if (r.Has("pick")) c.pick = PickFromJson(r.Section("pick"));
  if (r.Has("certified_pick")) c.certified_pick = CertifiedPickFromJson(r.Section("certified_pick"));
  return c;
}

// ---- closed loop, limits, uncertainty --------------------------------------------------------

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

analysis::Spectrum SpectrumFromJson(const FieldReader& r) {
  analysis::Spectrum s;
  for (const json& entry : r.Required("modes")) {
    const FieldReader m{entry, r.path, r.where + "modes[]."};
    analysis::Mode mode;
    mode.eigenvalue = {m.Double("re"), m.Double("im")};
    mode.damping_ratio = m.Double("damping_ratio");
    mode.time_constant = m.Double("time_constant");
    mode.natural_frequency = m.Double("natural_frequency");
    s.modes.push_back(mode);
  }
  s.spectral_abscissa = r.Double("spectral_abscissa");
  s.info = r.Choice("status", analysis::StringToSpectrumInfo);
  return s;
}

json LimitsToJson(const DesignLimits& l) {
  return {{"u_min", VectorToJson(l.u_min)},
          {"u_max", VectorToJson(l.u_max)},
          {"rate_limit", VectorToJson(l.rate_limit)},
          {"sample_period", DoubleToJson(l.sample_period)}};
}

DesignLimits LimitsFromJson(const FieldReader& r, Eigen::Index m) {
  DesignLimits l;
  l.u_min = r.Vector("u_min");
  l.u_max = r.Vector("u_max");
  l.rate_limit = r.Vector("rate_limit");
  l.sample_period = r.Double("sample_period");
  if (l.u_min.size() != m || l.u_max.size() != m || l.rate_limit.size() != m) {
    BadField(r.path, "limits", "needs one entry per input in u_min, u_max and rate_limit");
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    if (!(l.u_min(j) <= l.u_max(j))) BadField(r.path, "limits", "u_min must not exceed u_max");
    if (!(l.rate_limit(j) > 0)) BadField(r.path, "limits.rate_limit", "rate limits must be > 0");
  }
  if (!(l.sample_period >= 0) || !std::isfinite(l.sample_period)) {
    BadField(r.path, "limits.sample_period", "must be a finite number >= 0");
  }
  return l;
}

json UncertaintyToJson(const model::UncertaintySpec& u) {
  return {{"input_norm", DoubleToJson(u.input_norm)},
          {"state_norm", DoubleToJson(u.state_norm)},
          {"input", DoublesToJson(u.input_components)},
          {"state", DoublesToJson(u.state_components)}};
}

model::UncertaintySpec UncertaintyFromJson(const FieldReader& r, std::size_t n, std::size_t m) {
  model::UncertaintySpec u;
  u.input_norm = r.Double("input_norm");
  u.state_norm = r.Double("state_norm");
  u.input_components = r.Doubles("input");
  u.state_components = r.Doubles("state");
  if (!u.input_components.empty() && u.input_components.size() != m) {
    BadField(r.path, "uncertainty.input", "needs one entry per input, or none");
  }
  if (!u.state_components.empty() && u.state_components.size() != n) {
    BadField(r.path, "uncertainty.state", "needs one entry per state, or none");
  }
  return u;
}

// ---- certificates ----------------------------------------------------------------------------

// The region's descent and envelope are written when a region was found.
bool HasRegion(const certify::Certificate& c) { return c.region_c > 0 && std::isfinite(c.region_c); }

// The robust part (informational to the verifier, which takes the box from the spec).
json RobustToJson(const certify::RobustRecord& r) {
  json parameters = json::array();
  for (int k = 0; k < r.box.size(); ++k) {
    parameters.push_back({{"name", r.box.names[static_cast<std::size_t>(k)]},
                          {"nominal", DoubleToJson(r.box.nominal(k))},
                          {"lower", DoubleToJson(r.box.lower(k))},
                          {"upper", DoubleToJson(r.box.upper(k))}});
  }
  json out = {{"parameters", parameters},
              {"method", "branch and bound over parameter sub-boxes (interval and centred forms)"},
              {"phi_nominal", DoubleToJson(r.phi_nominal)},
              {"phi_lower", DoubleToJson(r.linear.phi_lower)},
              {"phi_upper", DoubleToJson(r.linear.phi_upper)},
              {"worst_point", VectorToJson(r.linear.worst_point)},
              {"tightest_box", {{"lower", VectorToJson(r.linear.tightest_lower)}, {"upper", VectorToJson(r.linear.tightest_upper)}}},
              {"sub_boxes", r.linear.boxes},
              {"bounded", r.linear.bounded},
              {"residual_norm", DoubleToJson(r.residual_norm)}};
  if (const auto& c = r.common_lyapunov) {
    // Wall times are left out: a design.json is the same document on every run.
    out["common_lyapunov"] = {{"method", "semidefinite program (DSDP) over sample points of the box, proven by the branch and bound"},
                              {"samples", c->samples},
                              {"solves", c->solves},
                              {"rounds", c->rounds},
                              {"shift_max", DoubleToJson(c->shift_max)},
                              {"beta", DoubleToJson(c->beta)},
                              {"condition", DoubleToJson(c->condition)},
                              {"psi_requested", DoubleToJson(c->psi_requested)},
                              {"psi_changed", c->psi_changed}};
  }
  if (const auto& e = r.equilibrium) {
    out["equilibrium"] = {{"form", "moving"},
                          {"method", "Krawczyk's test over the parameter box"},
                          {"lower", VectorToJson(e->lower)},
                          {"upper", VectorToJson(e->upper)},
                          {"displacement", DoubleToJson(e->displacement)}};
  }
  if (const auto& m = r.margin) {
    out["margin"] = {{"scale", DoubleToJson(m->margin)},
                     {"failed_at", DoubleToJson(m->failed_at)},
                     {"at_least", m->at_least},
                     {"limited_by", m->limited_by},
                     {"limiting_parameter", m->limiting_parameter},
                     {"parameter_margins", DoublesToJson(m->parameter_margins)},
                     {"evaluations", m->evaluations}};
    if (const auto& c = m->common) {
      out["margin"]["common_R"] = {{"scale", DoubleToJson(c->margin)},
                                   {"failed_at", DoubleToJson(c->failed_at)},
                                   {"at_least", c->at_least},
                                   {"evaluations", c->evaluations}};
    }
  }
  return out;
}

certify::RobustRecord RobustFromJson(const FieldReader& r) {
  certify::RobustRecord out;
  const json& parameters = r.Required("parameters");
  if (!parameters.is_array()) BadField(r.path, r.where + "parameters", "must be a list");
  const auto k = static_cast<Eigen::Index>(parameters.size());
  out.box.nominal.resize(k);
  out.box.lower.resize(k);
  out.box.upper.resize(k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const FieldReader p{parameters[static_cast<std::size_t>(i)], r.path, r.where + "parameters."};
    out.box.names.push_back(p.String("name"));
    out.box.symbols.emplace_back(out.box.names.back());
    out.box.nominal(i) = p.Double("nominal");
    out.box.lower(i) = p.Double("lower");
    out.box.upper(i) = p.Double("upper");
  }
  out.phi_nominal = r.Double("phi_nominal");
  out.linear.phi_lower = r.Double("phi_lower");
  out.linear.phi_upper = r.Double("phi_upper");
  out.linear.worst_point = r.Vector("worst_point");
  const FieldReader tightest = r.Section("tightest_box");
  out.linear.tightest_lower = tightest.Vector("lower");
  out.linear.tightest_upper = tightest.Vector("upper");
  out.linear.boxes = r.Int("sub_boxes", 0);
  out.linear.bounded = r.Bool("bounded");
  out.residual_norm = r.Double("residual_norm");
  if (r.Has("common_lyapunov")) {
    const FieldReader c = r.Section("common_lyapunov");
    certify::CommonLyapunovRecord common;
    common.samples = c.Int("samples", 0);
    common.solves = c.Int("solves", 0);
    common.rounds = c.Int("rounds", 0);
    common.shift_max = c.Double("shift_max");
    common.beta = c.Double("beta");
    common.condition = c.Double("condition");
    common.psi_requested = c.Double("psi_requested");
    common.psi_changed = c.Bool("psi_changed");
    out.common_lyapunov = common;
  }
  if (r.Has("equilibrium")) {
    const FieldReader e = r.Section("equilibrium");
    if (e.String("form") != "moving") BadField(e.path, e.where + "form", "must be 'moving'");
    certify::MovingEquilibriumRecord equilibrium;
    equilibrium.lower = e.Vector("lower");
    equilibrium.upper = e.Vector("upper");
    equilibrium.displacement = e.Double("displacement");
    if (equilibrium.lower.size() != equilibrium.upper.size()) {
      BadField(e.path, e.where + "upper", "needs as many entries as lower");
    }
    out.equilibrium = equilibrium;
  }
  if (r.Has("margin")) {
    const FieldReader m = r.Section("margin");
    certify::RobustMargin margin;
    margin.margin = m.Double("scale");
    margin.failed_at = m.Double("failed_at");
    margin.at_least = m.Bool("at_least");
    margin.limited_by = m.String("limited_by");
    margin.limiting_parameter = m.String("limiting_parameter");
    margin.parameter_margins = m.Doubles("parameter_margins");
    margin.evaluations = m.Int("evaluations", 0);
    if (m.Has("common_R")) {
      const FieldReader c = m.Section("common_R");
      certify::CommonRobustMargin common;
      common.margin = c.Double("scale");
      common.failed_at = c.Double("failed_at");
      common.at_least = c.Bool("at_least");
      common.evaluations = c.Int("evaluations", 0);
      margin.common = common;
    }
    out.margin = margin;
  }
  return out;
}

certify::Certificate CertificateFromJson(const FieldReader& r, Eigen::Index n) {
  certify::Certificate c;
  c.status = r.Choice("status", certify::StringToCertificateStatus);
  c.certified = r.Bool("certified");
  c.psi = r.Double("psi");
  c.psi_max = r.Double("psi_max", 0);
  c.R = r.Matrix("R");
  c.S = r.Matrix("S");
  c.S_rule = r.String("S_rule", "");
  c.lambda_min_R = r.Double("lambda_min_R");
  c.lambda_max_R = r.Double("lambda_max_R");
  c.mu = r.Double("mu");
  c.phi = r.Double("phi");
  c.eta = r.Double("eta");
  c.eps = r.Double("eps");
  c.eta_form = r.Choice("eta_form", certify::StringToEtaForm);
  c.delta_bar = r.Double("delta_bar");
  c.bound = r.Choice("bound", certify::StringToCertificateBound);
  c.lyapunov_residual = r.Double("lyapunov_residual", 0);
  c.proof = r.String("proof", "");
  c.message = r.String("message", "");
  c.verification = r.String("verification", "");
  // A certificate without a solution (no_solution, numerical_failure) stores no R.
  const bool no_r = c.R.size() == 0 && !c.certified;
  if (!no_r && (c.R.rows() != n || c.R.cols() != n)) BadField(r.path, "certificate.R", "must be n×n");
  const FieldReader region = r.Section("region");
  c.region_c = region.Double("c");
  c.region_radius = region.Double("radius");
  c.ultimate_c = region.Double("ultimate_c");
  c.attracting_c = region.Double("attracting_c");
  c.region_c_proof = region.Double("c_proof");
  c.region_c_estimate = region.Double("c_estimate", 0);
  // Written for no_region only (and absent from documents written before them).
  c.min_eta_ratio = region.Double("min_eta_ratio", 0);
  c.min_eta_ratio_c = region.Double("min_eta_ratio_c", 0);
  // A region's descent and envelope (CertificateToJson writes them with a region, and only then).
  // Documents of early version-1 writers lack them: those claims are refused here, so that no
  // check is silently skipped (design it again).
  if (HasRegion(c)) {
    c.chain = region.Doubles("chain");
    c.finite_time = region.Double("finite_time");
    c.stay_radius = region.Double("stay_radius");
    c.final_radius = region.Double("final_radius");
    c.attracting_delta_bar = region.Double("attracting_delta_bar");
    c.eps_attracting = region.Double("eps_attracting");
    c.falsification_c = region.Double("falsification_c", 0);
    c.falsification_scanned_to = region.Double("falsification_scanned_to", 0);
    c.final_box = region.Vector("final_box");
    if (c.final_box.size() != n) BadField(r.path, "certificate.region.final_box", "needs one entry per state");
  }
  if (r.Has("robust")) c.robust = RobustFromJson(r.Section("robust"));
  if (r.Has("shape_search")) {
    const FieldReader s = r.Section("shape_search");
    certify::ShapeSearch search;
    const json& candidates = s.Required("candidates");
    if (!candidates.is_array() || candidates.empty()) {
      BadField(s.path, s.where + "candidates", "must be a non-empty list");
    }
    for (const json& item : candidates) {
      const FieldReader k{item, s.path, s.where + "candidates."};
      certify::ShapeCandidate candidate;
      candidate.rule = k.String("rule");
      candidate.decay = k.Double("decay");
      candidate.kappa = k.Double("kappa_R");
      candidate.status = k.String("status");
      candidate.region_c = k.Double("region_c");
      candidate.region_radius = k.Double("region_radius");
      candidate.stay_radius = k.Double("stay_radius");
      search.candidates.push_back(candidate);
    }
    search.chosen = s.Int("chosen", 0);
    if (search.chosen < 0 || search.chosen >= static_cast<int>(search.candidates.size())) {
      BadField(s.path, s.where + "chosen", "must index a candidate");
    }
    search.radius_gain = s.Double("radius_gain");
    c.shape_search = search;
  }
  if (r.Has("decrease")) {
    const FieldReader s = r.Section("decrease");
    certify::DecreaseRecord d;
    d.rate = s.Double("phi");
    d.young_weight = s.Double("theta");
    d.region_c = s.Double("c");
    d.region_radius = s.Double("radius");
    d.disturbance_bound = s.Double("w_bar");
    d.eta = s.Double("eta");
    d.ultimate_c = s.Double("ultimate_c");
    d.eps = s.Double("eps");
    d.boxes = s.Int("boxes", 0);
    d.discarded = s.Int("boxes_outside", 0);
    d.levels = s.Int("levels", 0);
    d.limited_by_cap = s.Bool("limited_by_cap", false);
    d.limited_by = s.String("limited_by", "");
    d.subdivided_in = s.String("subdivided_in", "");
    d.inner_c = s.Double("inner_c", 0.0);
    d.shell_boxes = s.Int("shell_boxes", 0);
    d.shell_discarded = s.Int("shell_boxes_outside", 0);
    c.decrease = d;
  }
  return c;
}

certify::SampledCertificate SampledCertificateFromJson(const FieldReader& r, Eigen::Index n) {
  certify::SampledCertificate s;
  s.status = r.Choice("status", certify::StringToSampledStatus);
  s.certified = r.Bool("certified");
  s.sample_period = r.Double("sample_period");
  s.psi = r.Double("psi");
  s.psi_max = r.Double("psi_max", 0);
  s.spectral_radius = r.Double("spectral_radius", 0);
  s.R = r.Matrix("R");
  if (s.R.size() > 0 && (s.R.rows() != n || s.R.cols() != n)) BadField(r.path, "sampled_certificate.R", "must be n×n");
  s.lambda_min_R = r.Double("lambda_min_R");
  s.lambda_max_R = r.Double("lambda_max_R");
  s.mu = r.Double("mu");
  s.contraction = r.Double("contraction");
  s.log_norm = r.Double("log_norm");
  s.hold_gain = r.Double("hold_gain");
  s.zeta_bar = r.Double("zeta_bar");
  s.excursion = r.Vector("excursion");
  const FieldReader region = r.Section("region");
  s.region_c = region.Double("c");
  s.radius = region.Double("radius");
  s.chain = region.Doubles("chain");
  for (const json& level : region.Required("excursions")) s.chain_excursion.push_back(VectorFromJson(level));
  s.attracting_c = region.Double("attracting_c");
  s.ultimate_c = region.Double("ultimate_c");
  s.finite_time = region.Double("finite_time");
  s.final_box = region.Vector("final_box");
  s.largest_sample_period = r.Double("largest_sample_period", 0);
  s.message = r.String("message", "");
  s.verification = r.String("verification", "");
  return s;
}

// ---- tuning ----------------------------------------------------------------------------------

json TuningToJson(const TuningRecord& t) {
  if (t.param == "eigenvalues") {
    return {{"param", t.param},
            {"optimizer", t.optimizer},
            {"evaluations", t.evaluations},
            {"objective", t.objective},
            {"objective_before", DoubleToJson(t.objective_before)},
            {"objective_after", DoubleToJson(t.objective_after)},
            {"bounds_respected", t.bounds_respected}};
  }
  json curve = json::array();
  for (const auto& [psi, value] : t.curve) curve.push_back({DoubleToJson(psi), DoubleToJson(value)});
  return {{"param", t.param},
          {"objective", t.objective},
          {"optimizer", t.optimizer},
          {"evaluations", t.evaluations},
          {"ok", t.ok},
          {"psi_best", DoubleToJson(t.psi_best)},
          {"objective_best", DoubleToJson(t.objective_best)},
          {"psi_max", DoubleToJson(t.psi_max)},
          {"interior_minimum", t.interior_minimum},
          {"curve", curve},
          {"message", t.message}};
}

TuningRecord TuningFromJson(const FieldReader& r) {
  TuningRecord t;
  t.param = r.String("param");
  t.objective = r.String("objective");
  t.optimizer = r.String("optimizer");
  t.evaluations = r.Int("evaluations", 0);
  if (t.param == "eigenvalues") {
    t.objective_before = r.Double("objective_before");
    t.objective_after = r.Double("objective_after");
    t.bounds_respected = r.Bool("bounds_respected");
    return t;
  }
  if (t.param != "psi" && t.param != "region") BadField(r.path, "tuning.param", "unknown value '" + t.param + "'");
  t.ok = r.Bool("ok");
  t.psi_best = r.Double("psi_best");
  t.objective_best = r.Double("objective_best");
  t.psi_max = r.Double("psi_max");
  t.interior_minimum = r.Bool("interior_minimum");
  for (const json& point : r.Required("curve")) {
    if (!point.is_array() || point.size() != 2) BadField(r.path, "tuning.curve", "points must be [psi, value]");
    t.curve.emplace_back(DoubleFromJson(point[0]), DoubleFromJson(point[1]));
  }
  t.message = r.String("message");
  return t;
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
  if (HasRegion(c)) {
    region["chain"] = chain;
    region["finite_time"] = DoubleToJson(c.finite_time);
    region["stay_radius"] = DoubleToJson(c.stay_radius);
    region["final_radius"] = DoubleToJson(c.final_radius);
    region["final_box"] = VectorToJson(c.final_box);
    region["attracting_delta_bar"] = DoubleToJson(c.attracting_delta_bar);
    region["eps_attracting"] = DoubleToJson(c.eps_attracting);
    if (c.falsification_scanned_to > 0) {
      region["falsification_c"] = DoubleToJson(c.falsification_c);
      region["falsification_scanned_to"] = DoubleToJson(c.falsification_scanned_to);
    }
  }
  json out = {{"status", certify::CertificateStatusToString(c.status)},
              {"certified", c.certified},
              {"psi", DoubleToJson(c.psi)},
              {"psi_max", DoubleToJson(c.psi_max)},
              {"R", MatrixToJson(c.R)},
              {"S", MatrixToJson(c.S)},
              {"S_rule", c.S_rule},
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
              {"claim", kContinuousClaim}};
  if (!c.verification.empty()) out["verification"] = c.verification;
  if (c.robust) out["robust"] = RobustToJson(*c.robust);
  if (const auto& search = c.shape_search) {
    // Informational (the verifier proves the stored R whatever chose it); no wall times.
    json candidates = json::array();
    for (const certify::ShapeCandidate& k : search->candidates) {
      candidates.push_back({{"rule", k.rule},
                            {"decay", DoubleToJson(k.decay)},
                            {"kappa_R", DoubleToJson(k.kappa)},
                            {"status", k.status},
                            {"region_c", DoubleToJson(k.region_c)},
                            {"region_radius", DoubleToJson(k.region_radius)},
                            {"stay_radius", DoubleToJson(k.stay_radius)}});
    }
    out["shape_search"] = {{"method", "S = I and the best-conditioned R of a semidefinite program (DSDP) at several decays, "
                                      "each certified; the largest certified ball chosen"},
                           {"candidates", candidates},
                           {"chosen", search->chosen},
                           {"radius_gain", DoubleToJson(search->radius_gain)}};
  }
  if (const auto& d = c.decrease) {
    out["decrease"] = {{"method", certify::DescribeDecreaseMethod()},
                       {"claim", "e(0) in Omega_c = {e'Re <= c} stays in Omega_c, e'Re(t) <= exp(-phi*t) e'Re(0) + eta/phi, "
                                 "||e(t)||^2 <= mu*exp(-phi*t)*||e(0)||^2 + eps, with this phi, c, eta and eps and the "
                                 "certificate's R and mu"},
                       {"phi", DoubleToJson(d->rate)},
                       {"theta", DoubleToJson(d->young_weight)},
                       {"c", DoubleToJson(d->region_c)},
                       {"radius", DoubleToJson(d->region_radius)},
                       {"w_bar", DoubleToJson(d->disturbance_bound)},
                       {"eta", DoubleToJson(d->eta)},
                       {"ultimate_c", DoubleToJson(d->ultimate_c)},
                       {"eps", DoubleToJson(d->eps)},
                       {"boxes", d->boxes},
                       {"boxes_outside", d->discarded},
                       {"levels", d->levels},
                       {"limited_by_cap", d->limited_by_cap},
                       {"limited_by", d->limited_by},
                       {"subdivided_in", d->subdivided_in},
                       {"inner_c", DoubleToJson(d->inner_c)},
                       {"shell_boxes", d->shell_boxes},
                       {"shell_boxes_outside", d->shell_discarded}};
  }
  return out;
}

DesignLimits DesignArtifact::LimitsOrNone() const {
  if (limits) return *limits;
  const Eigen::Index m = static_cast<Eigen::Index>(inputs.size());
  return {Eigen::VectorXd::Constant(m, -kInf), Eigen::VectorXd::Constant(m, kInf), Eigen::VectorXd::Constant(m, kInf), 0};
}

DesignArtifact MakeDesignArtifact(const DesignArtifactInput& in) {
  const model::PlantSpec& spec = *in.spec;
  const design::Design& d = *in.design;
  DesignArtifact a;
  a.generator = {"stabilis", STABILIS_VERSION, in.command};
  a.spec = {spec.file, spec.name, spec.title, spec.hash, spec.design_hash, spec.time_unit};
  a.states = in.model->state_names();
  a.inputs = in.model->input_names();
  a.x_star = in.point->x;
  a.u_star = in.point->u;
  a.residual = in.point->residual;
  a.is_equilibrium = in.point->is_equilibrium;
  a.A = in.linearization->A;
  a.B = in.linearization->B;
  a.linearization_exact = in.linearization->exact;
  ControllerRecord& c = a.controller;
  c.structure = d.controller.structure;
  c.mode = d.controller.mode;
  c.mask = d.mask;
  c.mask_rule = d.mask_rule;
  c.K = d.K;
  c.accepted = d.accepted;
  c.message = d.message;
  if (d.controller.mode == design::DesignMode::kEigenvalues) c.requested_eigenvalues = d.controller.eigenvalues;
  c.placement = d.placement;
  c.structured = d.structured;
  c.pick = d.pick;
  if (in.certified_pick) c.certified_pick = CertifiedPickRecord{in.certified_objective, *in.certified_pick};
  a.A_C = d.A_C;
  a.spectrum = d.spectrum;
  // What the embedded controller enforces: command bounds from the inputs' `bounds`, the rate
  // limits and sample period from the controller section.
  DesignLimits limits{Eigen::VectorXd::Constant(spec.m(), -kInf), Eigen::VectorXd::Constant(spec.m(), kInf),
                      Eigen::VectorXd::Constant(spec.m(), kInf), d.controller.sample_period};
  for (int j = 0; j < spec.m(); ++j) {
    if (spec.inputs[j].bounds) {
      limits.u_min(j) = spec.inputs[j].bounds->lower;
      limits.u_max(j) = spec.inputs[j].bounds->upper;
    }
  }
  if (d.controller.rate_limits.size() == spec.m()) limits.rate_limit = d.controller.rate_limits;
  a.limits = limits;
  a.uncertainty = spec.uncertainty;
  if (in.certificate) a.certificate = *in.certificate;
  if (in.sampled) a.sampled_certificate = *in.sampled;
  a.warnings = in.warnings;
  return a;
}

json DesignArtifactToJson(const DesignArtifact& a) {
  json doc;
  doc["schema"] = kDesignSchema;
  doc["schema_version"] = kDesignSchemaVersion;
  doc["generator"] = {{"program", a.generator.program}, {"version", a.generator.version}, {"command", a.generator.command}};
  doc["spec"] = {{"file", a.spec.file},        {"name", a.spec.name},
                 {"title", a.spec.title},      {"sha256", a.spec.sha256},
                 {"time_unit", a.spec.time_unit}};
  if (!a.spec.design_sha256.empty()) doc["spec"]["design_sha256"] = a.spec.design_sha256;
  doc["plant"] = {{"states", a.states}, {"inputs", a.inputs}};
  doc["operating_point"] = {{"x", VectorToJson(a.x_star)}, {"u", VectorToJson(a.u_star)}, {"is_equilibrium", a.is_equilibrium}};
  if (a.residual.size() > 0) doc["operating_point"]["residual"] = VectorToJson(a.residual);
  doc["linearization"] = {{"A", MatrixToJson(a.A)}, {"B", MatrixToJson(a.B)}, {"exact", a.linearization_exact}};
  doc["controller"] = ControllerToJson(a.controller);
  doc["closed_loop"] = {{"A_C", MatrixToJson(a.A_C)}, {"spectrum", SpectrumToJson(a.spectrum)}};
  if (a.limits) doc["limits"] = LimitsToJson(*a.limits);
  if (a.uncertainty) doc["uncertainty"] = UncertaintyToJson(*a.uncertainty);
  if (a.certificate) doc["certificate"] = CertificateToJson(*a.certificate);
  if (a.sampled_certificate) doc["sampled_certificate"] = SampledCertificateToJson(*a.sampled_certificate);
  if (a.tuning) doc["tuning"] = TuningToJson(*a.tuning);
  if (!a.warnings.empty()) doc["warnings"] = a.warnings;
  return doc;
}

json ParseJsonDocument(const std::string& text, const std::string& path) {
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
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(at(e.byte), std::string("JSON syntax: ") + e.what());
  } catch (const json::out_of_range& e) {
    // A number too large for a double (1e999): the exception has no position, the SAX
    // interface has (found by fuzzing).
    throw InputError(at(NumberOverflowOffset(text)), std::string("JSON number: ") + e.what());
  }
}

DesignArtifact DesignArtifactFromJson(const json& doc, const std::string& path) {
  DesignArtifact a;
  try {
    if (!doc.is_object() || doc.value("schema", std::string()) != kDesignSchema) {
      BadField(path, "schema", "this is not a Stabilis design document");
    }
    // Read as a JSON number, not with value<int>(): converting 1e300 to int is undefined
    // behaviour (see tools/fuzz/RESULTS.md).
    const auto version = doc.find("schema_version");
    if (version == doc.end() || !version->is_number() || version->get<double>() != kDesignSchemaVersion) {
      BadField(path, "schema_version", "unsupported version (this Stabilis reads 1)");
    }
    const FieldReader top{doc, path, ""};
    if (top.Has("generator")) {
      const FieldReader g = top.Section("generator");
      a.generator = {g.String("program", ""), g.String("version", ""), g.String("command", "")};
    }
    const FieldReader spec = top.Section("spec");
    // design_sha256 is optional: documents written before it existed are compared by sha256.
    a.spec = {spec.String("file"), spec.String("name"), spec.String("title", ""), spec.String("sha256"),
              spec.String("design_sha256", ""), spec.String("time_unit", "s")};
    const FieldReader plant = top.Section("plant");
    a.states = plant.Required("states").get<std::vector<std::string>>();
    a.inputs = plant.Required("inputs").get<std::vector<std::string>>();
    const Eigen::Index n = static_cast<Eigen::Index>(a.states.size());
    const Eigen::Index m = static_cast<Eigen::Index>(a.inputs.size());
    const FieldReader op = top.Section("operating_point");
    a.x_star = op.Vector("x");
    a.u_star = op.Vector("u");
    if (op.Has("residual")) {
      a.residual = op.Vector("residual");
      if (a.residual.size() != n) BadField(path, "operating_point.residual", "needs one entry per state");
    }
    a.is_equilibrium = op.Bool("is_equilibrium", false);
    const FieldReader lin = top.Section("linearization");
    a.A = lin.Matrix("A");
    a.B = lin.Matrix("B");
    a.linearization_exact = lin.Bool("exact", false);
    a.controller = ControllerFromJson(top.Section("controller"));
    const FieldReader closed = top.Section("closed_loop");
    a.A_C = closed.Matrix("A_C");
    if (closed.Has("spectrum")) a.spectrum = SpectrumFromJson(closed.Section("spectrum"));
    const Eigen::MatrixXd& K = a.controller.K;
    if (a.x_star.size() != n || a.u_star.size() != m || a.A.rows() != n || a.A.cols() != n || a.B.rows() != n ||
        a.B.cols() != m || K.rows() != m || K.cols() != n || a.A_C.rows() != n || a.A_C.cols() != n) {
      BadField(path, "plant", "matrix sizes do not match the numbers of states and inputs");
    }
    const design::GainMask& mask = a.controller.mask;
    if (mask.size() > 0 && (mask.rows() != m || mask.cols() != n)) BadField(path, "controller.mask", "must be m×n");
    if (top.Has("limits")) a.limits = LimitsFromJson(top.Section("limits"), m);
    if (top.Has("uncertainty")) {
      a.uncertainty = UncertaintyFromJson(top.Section("uncertainty"), static_cast<std::size_t>(n), static_cast<std::size_t>(m));
    }
    if (top.Has("certificate")) a.certificate = CertificateFromJson(top.Section("certificate"), n);
    if (top.Has("sampled_certificate")) {
      a.sampled_certificate = SampledCertificateFromJson(top.Section("sampled_certificate"), n);
    }
    if (top.Has("tuning")) a.tuning = TuningFromJson(top.Section("tuning"));
    if (top.Has("warnings")) a.warnings = doc["warnings"].get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    throw InputError({path, 0, 0}, std::string("design.json has a field of the wrong type: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError({path, 0, 0}, std::string("design.json: ") + e.what());
  }
  return a;
}

DesignArtifact DesignArtifactFromText(const std::string& text, const std::string& path) {
  return DesignArtifactFromJson(ParseJsonDocument(text, path), path);
}

DesignArtifact ReadDesignArtifact(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0, 0}, "cannot read the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return DesignArtifactFromText(buffer.str(), path);
}

DesignArtifact AsWritten(const DesignArtifact& a) { return DesignArtifactFromJson(DesignArtifactToJson(a), a.spec.file); }

certify::verify::DesignClaim ClaimOf(const DesignArtifact& a, const std::string& source) {
  certify::verify::DesignClaim claim;
  claim.source = source;
  claim.spec_sha256 = a.spec.sha256;
  claim.spec_design_sha256 = a.spec.design_sha256;
  claim.states = a.states;
  claim.inputs = a.inputs;
  claim.x_star = a.x_star;
  claim.u_star = a.u_star;
  if (a.residual.size() > 0) claim.residual = a.residual;
  claim.A = a.A;
  claim.B = a.B;
  claim.K = a.controller.K;
  claim.A_C = a.A_C;
  claim.structure = design::StructureKindToString(a.controller.structure);
  claim.mode = design::DesignModeToString(a.controller.mode);
  const design::GainMask& mask = a.controller.mask;
  for (Eigen::Index j = 0; j < mask.rows(); ++j) {
    std::vector<bool>& row = claim.mask.emplace_back();
    for (Eigen::Index i = 0; i < mask.cols(); ++i) row.push_back(mask(j, i));
  }
  claim.has_limits = a.limits.has_value();
  const DesignLimits limits = a.LimitsOrNone();
  claim.u_min = limits.u_min;
  claim.u_max = limits.u_max;
  claim.rate_limit = limits.rate_limit;
  claim.sample_period = limits.sample_period;
  if (a.uncertainty) {
    claim.has_uncertainty = true;
    claim.input_norm = a.uncertainty->input_norm;
    claim.state_norm = a.uncertainty->state_norm;
    claim.input = a.uncertainty->input_components;
    claim.state = a.uncertainty->state_components;
  }
  if (a.sampled_certificate) {
    const certify::SampledCertificate& sc = *a.sampled_certificate;
    certify::verify::ClaimedSampledCertificate& s = claim.sampled.emplace();
    s.status = certify::SampledStatusToString(sc.status);
    s.certified = sc.certified;
    s.sample_period = sc.sample_period;
    s.psi = sc.psi;
    s.R = sc.R;
    s.lambda_min_R = sc.lambda_min_R;
    s.lambda_max_R = sc.lambda_max_R;
    s.mu = sc.mu;
    s.contraction = sc.contraction;
    s.log_norm = sc.log_norm;
    s.hold_gain = sc.hold_gain;
    s.zeta_bar = sc.zeta_bar;
    s.excursion = StdVector(sc.excursion);
    s.c = sc.region_c;
    s.radius = sc.radius;
    s.chain = sc.chain;
    for (const Eigen::VectorXd& r : sc.chain_excursion) s.chain_excursion.push_back(StdVector(r));
    s.attracting_c = sc.attracting_c;
    s.ultimate_c = sc.ultimate_c;
    s.finite_time = sc.finite_time;
    s.final_box = StdVector(sc.final_box);
  }
  if (!a.certificate) return claim;
  const certify::Certificate& c = *a.certificate;
  certify::verify::ClaimedCertificate& cert = claim.certificate.emplace();
  cert.status = certify::CertificateStatusToString(c.status);
  cert.certified = c.certified;
  cert.psi = c.psi;
  cert.R = c.R;
  cert.lambda_min_R = c.lambda_min_R;
  cert.lambda_max_R = c.lambda_max_R;
  cert.mu = c.mu;
  cert.phi = c.phi;
  cert.eta = c.eta;
  cert.eps = c.eps;
  cert.delta_bar = c.delta_bar;
  cert.eta_form = certify::EtaFormToString(c.eta_form);
  cert.bound = certify::CertificateBoundToString(c.bound);
  cert.c = c.region_c;
  cert.radius = c.region_radius;
  cert.ultimate_c = c.ultimate_c;
  cert.attracting_c = c.attracting_c;
  cert.c_proof = c.region_c_proof;
  // The descent and envelope, as the document records them: only with a region.
  if (HasRegion(c)) {
    cert.chain = c.chain;
    cert.finite_time = c.finite_time;
    cert.stay_radius = c.stay_radius;
    cert.final_radius = c.final_radius;
    cert.attracting_delta_bar = c.attracting_delta_bar;
    cert.eps_attracting = c.eps_attracting;
    cert.final_box = StdVector(c.final_box);
  }
  if (c.robust && c.robust->equilibrium) {
    const certify::MovingEquilibriumRecord& e = *c.robust->equilibrium;
    cert.equilibrium = certify::verify::ClaimedCertificate::Equilibrium{StdVector(e.lower), StdVector(e.upper),
                                                                        e.displacement};
  }
  if (const auto& d = c.decrease) {
    cert.decrease = certify::verify::ClaimedCertificate::Decrease{d->rate,        d->young_weight,      d->region_c,
                                                                  d->region_radius, d->disturbance_bound, d->eta,
                                                                  d->ultimate_c,    d->eps,
                                                                  d->inner_c};
  }
  return claim;
}

}  // namespace stabilis::report
