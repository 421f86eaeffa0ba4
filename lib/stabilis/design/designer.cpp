#include "stabilis/design/designer.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <string>

namespace stabilis::design {
namespace {

std::string DesignerName(const std::vector<std::string>& names, Eigen::Index k, const char* prefix) {
  if (k < static_cast<Eigen::Index>(names.size())) return names[static_cast<std::size_t>(k)];
  return prefix + std::to_string(k + 1);
}

std::string DesignerJoin(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t k = 0; k < items.size(); ++k) {
    out += (k == 0 ? "" : k + 1 == items.size() ? " and " : ", ") + items[k];
  }
  return out;
}

// The states a mode μ of (A, B) that no input moves lives in: the left null vector w of
// [A − μI, B] (wᴴA = μwᴴ, wᴴB = 0, so wᴴx evolves as e^(μt) whatever u does); its entries
// of at least a tenth of the largest name the states.
std::vector<std::string> DesignerModeStates(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                            std::complex<double> mu, const std::vector<std::string>& names) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXcd M(n, n + m);
  M.leftCols(n) = A.cast<std::complex<double>>() - mu * Eigen::MatrixXcd::Identity(n, n);
  M.rightCols(m) = B.cast<std::complex<double>>();
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M, Eigen::ComputeFullU);
  const Eigen::VectorXcd w = svd.matrixU().col(n - 1);
  const double largest = w.cwiseAbs().maxCoeff();
  std::vector<std::string> states;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (std::abs(w(k)) >= 0.1 * largest) states.push_back(DesignerName(names, k, "x"));
  }
  return states;
}

std::string DesignerMaskText(const GainMask& mask, const DesignOptions& options) {
  return MaskToText(mask, options.state_names, options.input_names);
}

}  // namespace

std::string DescribeUncontrollableModes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                        const Eigen::VectorXcd& modes, const std::vector<std::string>& state_names,
                                        const std::vector<std::string>& input_names) {
  std::vector<std::string> inputs, parts;
  for (Eigen::Index j = 0; j < B.cols(); ++j) inputs.push_back(DesignerName(input_names, j, "u"));
  for (const std::complex<double>& mu : modes) {
    if (mu.imag() < 0) continue;  // a conjugate pair once
    parts.push_back(fmt::format("the mode at {}{} of {}", analysis::EigenvalueToString(mu),
                                mu.imag() > 0 ? " (and its conjugate)" : "",
                                DesignerJoin(DesignerModeStates(A, B, mu, state_names))));
  }
  return fmt::format("no input ({}) moves {}", DesignerJoin(inputs), DesignerJoin(parts));
}

Design DesignController(const ControllerSpec& controller, const Eigen::MatrixXd& A,
                        const Eigen::MatrixXd& B, const DesignOptions& options) {
  Design d;
  d.controller = controller;
  const int m = static_cast<int>(B.cols()), n = static_cast<int>(A.rows());
  switch (controller.structure) {
    case StructureKind::kMask: d.mask = controller.mask; break;
    case StructureKind::kFull: d.mask = FullMask(m, n); break;
    case StructureKind::kAuto:
      d.mask = AutoMask(A, B, &d.mask_rule, options.state_names, options.input_names);
      break;
  }
  const bool full = d.mask.all();

  switch (controller.mode) {
    case DesignMode::kGains:
      d.K = controller.gains;
      if (!RespectsMask(d.K, d.mask)) {
        throw InputError(controller.mode_where,
                         "the gains use entries outside the controller's structure (" + DesignerMaskText(d.mask, options) + ")");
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
          bool unstable = false;
          for (const std::complex<double>& mu : e.modes()) unstable = unstable || mu.real() >= 0;
          const bool several = e.modes().size() > 1 && !(e.modes().size() == 2 && e.modes()(0).imag() != 0);
          throw UncontrollablePlantError(
              controller.mode_where,
              "the plant is not controllable at its operating point: " +
                  DescribeUncontrollableModes(A, B, e.modes(), options.state_names, options.input_names) +
                  (several ? ", and the requested eigenvalues do not include them" : ", and the requested eigenvalues do not include it") +
                  (unstable ? "; a mode with Re >= 0 that no input moves: no state feedback can stabilise the plant"
                            : several ? "; list them among the eigenvalues to keep them, or add an input that reaches them"
                                      : "; list it among the eigenvalues to keep it, or add an input that reaches it"));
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
        // The placement names the mask by index ("u1 <- x1"): say it in the spec's names, in the
        // design's message and in the placement's own (design.json's structured_placement).
        const std::string indexed = "mask " + MaskToString(d.mask);
        const std::string named = "the structure (" + DesignerMaskText(d.mask, options) + ")";
        for (std::string* message : {&d.structured->message, &d.message}) {
          if (const std::size_t at = message->find(indexed); at != std::string::npos) {
            message->replace(at, indexed.size(), named);
          }
        }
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
