#include "stabilis/report/guarantee.hpp"

#include <fmt/core.h>

#include <algorithm>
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
  // The moving form is about the loop's own equilibrium x_e(p), not about x*.
  const bool moving = c.robust && c.robust->equilibrium;
  const std::string centre = moving ? "x_e" : "x*";
  const std::string e = markdown ? "‖x − " + centre + "‖" : "||x - " + centre + "||";
  const std::string le = markdown ? "≤" : "<=", minus = markdown ? "−" : "-";
  std::string box;
  for (int k = 0; k < spec.n() && k < c.final_box.size(); ++k) {
    const auto& s = spec.states[static_cast<std::size_t>(k)];
    const std::string& name = s.name;
    box += fmt::format("{}|{} {} {}{}| {} {}{}", k == 0 ? "" : ", ", name, minus, name, moving ? "_e" : "*", le,
                       G(c.final_box(k)), s.unit.empty() ? "" : " " + s.unit);
  }
  std::string plants;
  if (c.robust) {  // the robust form: every plant of the parameter box
    std::string names;
    for (std::size_t k = 0; k < c.robust->box.names.size(); ++k) names += (k ? ", " : "") + c.robust->box.names[k];
    plants = ", for every value of " + names + " in the spec's ranges";
    if (moving) {
      plants += fmt::format("; x_e is that plant's own equilibrium under the law, {} {} {}{}",
                            markdown ? "‖x_e − x*‖" : "||x_e - x*||", le, G(c.robust->equilibrium->displacement), unit);
    }
  }
  // The direct decrease proof's region, when it is larger and its ultimate level lies inside the
  // certificate's own Ω_c: from Ω_d, V ≤ e^(−φ′t)(V(0) − η/φ′) + η/φ′ reaches c within
  // ln((c_d − η/φ′)/(c − η/φ′))/φ′, and the certificate's claim takes over from there.
  double start = c.region_radius, stay = c.stay_radius, time = c.finite_time;
  std::string via;
  if (const auto& d = c.decrease;
      d && d->region_c > c.region_c && d->ultimate_c < c.region_c && d->rate > 0 && c.lambda_min_R > 0) {
    start = d->region_radius;
    stay = std::max(stay, std::sqrt(d->region_c / c.lambda_min_R) * (1 + 1e-12));
    time += std::log((d->region_c - d->ultimate_c) / (c.region_c - d->ultimate_c)) / d->rate * (1 + 1e-12);
    via = fmt::format(" Starts beyond the certificate's own ball ({} {} {}{}) rest on the direct decrease proof.", e, le,
                      G(c.region_radius), unit);
  }
  return fmt::format(
      "from every start with {} {} {}{}, the error stays within {} {} {}{}; after {} {} it is inside {} {} {}{} "
      "({}) and stays there. For the continuous law u = u* {} K (x {} x*) under the spec's disturbances{}.{}",
      e, le, G(start), unit, e, le, G(stay), unit, G(time), spec.time_unit, e, le, G(c.final_radius), unit, box,
      minus, minus, plants, via);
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

std::string DecreaseText(const certify::Certificate& c) {
  if (!c.certified || !c.decrease || !(c.decrease->region_c > 0)) return "";
  const certify::DecreaseRecord& d = *c.decrease;
  const bool shell = d.inner_c > 0;
  const std::string jacobian_set = shell ? fmt::format("{{e'Re <= {}}}", G(d.inner_c)) : "Omega_c";
  std::string out = fmt::format(
      "Omega_c = {{e'Re <= {}}} (ball radius {}), {}x the level above, with V' <= -phi' V + eta there (phi' = {}, "
      "eta = {}, ultimate level {}, level bound eps_c = {}): the Jacobian of the closed loop satisfies "
      "-(J(e)'R + R J(e) + (theta + phi')R) >= 0 at every e in {}{}, theta = {} (proven by interval branch and bound "
      "over the box around {}, and by the verifier)",
      G(d.region_c), G(d.region_radius), G(d.region_c / c.region_c), G(d.rate), G(d.eta), G(d.ultimate_c), G(d.eps),
      jacobian_set,
      !c.robust ? "" : c.robust->equilibrium ? " and every parameter in the box, e = x - x_e(p)" : " and every parameter in the box",
      G(d.young_weight),
      d.subdivided_in.empty() ? jacobian_set
                              : "the image of " + jacobian_set + " in (" + d.subdivided_in +
                                    "), the components of (x, u) that J depends on");
  if (shell) {
    const bool moving = c.robust && c.robust->equilibrium;
    out += fmt::format(
        "; beyond it V' itself: 2e'R(f(z{} + Me{}) + (theta + phi') e'Re <= 0 on the shell {} <= e'Re <= {}{} "
        "(proven by interval branch and bound in R-scaled coordinates with second-order Taylor forms{}, {} sub-boxes, "
        "and by the verifier)",
        moving ? "_e(p)" : "*", !c.robust ? ") - f(z*)" : moving ? "; p) - f(z_e(p); p)" : "; p) - f(z*; p)",
        G(d.inner_c), G(d.region_c), c.robust ? " and every parameter in the box" : "",
        moving  ? ", the parameters and the shift x_e(p) - x* over its proven box subdivided with them"
        : c.robust ? ", the parameters subdivided with them"
                   : "",
        d.shell_boxes);
  }
  if (c.falsification_c > 0) {
    out += fmt::format("; {} of the falsification level c_f (in radius {})", G(d.region_c / c.falsification_c),
                       G(std::sqrt(d.region_c / c.falsification_c)));
  }
  if (!d.limited_by.empty()) out += "; larger levels: " + d.limited_by;
  return out;
}

std::string ShapeSearchText(const certify::Certificate& c) {
  if (!c.shape_search) return "";
  const certify::ShapeSearch& s = *c.shape_search;
  std::string tried;
  for (std::size_t k = 0; k < s.candidates.size(); ++k) {
    const certify::ShapeCandidate& x = s.candidates[k];
    const std::string name = k == 0 ? "S = I" : fmt::format("SDP R at decay {}", G(x.decay));
    std::string what;
    if (x.status.empty()) {
      what = "no R (the program did not solve)";
    } else if (x.region_radius > 0) {
      what = fmt::format("kappa(R) = {}, ball {}", G(x.kappa), G(x.region_radius));
    } else {
      what = fmt::format("kappa(R) = {}, {}", G(x.kappa), x.status);
    }
    tried += fmt::format("{}{}: {}{}", k ? "; " : "", name, what, static_cast<int>(k) == s.chosen ? " (chosen)" : "");
  }
  std::string gain = s.radius_gain > 0 ? fmt::format("; the chosen ball is {}x S = I's", G(s.radius_gain))
                                       : std::string("; S = I certified no ball");
  return fmt::format("{} shapes tried, each proven by the region proof and the verifier ({}){}", s.candidates.size(),
                     tried, gain);
}

std::string RobustText(const certify::Certificate& c) {
  if (!c.robust) return "";
  const certify::RobustRecord& r = *c.robust;
  std::string box, worst;
  for (int k = 0; k < r.box.size(); ++k) {
    const std::string& name = r.box.names[static_cast<std::size_t>(k)];
    box += fmt::format("{}{} in [{}, {}]", k ? ", " : "", name, G(r.box.lower(k)), G(r.box.upper(k)));
    if (k < r.linear.worst_point.size()) worst += fmt::format("{}{} = {}", k ? ", " : "", name, G(r.linear.worst_point(k)));
  }
  std::string out = fmt::format("for every parameter in {}: ", box);
  if (!r.linear.bounded) {
    out += "the linear part could not be bounded over the box (" + r.linear.detail + ")";
  } else if (!(r.linear.phi_upper > 0)) {
    out += fmt::format("the linear part fails: lambda_min(S'(p), R) = {} at {} (nominal phi {})", G(r.linear.phi_upper), worst,
                       G(r.phi_nominal));
  } else if (!(r.linear.phi_lower > 0)) {
    out += fmt::format("the linear part is not proven: its bound after {} sub-boxes is {}, the smallest value found {} at {} "
                       "(nominal phi {})",
                       r.linear.boxes, G(r.linear.phi_lower), G(r.linear.phi_upper), worst, G(r.phi_nominal));
  } else {
    out += fmt::format("phi over the box {} (nominal {}; lowest near {}; {} sub-boxes); |f(x*, u*; p)| <= {}", G(c.phi),
                       G(r.phi_nominal), worst, r.linear.boxes, G(r.residual_norm));
  }
  if (const auto& e = r.equilibrium) {
    std::string shift;
    for (Eigen::Index k = 0; k < e->lower.size(); ++k) {
      if (e->lower(k) == 0 && e->upper(k) == 0) continue;
      if (std::max(std::abs(e->lower(k)), std::abs(e->upper(k))) < 1e-9 * e->displacement) continue;
      shift += fmt::format("{}state {} in [{}, {}]", shift.empty() ? "" : ", ", k + 1, G(e->lower(k)), G(e->upper(k)));
    }
    out += fmt::format("; about the loop's own equilibrium x_e(p) (Krawczyk's test: one for every p, with x_e - x*: {}; "
                       "|x_e - x*| <= {}), so |f(x*, u*; p)| is not in delta_bar",
                       shift.empty() ? "0" : shift, G(e->displacement));
  }
  if (const auto& common = r.common_lyapunov) {
    out += fmt::format("; R from a semidefinite program (a common Lyapunov function at {} points of the box, "
                       "condition number {}, decay {} beyond psi at them{})",
                       common->samples, G(common->condition), G(common->beta),
                       common->psi_changed ? fmt::format("; psi {} instead of {}, balanced with the decay", G(c.psi), G(common->psi_requested))
                                           : std::string());
  }
  if (const auto& m = r.margin) {
    if (m->at_least) {
      out += fmt::format("; margin: at least {}x the ranges (the search stops there)", G(m->margin));
    } else if (m->margin > 0) {
      out += fmt::format("; margin: {}x the ranges (fails at {}x: {})", G(m->margin), G(m->failed_at), m->limited_by);
    } else {
      out += fmt::format("; margin: none found (fails down to {}x the ranges: {})", G(m->failed_at), m->limited_by);
    }
    if (!m->limiting_parameter.empty() && r.box.size() > 1) {
      std::string each;
      for (std::size_t k = 0; k < m->parameter_margins.size() && k < r.box.names.size(); ++k) {
        each += fmt::format("{}{} {}x", k ? ", " : "", r.box.names[k], G(m->parameter_margins[k]));
      }
      out += fmt::format("; limiting parameter {} (each range alone: {})", m->limiting_parameter, each);
    }
    if (const auto& common = m->common) {
      if (common->at_least) {
        out += fmt::format("; with a common R searched for each scaled box: at least {}x", G(common->margin));
      } else if (common->margin > m->margin) {
        out += fmt::format("; with a common R searched for each scaled box: {}x (fails at {}x)", G(common->margin),
                           G(common->failed_at));
      } else {
        out += "; a common R searched for larger boxes does not extend it";
      }
    }
  }
  return out;
}

}  // namespace stabilis::report
