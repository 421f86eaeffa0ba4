// Eigen's dense module with its decompositions instantiated once, in the library.
//
// Include this instead of <Eigen/Dense> (or <Eigen/SVD>, <Eigen/Eigenvalues>, ...). The
// decompositions Stabilis uses on MatrixXd and MatrixXcd are declared `extern template` here and
// instantiated in dense_instantiations_*.cpp, so a translation unit that solves, decomposes or
// takes eigenvalues no longer compiles the algorithm itself: the build was instantiation-bound
// (issue #19; tools/compile_times measures it). Member templates — the `compute(EigenBase<T>)`
// that the eigen- and Schur solvers and the Cholesky factorizations do their work in — are
// declared for a MatrixXd / MatrixXcd argument: pass those rather than an expression to share
// the library's copy (an expression argument compiles a private one, as before, and is correct).
//
// Only where the code is compiled changes, never what it computes.
#pragma once

#include <Eigen/Dense>

// What is instantiated: the decompositions the library uses, on the matrix types it uses them on
// (each costs 2-9 CPU s to compile on its own, so one that is used in a single unit is left out:
// FullPivLU, and the complex HouseholderQR and CompleteOrthogonalDecomposition).
#define STABILIS_EIGEN_REAL(X)                                                            \
  X(class Eigen::JacobiSVD<Eigen::MatrixXd>)                                              \
  X(class Eigen::HouseholderQR<Eigen::MatrixXd>)                                          \
  X(class Eigen::ColPivHouseholderQR<Eigen::MatrixXd>)                                    \
  X(class Eigen::PartialPivLU<Eigen::MatrixXd>)                                           \
  X(class Eigen::HessenbergDecomposition<Eigen::MatrixXd>)                                \
  X(class Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>)                        \
  X(class Eigen::EigenSolver<Eigen::MatrixXd>)                                            \
  X(class Eigen::RealSchur<Eigen::MatrixXd>)                                              \
  X(class Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>)                                 \
  X(class Eigen::LLT<Eigen::MatrixXd>)                                                    \
  X(class Eigen::LDLT<Eigen::MatrixXd>)                                                   \
  X(Eigen::EigenSolver<Eigen::MatrixXd>&                                                  \
        Eigen::EigenSolver<Eigen::MatrixXd>::compute<Eigen::MatrixXd>(                    \
            const Eigen::EigenBase<Eigen::MatrixXd>&, bool))                              \
  X(Eigen::RealSchur<Eigen::MatrixXd>&                                                    \
        Eigen::RealSchur<Eigen::MatrixXd>::compute<Eigen::MatrixXd>(                      \
            const Eigen::EigenBase<Eigen::MatrixXd>&, bool))                              \
  X(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>&                                       \
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>::compute<Eigen::MatrixXd>(         \
            const Eigen::EigenBase<Eigen::MatrixXd>&, int))                               \
  X(Eigen::LLT<Eigen::MatrixXd>& Eigen::LLT<Eigen::MatrixXd>::compute<Eigen::MatrixXd>(   \
      const Eigen::EigenBase<Eigen::MatrixXd>&))                                          \
  X(Eigen::LDLT<Eigen::MatrixXd>& Eigen::LDLT<Eigen::MatrixXd>::compute<Eigen::MatrixXd>( \
      const Eigen::EigenBase<Eigen::MatrixXd>&))

#define STABILIS_EIGEN_COMPLEX(X)                                               \
  X(class Eigen::JacobiSVD<Eigen::MatrixXcd>)                                   \
  X(class Eigen::ColPivHouseholderQR<Eigen::MatrixXcd>)                         \
  X(class Eigen::PartialPivLU<Eigen::MatrixXcd>)                                \
  X(class Eigen::HessenbergDecomposition<Eigen::MatrixXcd>)                     \
  X(class Eigen::ComplexSchur<Eigen::MatrixXcd>)                                \
  X(class Eigen::ComplexEigenSolver<Eigen::MatrixXcd>)                          \
  X(Eigen::ComplexSchur<Eigen::MatrixXcd>&                                      \
        Eigen::ComplexSchur<Eigen::MatrixXcd>::compute<Eigen::MatrixXcd>(       \
            const Eigen::EigenBase<Eigen::MatrixXcd>&, bool))                   \
  X(Eigen::ComplexEigenSolver<Eigen::MatrixXcd>&                                \
        Eigen::ComplexEigenSolver<Eigen::MatrixXcd>::compute<Eigen::MatrixXcd>( \
            const Eigen::EigenBase<Eigen::MatrixXcd>&, bool))

// dense_instantiations_*.cpp include this header too: an explicit instantiation definition may
// follow its declaration.
#define STABILIS_EIGEN_EXTERN(...) extern template __VA_ARGS__;
STABILIS_EIGEN_REAL(STABILIS_EIGEN_EXTERN)
STABILIS_EIGEN_COMPLEX(STABILIS_EIGEN_EXTERN)
#undef STABILIS_EIGEN_EXTERN
