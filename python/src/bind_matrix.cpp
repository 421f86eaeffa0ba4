// Matrix-level numerics, in python-control / scipy's conventions where those exist:
//   place(A, B, poles, method)      design::PlacePoles (KNV / Tits–Yang, Schur fallback)
//   shifted_lyap(A_C, S, psi)       certify::SolveShiftedLyapunov: A_Cᵀ R + R A_C + ψ R = −S
//   _dlyap(A, Q)                    python-control's dlyap, A X Aᵀ − X + Q = 0 (certify::SolveShiftedStein
//                                   with Φ = Aᵀ, ψ = 0); the Python front raises on no solution
//   _lyap(A, Q)                     python-control's lyap, A X + X Aᵀ + Q = 0 (= the above with
//                                   A_C = Aᵀ, ψ = 0); the Python front raises on no solution
//   ctrb(A, B), controllability(A, B)
// The numerics run with the GIL released.
#include <fmt/core.h>
#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <chrono>

#include "bindings.hpp"
#include "convert.hpp"
#include "stabilis/analysis/controllability.hpp"
#include "stabilis/analysis/spectrum.hpp"
#include "stabilis/certify/lyapunov.hpp"
#include "stabilis/certify/stein.hpp"
#include "stabilis/design/pole_placement.hpp"

namespace stabilis::python {
namespace {

design::PolePlacementResult Place(const py::handle& A_in, const py::handle& B_in, const py::handle& poles_in,
                                  const std::string& method, int max_iterations, double tolerance) {
  const Eigen::MatrixXd A = ToSquareMatrix(A_in, "A");
  const Eigen::MatrixXd B = ToMatrix(B_in, "B", /*allow_vector=*/true);
  const Eigen::VectorXcd poles = ToComplexVector(poles_in, "poles");
  if (B.rows() != A.rows()) {
    throw py::value_error(fmt::format("B must have {} rows like A, got shape ({}, {})", A.rows(), B.rows(), B.cols()));
  }
  if (poles.size() != A.rows()) {
    throw py::value_error(fmt::format("place needs {} poles (one per state), got {}", A.rows(), poles.size()));
  }
  design::PolePlacementOptions options;
  if (!design::StringToPolePlacementMethod(method, &options.method)) {
    throw py::value_error(fmt::format("method must be 'YT' (Tits-Yang) or 'KNV0', got '{}'", method));
  }
  options.max_iterations = max_iterations;
  options.tolerance = tolerance;
  py::gil_scoped_release release;
  return design::PlacePoles(A, B, poles, options);
}

// ValueError unless S (named s_name) has the shape of the square A (named a_name).
void RequireShapeOf(const Eigen::MatrixXd& A, const Eigen::MatrixXd& S, const char* a_name, const char* s_name) {
  if (S.rows() != A.rows() || S.cols() != A.cols()) {
    throw py::value_error(fmt::format("{} must be {}x{} like {}, got shape ({}, {})", s_name, A.rows(), A.cols(), a_name,
                                      S.rows(), S.cols()));
  }
}

certify::LyapunovSolution SolveShifted(const py::handle& A_in, const py::handle& S_in, double psi, const char* a_name,
                                       const char* s_name, bool transpose_a, bool estimate_sep = true) {
  Eigen::MatrixXd A = ToSquareMatrix(A_in, a_name);
  if (transpose_a) A.transposeInPlace();
  Eigen::MatrixXd S = S_in.is_none() ? Eigen::MatrixXd::Identity(A.rows(), A.rows()) : ToMatrix(S_in, s_name);
  RequireShapeOf(A, S, a_name, s_name);
  const double norm = S.norm();
  const double asymmetry = norm > 0 ? (S - S.transpose()).norm() / norm : 0.0;
  if (asymmetry > certify::LyapunovSymmetryTolerance(S.rows())) {
    throw py::value_error(fmt::format("{0} must be symmetric (to rounding): ||{0} - {0}^T||_F / ||{0}||_F = {1:.3g}",
                                      s_name, asymmetry));
  }
  certify::LyapunovOptions options;
  options.estimate_sep = estimate_sep;
  py::gil_scoped_release release;
  return certify::SolveShiftedLyapunov(A, S, psi, options);
}

void BindPlacement(py::module_& m) {
  using design::PolePlacementResult;
  py::class_<PolePlacementResult>(m, "PlacementResult",
                                  "Result of place(): K with u = -K x, and how well the poles were placed.")
      .def_property_readonly("K", [](const PolePlacementResult& r) { return ToNumpy(r.K); }, "gain, m x n, u = -K x")
      .def_property_readonly("gain_matrix", [](const PolePlacementResult& r) { return ToNumpy(r.K); },
                             "K, under scipy.signal.place_poles's name")
      .def_property_readonly("requested_poles", [](const PolePlacementResult& r) { return ToNumpy(r.requested); })
      .def_property_readonly("computed_poles", [](const PolePlacementResult& r) { return ToNumpy(r.achieved); },
                             "eig(A - B K), matched one-to-one to requested_poles")
      .def_readonly("pole_error", &PolePlacementResult::max_relative_pole_error,
                    "max_j |achieved_j - requested_j| / max(|requested_j|, 1)")
      .def_readonly("eigenvector_condition", &PolePlacementResult::eigenvector_condition,
                    "2-norm condition number kappa(X) of the closed-loop eigenvectors (inf when defective)")
      .def_readonly("nb_iter", &PolePlacementResult::iterations, "sweeps of the start that was kept")
      .def_readonly("converged", &PolePlacementResult::converged)
      .def_readonly("success", &PolePlacementResult::success, "False: both paths failed numerically (K is NaN)")
      .def_property_readonly("path", [](const PolePlacementResult& r) { return std::string(design::ToString(r.path)); },
                             "'eigenvectors' (KNV/YT) or 'schur' (the fallback for defective requests)")
      .def_readonly("fallback_reason", &PolePlacementResult::fallback_reason)
      .def_readonly("defective", &PolePlacementResult::defective)
      .def_readonly("unstable_requested", &PolePlacementResult::unstable_requested)
      .def_readonly("message", &PolePlacementResult::message)
      .def("__repr__", [](const PolePlacementResult& r) { return "<PlacementResult " + r.BriefReport() + ">"; });

  m.def("place", &Place, py::arg("A"), py::arg("B"), py::arg("poles"), py::arg("method") = "YT",
        py::arg("max_iterations") = 100, py::arg("tolerance") = 1e-4,
        R"doc(Places the poles of A - B K; returns a PlacementResult.

The same methods as scipy.signal.place_poles ('YT' Tits-Yang, 'KNV0') and the same sign as
python-control's place (u = -K x). Differences: a pole may be repeated more than rank(B) times
(the request goes to a Schur-form placement and the result is defective: eigenvector_condition
inf), and the poles achieved are returned matched to the request with their relative error.
Raises ValueError for wrong shapes or poles not closed under conjugation, and
UncontrollableModeError when an uncontrollable mode of (A, B) is not requested.)doc");
}

void BindLyapunov(py::module_& m) {
  using certify::LyapunovSolution;
  py::class_<LyapunovSolution>(m, "LyapunovSolution",
                               "Solution of A_C^T R + R A_C + psi R = -S with its accuracy figures.")
      .def_property_readonly("R", [](const LyapunovSolution& s) { return ToNumpy(s.R); }, "n x n symmetric (empty without a solution)")
      .def_property_readonly("status", [](const LyapunovSolution& s) { return certify::LyapunovStatusToString(s.status); },
                             "'ok', 'no_solution', 'ill_conditioned' or 'failed'")
      .def_property_readonly("ok", &LyapunovSolution::ok)
      .def_property_readonly("usable", &LyapunovSolution::usable,
                             "ok, or ill-conditioned with a forward error estimate below 1e-8")
      .def_readonly("psi_max", &LyapunovSolution::psi_max, "-2 max Re eig(A_C): the solution exists for psi < psi_max")
      .def_readonly("spectral_abscissa", &LyapunovSolution::spectral_abscissa)
      .def_readonly("sep", &LyapunovSolution::sep_estimate, "sep(A~^T, -A~) in the 2-norm over symmetric X, A~ = A_C + psi/2 I: 1 / lambda_max(H), A~^T H + H A~ = -I "
                    "(Hewer & Kenney 1988), so ||R||_2 <= ||S||_2 / sep")
      .def_readonly("condition", &LyapunovSolution::condition_estimate)
      .def_readonly("residual", &LyapunovSolution::scaled_residual,
                    "||A_C^T R + R A_C + psi R + S||_F / ((2||A_C||_F + |psi|) ||R||_F + ||S||_F)")
      .def_readonly("forward_error", &LyapunovSolution::forward_error_estimate, "estimate of ||R - R_exact||_F / ||R||_F")
      .def_readonly("refinement_steps", &LyapunovSolution::refinement_steps)
      .def_readonly("balanced", &LyapunovSolution::balanced)
      .def_property_readonly("method", [](const LyapunovSolution& s) { return certify::LyapunovMethodToString(s.method_used); })
      .def_readonly("message", &LyapunovSolution::message)
      .def_readonly("note", &LyapunovSolution::note)
      .def("__repr__", [](const LyapunovSolution& s) { return "<LyapunovSolution " + s.BriefReport() + ">"; });

  m.def(
      "shifted_lyap",
      [](const py::handle& A_C, const py::handle& S, double psi, bool estimate_sep) {
        return SolveShifted(A_C, S, psi, "A_C", "S", false, estimate_sep);
      },
      py::arg("A_C"), py::arg("S") = py::none(), py::arg("psi") = 0.0, py::kw_only(), py::arg("estimate_sep") = true,
      R"doc(Solves Stabilis's shifted Lyapunov equation A_C^T R + R A_C + psi R = -S (S = I by default).

Bartels-Stewart on the balanced real Schur form, with iterative refinement when needed. Returns a
LyapunovSolution; numerical trouble (no solution because some Re eig(A_C) >= -psi/2, an
ill-conditioned equation) is its status, not an exception. S must be symmetric to rounding.
estimate_sep=False skips sep and the condition (one extra triangular solve and a Lanczos run): then sep,
condition and forward_error are NaN and refinement runs only when LAPACK rescaled.)doc");
  m.def(
      "_lyap", [](const py::handle& A, const py::handle& Q) { return SolveShifted(A, Q, 0.0, "A", "Q", true); },
      py::arg("A"), py::arg("Q"));
  // python-control's dlyap(A, Q): A X Aᵀ − X + Q = 0, the Stein solver with Φ = Aᵀ, γ = 1 (ψ = 0).
  m.def(
      "_dlyap",
      [](const py::handle& A_in, const py::handle& Q_in) {
        Eigen::MatrixXd A = ToSquareMatrix(A_in, "A");
        const Eigen::MatrixXd Q = ToMatrix(Q_in, "Q");
        RequireShapeOf(A, Q, "A", "Q");
        A.transposeInPlace();
        certify::SteinSolution s;
        {
          py::gil_scoped_release release;
          s = certify::SolveShiftedStein(A, Q, 0.0, 1.0);
        }
        py::dict d;
        d["X"] = ToNumpy(s.R);
        d["status"] = certify::SteinStatusToString(s.status);
        d["message"] = s.message;
        d["spectral_radius"] = s.spectral_radius;
        d["residual"] = s.scaled_residual;
        d["refinement_steps"] = s.refinement_steps;
        return d;
      },
      py::arg("A"), py::arg("Q"));
}

}  // namespace

py::dict ControllabilityReportToPython(const analysis::ControllabilityReport& r) {
  py::dict d;
  d["controllable"] = r.controllable;
  d["n"] = r.n;
  d["m"] = r.m;
  d["tests_disagree"] = r.tests_disagree;
  d["nearly_uncontrollable"] = r.nearly_uncontrollable;
  d["distance_to_uncontrollability"] = r.distance_to_uncontrollability;
  d["distance_measure"] = std::string(analysis::ToString(r.distance_measure));
  d["distance_threshold"] = r.distance_threshold;
  py::dict kalman;
  kalman["rank"] = r.kalman.rank;
  kalman["singular_values"] = ToNumpy(r.kalman.singular_values);
  kalman["tolerance"] = r.kalman.tolerance;
  d["kalman"] = kalman;
  py::dict staircase;
  staircase["controllable_dimension"] = r.staircase.controllable_dimension;
  staircase["block_sizes"] = r.staircase.block_sizes;
  staircase["controllability_indices"] = r.staircase.controllability_indices;
  staircase["tolerance"] = r.staircase.tolerance;
  staircase["uncontrollable_eigenvalues"] = ToNumpy(r.staircase.uncontrollable_eigenvalues);
  d["staircase"] = staircase;
  py::dict pbh;
  pbh["margin"] = r.pbh.margin;
  pbh["worst_eigenvalue"] = r.pbh.worst_eigenvalue;
  pbh["distance_estimate"] = r.pbh.distance_estimate;
  pbh["distance_minimizer"] = r.pbh.distance_minimizer;
  pbh["refined"] = r.pbh.refined;
  d["pbh"] = pbh;
  return d;
}

void BindMatrix(py::module_& m) {
  BindPlacement(m);
  // For tools/bench/python_bench.py: seconds per PlacePoles call in C++ alone (the binding's
  // overhead is a Python call's time minus this).
  m.def(
      "_time_place_native",
      [](const py::handle& A_in, const py::handle& B_in, const py::handle& poles_in, int repeats) {
        const Eigen::MatrixXd A = ToSquareMatrix(A_in, "A"), B = ToMatrix(B_in, "B", true);
        const Eigen::VectorXcd poles = ToComplexVector(poles_in, "poles");
        py::gil_scoped_release release;
        const auto start = std::chrono::steady_clock::now();
        double sink = 0;
        for (int k = 0; k < repeats; ++k) sink += design::PlacePoles(A, B, poles).K(0, 0);
        const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
        return std::make_pair(elapsed.count() / std::max(repeats, 1), sink);
      },
      py::arg("A"), py::arg("B"), py::arg("poles"), py::arg("repeats"));
  BindLyapunov(m);
  m.def(
      "ctrb",
      [](const py::handle& A, const py::handle& B) {
        return ToNumpy(analysis::ControllabilityMatrix(ToSquareMatrix(A, "A"), ToMatrix(B, "B", true)));
      },
      py::arg("A"), py::arg("B"), "The controllability matrix [B, AB, ..., A^(n-1) B] (python-control's ctrb).");
  m.def(
      "_controllability",
      [](const py::handle& A_in, const py::handle& B_in) {
        const Eigen::MatrixXd A = ToSquareMatrix(A_in, "A"), B = ToMatrix(B_in, "B", true);
        analysis::ControllabilityReport report;
        {
          py::gil_scoped_release release;
          report = analysis::AnalyzeControllability(A, B);
        }
        return ControllabilityReportToPython(report);
      },
      py::arg("A"), py::arg("B"));
}

}  // namespace stabilis::python
