// The closed loop's equilibrium over a parameter box (issue 23, "if the operating point moves with
// p, use the trimmed point").
//
// With the law u = u* − K(x − x*) held at the nominal design, the closed loop
//   F(x; p) = f(x, u* − K(x − x*); p)
// has F(x*; p0) = 0 at the nominal parameters only. For p ≠ p0 the loop settles at x_e(p) with
// F(x_e(p); p) = 0, not at x*, and a certificate about e = x − x* must carry the offset
// f(x*, u*; p) in δ̄ (region.hpp), which no level absorbs when the offset is large (the
// manipulator with g uncertain: 4.4 m/s²). The moving form proves the certificate about
// e = x − x_e(p) instead. Its first step, here: a box X with x_e(p) ∈ X for every p ∈ P.
//
// Krawczyk's test (Krawczyk 1969; Moore, Kearfott & Cloud, "Introduction to Interval Analysis",
// 2009, §8.2): for a box X, a point x̃ ∈ X and any real matrix Y,
//   K(X) = x̃ − Y F(x̃; P) + (I − Y [∂F/∂x](X; P)) (X − x̃),
// all in interval arithmetic. If K(X) lies in the interior of X, then for every p ∈ P the map
// F(·; p) has exactly one zero in X (Y is then non-singular), and that zero lies in K(X) ∩ X. Here
// x̃ is the floating-point Newton solution at the box's centre, Y the inverse of ∂F/∂x there, X
// starts at x̃ ± 2|Y F(x̃; P)| and is widened (ε-inflation) until the test holds; once it holds,
// X ← K(X) ∩ X tightens it for a few more rounds (each keeps the zero). [∂F/∂x](X; P) is
// ([∂f/∂x] − [∂f/∂u] K) over X, u* − K(X − x*) and P (the exact GiNaC derivatives, interval_eval.hpp).
//
// The moving form is for a constant p: x_e(p) is a fixed point only while p stays put (the form
// about x* also covers a p that varies in time within the box, since its bounds hold pointwise).
// Krawczyk over the whole box loses the dependence of x_e on p: on ẋ = −x − x³ + u + p, K = 1,
// p ∈ [−0.5, 0.5], its box is 1.17× the true range (tests/pipeline/moving_equilibrium_test.cpp).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "stabilis/certify/region.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

struct EquilibriumEnclosure {
  bool enclosed = false;         // the Krawczyk test held: x_e(p) unique in x* + [lower, upper]
  Eigen::VectorXd lower, upper;  // of x_e(p) − x*, for every p in the box (rounded outward)
  double displacement = 0.0;     // ≥ sup ‖x_e(p) − x*‖₂ over the box (+inf when not enclosed)
  double offset = 0.0;           // ≥ sup ‖f(x*, u*; p)‖₂ over the box, what the fixed form carries
  int rounds = 0;                // Krawczyk evaluations
  std::string detail;            // why not, when not enclosed
};

// F and its Jacobian compiled once for one loop (model, K, x*, u*), for many boxes and points.
// Holds its own copy of the model, so it may outlive and be copied apart from the caller's.
class LoopEquilibrium {
 public:
  // @pre model.robust(). @throws PreconditionError otherwise.
  explicit LoopEquilibrium(const ClosedLoopModel& model);

  // The enclosure of x_e(p) over `box` (the model's parameters). @throws PreconditionError for a
  // box of another size.
  EquilibriumEnclosure Enclose(const ParameterBox& box) const;
  // ≥ sup ‖f(x*, u*; p)‖₂ over `box`: 0 exactly when x* is an equilibrium of every plant there
  // (then x_e(p) = x* and there is nothing for the moving form to do).
  double Offset(const ParameterBox& box) const;
  // x_e(p) by Newton's method from x* in floating point (not a proof; for point values, the
  // robust study's starting points and the branch and bound's upper bounds). *converged (may be
  // null) says whether ‖F‖ fell to a few ulps of the data within 50 steps.
  Eigen::VectorXd At(const Eigen::VectorXd& p, bool* converged = nullptr) const;
  // z_e(p) = (x_e(p), u* − K(x_e(p) − x*)) from At; empty when Newton's method did not converge.
  std::vector<double> PointAt(const Eigen::VectorXd& p) const;
  // The box of z_e(p) for an enclosure (n + m intervals): (x* + [ξ], u* − K[ξ]).
  // @pre enclosure.enclosed.
  std::vector<Interval> ZBox(const EquilibriumEnclosure& enclosure) const;

  struct Programs;  // compiled F and ∂f/∂z (moving_equilibrium.cpp)

 private:
  ClosedLoopModel model_;
  std::shared_ptr<const Programs> programs_;
};

// LoopEquilibrium(model).Enclose(box), once. @pre model.robust(), `box` of its parameters' size.
EquilibriumEnclosure EncloseEquilibrium(const ClosedLoopModel& model, const ParameterBox& box);

// The loop with the moving form switched on, when it has ranges, is not in the moving form already
// and x* is not an equilibrium for every p of its box (f(x*, u*; p) not identically 0 there; the
// test does not depend on K); std::nullopt otherwise. Every path that certifies about x* and then
// about x_e(p) asks this (the design and tune stages, the certified pick).
std::optional<ClosedLoopModel> MovingFormOf(const ClosedLoopModel& loop);

}  // namespace stabilis::certify
