// Turns a spec's `controller` section into gains K and the closed loop A_C = A − B K
// (Rubio 2018 eqs. (2), (7), (10)-(14)), dispatching to the mode the spec names:
//   gains        given K, checked against the mask;
//   eigenvalues  full K: robust placement (Tits–Yang); masked K: least squares (Ceres);
//   pick         optimise structured gains (NLopt).
// The result records how K was obtained, so design.json and reports can say so.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "stabilis/analysis/spectrum.hpp"
#include "stabilis/design/controller_spec.hpp"
#include "stabilis/design/pick.hpp"
#include "stabilis/design/pole_placement.hpp"
#include "stabilis/design/structured_placement.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::design {

struct DesignOptions {
  bool allow_approximate = false;  // accept an unreachable structured spectrum's closest K
  // The spec's state and input names, for messages (empty: x1…xn, u1…um).
  std::vector<std::string> state_names, input_names;
  StructuredPlacementOptions structured;
  PolePlacementOptions placement;
};

struct Design {
  ControllerSpec controller;
  GainMask mask;               // resolved (full / auto / given)
  std::string mask_rule;       // for auto: the rule and what it did
  Eigen::MatrixXd K;           // m×n, u = u* − K (x − x*)
  Eigen::MatrixXd A_C;         // A − B K
  analysis::Spectrum spectrum;  // of A_C
  std::optional<PolePlacementResult> placement;     // eigenvalues, full mask
  std::optional<StructuredPlacementResult> structured;  // eigenvalues, masked
  std::optional<PickResult> pick;
  // False when the requested spectrum was not reached (structured, not allowed approximate)
  // or pick found no feasible design: the CLI exits 1.
  bool accepted = true;
  std::string message;  // one line for people
  // Warning data (mode eigenvalues): the requested eigenvalues with Re λ ≥ 0. The closed loop
  // then cannot be asymptotically stable and no certificate exists; the design still runs.
  std::vector<std::complex<double>> unstable_requested_poles;
};

// A negative verdict on the request, not a mistake in it: the plant has a mode that no input
// moves (uncontrollable at the operating point) and the requested eigenvalues do not include it,
// so no gain meets the request. The message names the mode and the states it lives in, in the
// spec's names. It is an InputError (the position of the eigenvalues entry) so that callers
// that catch input errors still do; the CLI tells it apart and exits 1, not 2.
class UncontrollablePlantError : public InputError {
 public:
  using InputError::InputError;
};

// "no input (u) moves the mode at -2 of x2" for the uncontrollable `modes` of (A, B), in the
// spec's names (empty: x1…, u1…): each mode with the states its left null vector w of
// [A − μI, B] weighs (|w_k| ≥ max|w|/10; wᴴx evolves as e^(μt) whatever the input does).
std::string DescribeUncontrollableModes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                        const Eigen::VectorXcd& modes, const std::vector<std::string>& state_names,
                                        const std::vector<std::string>& input_names);

// @throws UncontrollablePlantError for an uncontrollable mode that is not requested.
// @throws InputError for inconsistent requests, and for a gain computation that failed
//         numerically (message "pole placement failed: ...", or "<stage>: the gain K has a
//         non-finite entry"), with the position of the controller section. A NaN gain never
//         leaves this function.
Design DesignController(const ControllerSpec& controller, const Eigen::MatrixXd& A,
                        const Eigen::MatrixXd& B, const DesignOptions& options = {});

// One line per condition a user should be warned about, for the CLI / report to print after
// the design: an unstable requested spectrum (the poles listed), and a pole placement that
// took the Schur path (why, κ(X), and the Jordan structure of each repeated pole). Empty if none.
std::vector<std::string> DesignWarnings(const Design& design);

// The same lines for a bare full-state placement (`stabilis place`): the unstable requested poles
// (result.unstable_requested) and the Schur path, worded as DesignWarnings words them.
std::vector<std::string> PlacementWarnings(const PolePlacementResult& result);

}  // namespace stabilis::design
