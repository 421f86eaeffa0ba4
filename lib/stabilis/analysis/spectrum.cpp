#include "stabilis/analysis/spectrum.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "stabilis/model/error.hpp"

// LAPACKE declares complex routines too; make it use std::complex instead of C99 _Complex
// (lapack.h keeps these macros if they are defined before it is included).
#include <complex>
#define lapack_complex_float std::complex<float>
#define lapack_complex_double std::complex<double>
#include <lapacke.h>

namespace stabilis::analysis {
namespace {

void ThrowInput(const std::string& message) {
  throw InputError(SourcePosition{}, "ComputeSpectrum: " + message);
}

// Exact pre-order: Re ascending, then |Im| ascending, then +Im before −Im.
bool ModeBefore(const Mode& a, const Mode& b) {
  const double ra = a.eigenvalue.real(), rb = b.eigenvalue.real();
  if (ra != rb) return ra < rb;
  const double ia = std::abs(a.eigenvalue.imag()), ib = std::abs(b.eigenvalue.imag());
  if (ia != ib) return ia < ib;
  return a.eigenvalue.imag() > b.eigenvalue.imag();
}

// Order inside a group of real parts tied up to roundoff: |Im| ascending, then Re (keeps each
// exact conjugate pair adjacent when two pairs share |Im|), then +Im before −Im.
bool TiedModeBefore(const Mode& a, const Mode& b) {
  const double ia = std::abs(a.eigenvalue.imag()), ib = std::abs(b.eigenvalue.imag());
  if (ia != ib) return ia < ib;
  if (a.eigenvalue.real() != b.eigenvalue.real()) return a.eigenvalue.real() < b.eigenvalue.real();
  return a.eigenvalue.imag() > b.eigenvalue.imag();
}

// Sorts modes in the documented order: real parts within `tie` of the smallest real part of
// their group count as equal, so the order does not depend on roundoff (reports stay stable
// across machines and BLAS builds).
void SortModes(std::vector<Mode>& modes, double tie) {
  std::sort(modes.begin(), modes.end(), ModeBefore);
  std::size_t begin = 0;
  while (begin < modes.size()) {
    std::size_t end = begin + 1;
    while (end < modes.size() && modes[end].eigenvalue.real() - modes[begin].eigenvalue.real() <= tie) ++end;
    std::sort(modes.begin() + static_cast<std::ptrdiff_t>(begin), modes.begin() + static_cast<std::ptrdiff_t>(end),
              TiedModeBefore);
    begin = end;
  }
}

}  // namespace

std::string EigenvalueToString(std::complex<double> z) {
  if (z.imag() == 0) return fmt::format("{:.6g}", z.real());
  return fmt::format("{:.6g} {} {:.6g}i", z.real(), z.imag() < 0 ? '-' : '+', std::abs(z.imag()));
}

std::string SpectrumInfoToString(SpectrumInfo info) {
  switch (info) {
    case SpectrumInfo::kSuccess:
      return "success";
    case SpectrumInfo::kNoConvergence:
      return "no_convergence";
  }
  return "unknown";
}

bool StringToSpectrumInfo(const std::string& text, SpectrumInfo* out) {
  for (SpectrumInfo i : {SpectrumInfo::kSuccess, SpectrumInfo::kNoConvergence}) {
    if (text == SpectrumInfoToString(i)) {
      *out = i;
      return true;
    }
  }
  return false;
}

Eigen::VectorXcd Spectrum::Eigenvalues() const {
  Eigen::VectorXcd values(static_cast<Eigen::Index>(modes.size()));
  for (std::size_t i = 0; i < modes.size(); ++i) values(static_cast<Eigen::Index>(i)) = modes[i].eigenvalue;
  return values;
}

double SpectrumTieTolerance(const Eigen::MatrixXd& A) {
  return 8.0 * static_cast<double>(A.rows()) * std::numeric_limits<double>::epsilon() * A.norm();
}

Mode MakeMode(std::complex<double> eigenvalue) {
  Mode mode;
  mode.eigenvalue = eigenvalue;
  const double re = eigenvalue.real();
  mode.natural_frequency = std::abs(eigenvalue);
  mode.damping_ratio = mode.natural_frequency > 0 ? -re / mode.natural_frequency : 0.0;
  mode.time_constant = re != 0 ? 1.0 / std::abs(re) : std::numeric_limits<double>::infinity();
  return mode;
}

Spectrum ComputeSpectrum(const Eigen::MatrixXd& A) {
  if (A.rows() == 0 || A.cols() == 0) ThrowInput("expected a non-empty square matrix A, found 0 rows or columns");
  if (A.rows() != A.cols()) {
    ThrowInput("expected a square matrix A, found " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  }
  if (!A.allFinite()) ThrowInput("A has a non-finite (NaN or Inf) entry");

  const lapack_int n = static_cast<lapack_int>(A.rows());
  Eigen::MatrixXd work = A;  // DGEEV overwrites its input; column-major like Eigen's default
  Eigen::VectorXd wr(n), wi(n);
  double no_vectors = 0;  // VL/VR are not referenced with JOBVL = JOBVR = 'N'
  const lapack_int status = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', n, work.data(), n, wr.data(), wi.data(),
                                          &no_vectors, 1, &no_vectors, 1);

  Spectrum spectrum;
  // status > 0: eigenvalues status+1..n (1-based) converged, the others did not.
  lapack_int first = 0;
  if (status != 0) {
    spectrum.info = SpectrumInfo::kNoConvergence;
    first = status > 0 ? status : n;
  }
  spectrum.modes.reserve(static_cast<std::size_t>(n - first));
  for (lapack_int i = first; i < n; ++i) {
    if (wi(i) > 0 && i + 1 < n) {
      // DGEEV returns a pair as (wr, wi), (wr, −wi); store it as exact conjugates.
      spectrum.modes.push_back(MakeMode({wr(i), wi(i)}));
      spectrum.modes.push_back(MakeMode({wr(i), -wi(i)}));
      ++i;
    } else {
      spectrum.modes.push_back(MakeMode({wr(i), wi(i)}));
    }
  }
  SortModes(spectrum.modes, SpectrumTieTolerance(A));
  spectrum.spectral_abscissa = -std::numeric_limits<double>::infinity();
  for (const Mode& mode : spectrum.modes) {
    spectrum.spectral_abscissa = std::max(spectrum.spectral_abscissa, mode.eigenvalue.real());
  }
  return spectrum;
}

}  // namespace stabilis::analysis
