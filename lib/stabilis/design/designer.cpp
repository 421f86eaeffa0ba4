#include "stabilis/design/designer.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <string>

namespace stabilis::design {

Design DesignController(const ControllerSpec& controller, const Eigen::MatrixXd& A,
                        const Eigen::MatrixXd& B, const DesignOptions& options) {
  Design d;
  d.controller = controller;
  const int m = static_cast<int>(B.cols()), n = static_cast<int>(A.rows());
  switch (controller.structure) {
    case StructureKind::kMask: d.mask = controller.mask; break;
    case StructureKind::kFull: d.mask = FullMask(m, n); break;
    case StructureKind::kAuto: d.mask = AutoMask(A, B, &d.mask_rule); break;
  }
  const bool full = d.mask.all();

  switch (controller.mode) {
    case DesignMode::kGains:
      d.K = controller.gains;
      if (!RespectsMask(d.K, d.mask)) {
        throw InputError(controller.mode_where, "the gains use entries outside the derived structure:\n" +
                                                    MaskToString(d.mask));
      }
      d.message = "given gains";
      break;
    case DesignMode::kEigenvalues:
      for (const std::complex<double>& p : controller.eigenvalues) {
        if (p.real() >= 0.0) d.unstable_requested_poles.push_back(p);
      }
      if (full) {
        try {
          d.placement = PlacePoles(A, B, controller.eigenvalues, options.placement);
        } catch (const UncontrollableModeError& e) {
          throw InputError(controller.mode_where, e.what());
        } catch (const std::invalid_argument& e) {
          throw InputError(controller.mode_where, e.what());
        }
        // Its message starts "pole placement failed:"; K is NaN and must not go further.
        if (!d.placement->success) throw InputError(controller.mode_where, d.placement->message);
        d.K = d.placement->K;
        d.message = d.placement->message;
      } else {
        d.structured = PlaceStructured(A, B, d.mask, controller.eigenvalues, options.structured);
        d.K = d.structured->K;
        d.message = d.structured->message;
        if (!d.structured->reachable) {
          d.accepted = options.allow_approximate;
          d.message = "the requested spectrum is not reachable with this structure; closest "
                      "achieved: " + d.message;
        }
      }
      break;
    case DesignMode::kPick: {
      const Eigen::MatrixXd start = Eigen::MatrixXd::Zero(m, n);
      d.pick = PickGains(A, B, d.mask, start, controller.pick);
      d.K = d.pick->K;
      d.accepted = d.pick->bounds_respected;
      d.message = d.pick->message;
      break;
    }
  }
  if (!d.K.allFinite()) {
    const char* stage = controller.mode == DesignMode::kGains  ? "given gains"
                        : controller.mode == DesignMode::kPick ? "gain pick"
                        : full                                 ? "pole placement"
                                                               : "structured placement";
    throw InputError(controller.mode_where,
                     std::string(stage) + ": the gain K has a non-finite entry");
  }
  d.A_C = A - B * d.K;
  d.spectrum = analysis::ComputeSpectrum(d.A_C);
  return d;
}

namespace {

std::string DesignUnstablePolesWarning(const std::vector<std::complex<double>>& poles) {
  std::string list;
  for (const auto& p : poles) list += (list.empty() ? "" : ", ") + analysis::EigenvalueToString(p);
  return "requested spectrum is unstable (Re >= 0): " + list +
         "; the closed loop is not asymptotically stable and cannot be certified";
}

std::string DesignSchurPathWarning(const PolePlacementResult& r) {
  std::string line = "pole placement used the Schur method (" + r.fallback_reason + ")";
  line += r.defective ? "; the closed loop is not diagonalisable, kappa(X) = inf"
                      : fmt::format("; kappa(X) = {:.3g}", r.eigenvector_condition);
  for (const RepeatedPoleStructure& p : r.repeated_poles) {
    line += fmt::format("; pole {}{} x{}: {} Jordan block{}", analysis::EigenvalueToString(p.pole),
                        p.pole.imag() != 0 ? " (and conjugate)" : "", p.algebraic_multiplicity,
                        p.geometric_multiplicity, p.geometric_multiplicity == 1 ? "" : "s");
    if (!p.jordan_block_sizes.empty()) line += fmt::format(" of size {}", fmt::join(p.jordan_block_sizes, ", "));
  }
  line += fmt::format(" (rank tolerance {:.3g}); poles of a size-k block are sensitive like eps^(1/k)",
                      r.jordan_rank_tolerance);
  return line;
}

}  // namespace

std::vector<std::string> DesignWarnings(const Design& d) {
  std::vector<std::string> warnings;
  if (!d.unstable_requested_poles.empty()) warnings.push_back(DesignUnstablePolesWarning(d.unstable_requested_poles));
  if (d.placement && d.placement->path == PlacementPath::kSchur) warnings.push_back(DesignSchurPathWarning(*d.placement));
  return warnings;
}

std::vector<std::string> PlacementWarnings(const PolePlacementResult& result) {
  std::vector<std::string> warnings;
  if (!result.unstable_requested.empty()) warnings.push_back(DesignUnstablePolesWarning(result.unstable_requested));
  if (result.path == PlacementPath::kSchur) warnings.push_back(DesignSchurPathWarning(result));
  return warnings;
}

}  // namespace stabilis::design
