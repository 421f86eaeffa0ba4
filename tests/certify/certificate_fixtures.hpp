// The PEM fuel cell of Rubio 2018 (Section 4.1) as a ClosedLoopModel, with its data as exact
// rationals, and the same right-hand side written out in plain C++ for independent checks; and
// the scalar ẋ = x² + u, whose regions are known in closed form.
#pragma once

#include <ginac/ginac.h>

#include "stabilis/certify/region.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify::testing {

struct FuelCellData {
  // Rm = 8.3144, Tm = 353, VA = 6.495, VC = 12.96, Nm = 35, Fm = 96485, Ac = 136.7, Pop = 101000.
  GiNaC::numeric Rm{83144, 10000}, Tm{353}, VA{6495, 1000}, VC{1296, 100}, Nm{35}, Fm{96485}, Ac{1367, 10},
      Pop{101000};
  GiNaC::numeric a() const { return Rm * Tm / VA; }
  GiNaC::numeric c() const { return Rm * Tm / VC; }
  GiNaC::numeric KrAc() const { return Nm / (4 * Fm) * Ac; }
};

// ẋ1 = a·u1 − a·2KrAc·u3 + a·(−u1/Pop + 2KrAc·u3/Pop)·x1
// ẋ2 = c·u2 − c·KrAc·u3 + c·(−u2/Pop + KrAc·u3/Pop)·x2
// ẋ3 = c·2KrAc·u3 + c·(−u2/Pop − 2KrAc·u3/Pop)·x3,   x* = 0, u* = 0, u = −K x.
inline ClosedLoopModel FuelCellModel(const Eigen::Vector3d& k_diag = Eigen::Vector3d(1, 2, 10)) {
  const FuelCellData d;
  const GiNaC::numeric a = d.a(), c = d.c(), k = d.KrAc(), P = d.Pop;
  GiNaC::symbol x1("x1"), x2("x2"), x3("x3"), u1("u1"), u2("u2"), u3("u3");
  ClosedLoopModel m;
  m.x = {x1, x2, x3};
  m.u = {u1, u2, u3};
  m.f = {a * u1 - a * 2 * k * u3 + a * (-u1 / P + 2 * k * u3 / P) * x1,
         c * u2 - c * k * u3 + c * (-u2 / P + k * u3 / P) * x2,
         c * 2 * k * u3 + c * (-u2 / P - 2 * k * u3 / P) * x3};
  m.x_star = Eigen::VectorXd::Zero(3);
  m.u_star = Eigen::VectorXd::Zero(3);
  m.K = k_diag.asDiagonal();
  Eigen::Matrix3d B;
  const double ad = a.to_double(), cd = c.to_double(), kd = k.to_double();
  B << ad, 0, -2 * ad * kd, 0, cd, -cd * kd, 0, 0, 2 * cd * kd;
  m.A_C = -B * m.K;  // A = ∂f/∂x at (0, 0) is zero
  return m;
}

// f(x, u) of the fuel cell in doubles (independent of the GiNaC pipeline).
inline Eigen::Vector3d FuelCellF(const Eigen::Vector3d& x, const Eigen::Vector3d& u) {
  const FuelCellData d;
  const double a = d.a().to_double(), c = d.c().to_double(), k = d.KrAc().to_double(), P = d.Pop.to_double();
  return {a * u(0) - a * 2 * k * u(2) + a * (-u(0) / P + 2 * k * u(2) / P) * x(0),
          c * u(1) - c * k * u(2) + c * (-u(1) / P + k * u(2) / P) * x(1),
          c * 2 * k * u(2) + c * (-u(1) / P - 2 * k * u(2) / P) * x(2)};
}

// ẋ = x² + u under u = −k x (x* = u* = 0, A_C = −k), with input and state disturbance bounds.
inline ClosedLoopModel QuadraticModel(double k, double input_bound = 0, double state_bound = 0) {
  static const GiNaC::symbol x("x"), u("u");
  ClosedLoopModel model;
  model.f = {GiNaC::pow(x, 2) + u};
  model.x = {x};
  model.u = {u};
  model.x_star = Eigen::VectorXd::Zero(1);
  model.u_star = Eigen::VectorXd::Zero(1);
  model.K = Eigen::MatrixXd::Constant(1, 1, k);
  model.A_C = Eigen::MatrixXd::Constant(1, 1, -k);
  model.input_bound = input_bound;
  model.state_bound = state_bound;
  return model;
}

}  // namespace stabilis::certify::testing
