#include "stabilis/report/guarantee.hpp"

#include <fmt/core.h>

#include <cmath>

namespace stabilis::report {
namespace {

std::string G(double x) { return fmt::format("{:.4g}", x); }

// The unit every state shares (" Pa"), or "" when they differ or have none.
std::string CommonUnit(const model::PlantSpec& spec) {
  if (spec.states.empty()) return "";
  const std::string& first = spec.states.front().unit;
  for (const auto& s : spec.states) {
    if (s.unit != first) return "";
  }
  return first.empty() ? "" : " " + first;
}

std::string Guarantee(const certify::Certificate& c, const model::PlantSpec& spec, bool markdown) {
  if (!c.certified) {
    return "no guarantee: " + certify::CertificateStatusToString(c.status) + " (" + c.message + ")";
  }
  const std::string unit = CommonUnit(spec);
  const std::string e = markdown ? "‖x − x*‖" : "||x - x*||";
  const std::string le = markdown ? "≤" : "<=", minus = markdown ? "−" : "-";
  std::string box;
  for (int k = 0; k < spec.n() && k < c.final_box.size(); ++k) {
    const auto& s = spec.states[static_cast<std::size_t>(k)];
    const std::string& name = s.name;
    box += fmt::format("{}|{} {} {}*| {} {}{}", k == 0 ? "" : ", ", name, minus, name, le, G(c.final_box(k)),
                       s.unit.empty() ? "" : " " + s.unit);
  }
  return fmt::format(
      "from every start with {} {} {}{}, the error stays within {} {} {}{}; after {} {} it is inside {} {} {}{} "
      "({}) and stays there. For the continuous law u = u* {} K (x {} x*) under the spec's disturbances.",
      e, le, G(c.region_radius), unit, e, le, G(c.stay_radius), unit, G(c.finite_time), spec.time_unit, e, le,
      G(c.final_radius),
      unit, box, minus, minus);
}

}  // namespace

std::string GuaranteeHeadline(const certify::Certificate& c, const model::PlantSpec& spec) {
  return Guarantee(c, spec, false);
}

std::string GuaranteeMarkdown(const certify::Certificate& c, const model::PlantSpec& spec) {
  return Guarantee(c, spec, true);
}

std::string FormalNumbers(const certify::Certificate& c) {
  if (!c.certified) return fmt::format("psi = {}, mu = {}, phi = {} (no region)", G(c.psi), G(c.mu), G(c.phi));
  return fmt::format(
      "psi = {}, mu = {}, phi = {}, delta_bar = {}, eta = {}, level bound eps_c = {} (||e||^2 <= "
      "mu "
      "e^(-phi t) ||e(0)||^2 + eps_c), Omega_c = {{e'Re <= {}}}, attracting level {}, finite-time "
      "bound eps_T = {} (||e||^2 <= eps_T after the finite time)",
      G(c.psi), G(c.mu), G(c.phi), G(c.delta_bar), G(c.eta), G(c.eps), G(c.region_c),
      G(c.attracting_c), G(c.eps_attracting));
}

std::string TightnessText(const certify::Certificate& c) {
  if (!c.certified || !(c.falsification_scanned_to > 0)) return "";
  if (!(c.falsification_c > 0)) {
    return fmt::format("no sampled point up to c = {} has V' >= 0 under the disturbance tried, so the certified c = {} is at "
                       "most {} of what a proof with this R might reach (sampled, not proven)",
                       G(c.falsification_scanned_to), G(c.region_c), G(c.region_c / c.falsification_scanned_to));
  }
  return fmt::format("certified c = {} is {} of the falsification level c_f = {} (in radius {}): on the level "
                     "c_f, V' = 2e'R f_cl(e, d) >= 0 at a sampled point under an admissible disturbance, so no proof by invariant "
                     "levels of this V reaches it (sampled, not proven)",
                     G(c.region_c), G(c.region_c / c.falsification_c), G(c.falsification_c),
                     G(std::sqrt(c.region_c / c.falsification_c)));
}

}  // namespace stabilis::report
