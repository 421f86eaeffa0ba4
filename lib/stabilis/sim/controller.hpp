// The controllers the simulator closes the loop with, behind one interface:
//
//   RuntimeStateFeedback   the embedded law itself: runtime::StateFeedbackStep over run-time
//                          sizes (lib/stabilis/runtime/state_feedback.hpp), fed from a
//                          design.json — software in the loop, bit for bit the exported code.
//   SlidingModeController  the seeds' comparison (Rubio 2018 Sec. 5, "SMC of [12]"), which the
//                          paper does not define; implemented as the standard boundary-layer
//                          law (Slotine & Li, "Applied Nonlinear Control", §7.2):
//
//     s_j = Σ_i C_ji (x_i − x*_i),   u_j = sat_[u_min, u_max]( u*_j − ρ_j sat(s_j / Φ_j) ),
//
//                          sat(z) = max(−1, min(1, z)). C's rows are the paper's "ks_j" gain
//                          rows (manipulator ks1 = [35, 35, 0, …] gives the classical surface
//                          s = 35(e + ė)); inside the boundary layer |s_j| < Φ_j the law is the
//                          linear u_j = u*_j − (ρ_j/Φ_j) C_j e, outside it switches with
//                          amplitude ρ_j. No equivalent-control term: the paper gives no model
//                          inversion for its SMC, and u* already balances the operating point.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::sim {

class Controller {
 public:
  virtual ~Controller() = default;
  virtual int n() const = 0;
  virtual int m() const = 0;
  // Ts in s (0: the law is evaluated continuously, at every right-hand-side evaluation).
  virtual double sample_period() const = 0;
  virtual void Reset() = 0;
  // u = law(x); returns the runtime fault bits of this step. Allocates nothing.
  virtual unsigned Update(const double* x, double* u) = 0;
  // ∂u/∂x at x, row-major m×n (for the continuous loop's Jacobian): the unsaturated rows of
  // the law's gain, zero where a limit is active.
  virtual void Jacobian(const double* x, double* dudx) const = 0;
  virtual std::unique_ptr<Controller> Clone() const = 0;
  // One line for people; times in time_unit (the spec's).
  virtual std::string Describe(const std::string& time_unit) const = 0;
};

struct StateFeedbackData {
  Eigen::MatrixXd K;                // m×n
  Eigen::VectorXd x_star, u_star;
  Eigen::VectorXd u_min, u_max;     // ±inf where unlimited
  Eigen::VectorXd rate_limit;       // +inf where unlimited
  double sample_period = 0;
};

class RuntimeStateFeedback final : public Controller {
 public:
  // @throws PreconditionError when the data fail runtime::IsValid (named in the message).
  explicit RuntimeStateFeedback(const StateFeedbackData& data);
  int n() const override { return n_; }
  int m() const override { return m_; }
  double sample_period() const override { return ts_; }
  void Reset() override;
  unsigned Update(const double* x, double* u) override;
  void Jacobian(const double* x, double* dudx) const override;
  std::unique_ptr<Controller> Clone() const override;
  std::string Describe(const std::string& time_unit) const override;

 private:
  int n_, m_;
  double ts_;
  std::vector<double> K_, x_star_, u_star_, u_min_, u_max_, rate_, last_;
};

struct SlidingModeData {
  Eigen::MatrixXd C;          // m×n surface coefficients (the paper's ks rows)
  Eigen::VectorXd rho;        // switching amplitude per input, > 0
  Eigen::VectorXd phi;        // boundary-layer width per input, > 0
  Eigen::VectorXd x_star, u_star, u_min, u_max;
};

class SlidingModeController final : public Controller {
 public:
  explicit SlidingModeController(const SlidingModeData& data);
  int n() const override { return static_cast<int>(d_.C.cols()); }
  int m() const override { return static_cast<int>(d_.C.rows()); }
  double sample_period() const override { return 0; }
  void Reset() override {}
  unsigned Update(const double* x, double* u) override;
  void Jacobian(const double* x, double* dudx) const override;
  std::unique_ptr<Controller> Clone() const override;
  std::string Describe(const std::string& time_unit) const override;

 private:
  SlidingModeData d_;
};

}  // namespace stabilis::sim
