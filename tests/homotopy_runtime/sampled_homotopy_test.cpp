// The sampled runtime homotopy controller (runtime/homotopy_controller.hpp) over the model
// functions exported by `stabilis export SPEC.yaml --format cpp-header` (generated at build
// time, tests/CMakeLists.txt), in closed loop with the fold and the MIMO plant of Borisevich &
// Schullerus, against the continuous controller of lib/stabilis/homotopy (CVODE).
//   * the exported functions are the simulator's tape, bit for bit;
//   * the fold reaches the real root of x³ − x + 1 within 1e-6, λ = 1 exactly; the MIMO
//     example reaches y = 0; A τ = 0 and ‖τ‖ = 1 along the way;
//   * the sampled trajectory converges to the continuous one as Ts shrinks;
//   * a NaN measurement holds the command and raises kFaultNonFiniteInput.
// The plant is integrated between samples by RK4 with the command held (zero-order hold),
// 20 steps per sample: its error is far below the O(Ts) effect of the hold being measured.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "fold_scalar.hpp"
#include "homotopy_runtime_fixtures.hpp"
#include "mimo_example.hpp"
#include "stabilis/homotopy/homotopy_controller.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/homotopy_simulation.hpp"
#include "stabilis/homotopy/homotopy_system.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/model/tape.hpp"

namespace stabilis::homotopy {
namespace {

constexpr double kRoot = testing::kFoldRoot;
using testing::SameBits;

HomotopyProblem Load(const std::string& name) { return testing::LoadBundled(name); }

// ẋ = f(x) + g(x) u from the problem's affine model (compiled tape), integrated by RK4 with u
// held over one sample.
class Plant {
 public:
  explicit Plant(const HomotopyProblem& p) : n_(p.model.n()), m_(p.model.m()) {
    std::vector<GiNaC::ex> outputs = p.model.f;
    outputs.insert(outputs.end(), p.model.g.entries.begin(), p.model.g.entries.end());
    tape_ = model::Tape::Compile(outputs, p.model.x);
    out_.resize(tape_.num_outputs());
  }
  void Step(std::vector<double>& x, const double* u, double Ts, int substeps = 20) {
    const double h = Ts / substeps;
    std::vector<double> k1(n_), k2(n_), k3(n_), k4(n_), tmp(n_);
    for (int s = 0; s < substeps; ++s) {
      Rate(x, u, k1);
      for (int i = 0; i < n_; ++i) tmp[i] = x[i] + 0.5 * h * k1[i];
      Rate(tmp, u, k2);
      for (int i = 0; i < n_; ++i) tmp[i] = x[i] + 0.5 * h * k2[i];
      Rate(tmp, u, k3);
      for (int i = 0; i < n_; ++i) tmp[i] = x[i] + h * k3[i];
      Rate(tmp, u, k4);
      for (int i = 0; i < n_; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
  }

 private:
  void Rate(const std::vector<double>& x, const double* u, std::vector<double>& xdot) {
    tape_.Evaluate(x.data(), out_.data());
    for (int i = 0; i < n_; ++i) {
      xdot[i] = out_[i];
      for (int j = 0; j < m_; ++j) xdot[i] += out_[n_ + i * m_ + j] * u[j];
    }
  }
  int n_, m_;
  model::Tape tape_;
  std::vector<double> out_;
};

struct SampledRun {
  std::vector<double> t;
  std::vector<std::vector<double>> x;  // at every sample t_k, before the update
  std::vector<double> x_end, lambda;
  double t_arrival = -1;
  unsigned faults = 0;
  double max_kernel_residual = 0, max_tau_norm_error = 0;
  int arrivals = 0;
};

// Runs the exported controller `C` (with sample period Ts) on the problem's plant until t_end.
template <class Ns>
SampledRun RunSampled(const HomotopyProblem& problem, double Ts, double t_end, long nan_at = -1) {
  using Model = typename Ns::Model;
  constexpr int N = Model::kStates, M = Model::kInputs;
  typename Ns::Params params = Ns::kParams;
  params.sample_period = Ts;
  typename Ns::Controller controller(params);
  Plant plant(problem);
  SampledRun run;
  std::vector<double> x(Ns::kX0, Ns::kX0 + N);
  const long samples = std::lround(t_end / Ts);
  for (long k = 0; k <= samples; ++k) {
    run.t.push_back(k * Ts);
    run.x.push_back(x);
    double xm[N], u[M];
    for (int i = 0; i < N; ++i) xm[i] = k == nan_at ? std::nan("") : x[i];
    double held[M + 1];
    std::memcpy(held, controller.command(), sizeof held);
    const bool homotopy = controller.mode() == runtime::HomotopyMode::kHomotopy;
    double in[N + Model::kCompanion + Model::kRMax];
    for (int i = 0; i < N; ++i) in[i] = x[i];
    for (int i = 0; i < Model::kCompanion; ++i) in[N + i] = controller.z()[i];
    for (int l = 0; l < Model::kRMax; ++l) in[N + Model::kCompanion + l] = controller.Lambda()[l];
    const unsigned faults = controller.update(xm, u);
    run.faults |= faults;
    if (k == nan_at) {
      EXPECT_EQ(faults, runtime::kFaultNonFiniteInput);
      for (int i = 0; i < M; ++i) EXPECT_EQ(std::memcmp(&u[i], &held[i], sizeof(double)), 0);
    }
    if (homotopy && controller.mode() == runtime::HomotopyMode::kHomotopy && faults == 0) {
      // Claim: A τ = 0, ‖τ‖ = 1 for the τ this sample used (A at the pre-update state).
      double out[M * (M + 1) + M + Model::kCompanion];
      Model::Evaluate(in, out);
      double norm2 = 0, scale = 0;
      for (int i = 0; i <= M; ++i) norm2 += controller.tau()[i] * controller.tau()[i];
      for (int j = 0; j < M; ++j) {
        double r = 0;
        for (int i = 0; i <= M; ++i) {
          r += out[j * (M + 1) + i] * controller.tau()[i];
          scale = std::max(scale, std::fabs(out[j * (M + 1) + i]));
        }
        run.max_kernel_residual =
            std::max(run.max_kernel_residual, std::fabs(r) / std::max(scale, 1e-300));
      }
      run.max_tau_norm_error = std::max(run.max_tau_norm_error, std::fabs(std::sqrt(norm2) - 1));
    }
    if (run.t_arrival < 0 && controller.arrivals() > 0) run.t_arrival = k * Ts;
    run.lambda.push_back(controller.lambda());
    plant.Step(x, u, Ts);
  }
  run.x_end = x;
  run.arrivals = controller.arrivals();
  return run;
}

HomotopyRunResult RunContinuous(const HomotopyProblem& problem, double t_end) {
  HomotopySimulator simulator(problem.model, problem.fl, problem.settings.y_ref);
  HomotopyRunOptions options = RunOptionsFromSpec(problem);
  options.t_final = t_end;
  options.output_step = 1e-3;
  return simulator.Run(options);
}

// max over the continuous output grid (t ≤ t_compare) of ‖x_sampled − x_continuous‖∞.
double MaxDifference(const SampledRun& sampled, const HomotopyRunResult& continuous, double Ts,
                     double t_compare) {
  double worst = 0;
  for (const HomotopySample& s : continuous.samples) {
    if (s.t > t_compare + 1e-12) break;
    const long k = std::lround(s.t / Ts);
    if (std::fabs(k * Ts - s.t) > 1e-9) continue;
    for (Eigen::Index i = 0; i < s.x.size(); ++i) {
      worst = std::max(
          worst, std::fabs(sampled.x[static_cast<size_t>(k)][static_cast<size_t>(i)] - s.x(i)));
    }
  }
  return worst;
}


template <class Ns>
void ExpectExportedModelIsTheSimulators(const std::string& name) {
  using Model = typename Ns::Model;
  const HomotopyProblem problem = Load(name);
  HomotopySystem system(problem.model, problem.fl);
  ASSERT_EQ(Model::kStates, system.n());
  ASSERT_EQ(Model::kInputs, system.m());
  ASSERT_EQ(Model::kCompanion, system.nz());
  ASSERT_EQ(Model::kRMax, system.r_max());
  EXPECT_EQ(Ns::kParams.alpha, problem.settings.alpha);
  EXPECT_EQ(Ns::kParams.outer_gain[0], problem.settings.outer_gain[0]);
  EXPECT_EQ(Ns::kParams.sigma_ref, problem.sigma_ref);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> any(-2, 2), unit(0, 1);
  constexpr int kIn = Model::kStates + Model::kCompanion + Model::kRMax;
  constexpr int kOut = Model::kInputs * (Model::kInputs + 1) + Model::kInputs + Model::kCompanion;
  for (int point = 0; point < 1000; ++point) {
    double in[kIn], out[kOut];
    Eigen::VectorXd x(system.n()), z(system.nz()), L(system.r_max());
    for (int i = 0; i < kIn; ++i)
      in[i] = i == Model::kStates + Model::kCompanion ? unit(rng) : any(rng);
    for (int i = 0; i < system.n(); ++i) x(i) = in[i];
    for (int i = 0; i < system.nz(); ++i) z(i) = in[system.n() + i];
    for (int l = 0; l < system.r_max(); ++l) L(l) = in[system.n() + system.nz() + l];
    Model::Evaluate(in, out);
    Eigen::MatrixXd A;
    Eigen::VectorXd B, H;
    system.Evaluate(x, z, L, &A, &B, &H);
    int at = 0;
    for (int j = 0; j < A.rows(); ++j)
      for (int i = 0; i < A.cols(); ++i) ASSERT_TRUE(SameBits(out[at++], A(j, i))) << name << " A";
    for (int j = 0; j < B.size(); ++j) ASSERT_TRUE(SameBits(out[at++], B(j))) << name << " B";
    for (int j = 0; j < H.size(); ++j) ASSERT_TRUE(SameBits(out[at++], H(j))) << name << " H";
  }
}

TEST(HomotopyRuntime, ExportedModelFunctionsAreTheSimulatorsBitForBit) {
  ExpectExportedModelIsTheSimulators<stabilis_generated::fold_scalar::Export>("fold_scalar");
  ExpectExportedModelIsTheSimulators<stabilis_generated::mimo_example::Export>("mimo_example");
}

// The first sample (z = 0, Λ = 0, x = x0) against the continuous controller's eq. (13) at the
// same state: the same [u; w] up to rounding (QR of Aᵀ here, a complete orthogonal
// decomposition and signed minors there).
template <class Ns>
void ExpectFirstCommandIsTheContinuousOne(const std::string& name) {
  using Model = typename Ns::Model;
  const HomotopyProblem problem = Load(name);
  HomotopySystem system(problem.model, problem.fl);
  HomotopyController continuous(&system, RunOptionsFromSpec(problem).controller);
  ControlEvaluation e;
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(system.nz());
  const Eigen::VectorXd L = Eigen::VectorXd::Zero(system.r_max());
  continuous.Evaluate(0, problem.settings.x0, z, L, ControlMode::kHomotopy, nullptr, 0, nullptr,
                      &e);
  ASSERT_EQ(e.status, ControlStatus::kOk);
  typename Ns::Controller sampled(Ns::kParams);
  double x[Model::kStates], u[Model::kInputs];
  for (int i = 0; i < Model::kStates; ++i) x[i] = problem.settings.x0(i);
  ASSERT_EQ(sampled.update(x, u), 0u);
  for (int i = 0; i <= Model::kInputs; ++i) {
    EXPECT_NEAR(sampled.command()[i], e.control(i), 1e-13 * e.control.lpNorm<Eigen::Infinity>())
        << name << " component " << i;
  }
}

TEST(HomotopyRuntime, FirstCommandIsTheContinuousControllers) {
  ExpectFirstCommandIsTheContinuousOne<stabilis_generated::fold_scalar::Export>("fold_scalar");
  ExpectFirstCommandIsTheContinuousOne<stabilis_generated::mimo_example::Export>("mimo_example");
}

TEST(HomotopyRuntime, FoldReachesTheRealRootAndLambdaOne) {
  const HomotopyProblem problem = Load("fold_scalar");
  const SampledRun run = RunSampled<stabilis_generated::fold_scalar::Export>(problem, 1e-3, 20);
  EXPECT_EQ(run.faults, 0u);
  EXPECT_EQ(run.lambda.back(), 1.0);
  EXPECT_EQ(run.arrivals, 1);
  EXPECT_NEAR(run.x_end[0], kRoot, 1e-6);
  EXPECT_NEAR(run.t_arrival, 2.694, 0.01);  // continuous: λ = 1 at t = 2.694/α, α = 1
  EXPECT_LT(run.max_kernel_residual, 1e-13);
  EXPECT_LT(run.max_tau_norm_error, 1e-14);
}

TEST(HomotopyRuntime, MimoReachesTheTargetAndLambdaOne) {
  const HomotopyProblem problem = Load("mimo_example");
  const SampledRun run = RunSampled<stabilis_generated::mimo_example::Export>(problem, 1e-3, 2);
  EXPECT_EQ(run.faults, 0u);
  EXPECT_EQ(run.lambda.back(), 1.0);
  EXPECT_GE(run.arrivals, 1);
  double e[2];
  stabilis_generated::mimo_example::Model::OutputError(run.x_end.data(), e);
  EXPECT_LT(std::fabs(e[0]), 1e-6);
  EXPECT_LT(std::fabs(e[1]), 1e-6);
  EXPECT_LT(run.max_kernel_residual, 1e-13);
  EXPECT_LT(run.max_tau_norm_error, 1e-14);
}

template <class Ns>
void ExpectConvergenceToContinuous(const std::string& name, double t_end, double t_compare) {
  const HomotopyProblem problem = Load(name);
  const HomotopyRunResult continuous = RunContinuous(problem, t_end);
  ASSERT_TRUE(continuous.arrived) << continuous.BriefReport();
  const SampledRun coarse = RunSampled<Ns>(problem, 1e-3, t_end);
  const SampledRun fine = RunSampled<Ns>(problem, 1e-4, t_end);
  const double d_coarse = MaxDifference(coarse, continuous, 1e-3, t_compare);
  const double d_fine = MaxDifference(fine, continuous, 1e-4, t_compare);
  std::printf(
      "%s: max |x_sampled - x_continuous| over t <= %g s: Ts = 1e-3: %.3g, Ts = 1e-4: %.3g; "
      "arrival continuous %.4f s, sampled %.4f / %.4f s\n",
      name.c_str(), t_compare, d_coarse, d_fine, continuous.t_arrival, coarse.t_arrival,
      fine.t_arrival);
  EXPECT_LT(d_fine, d_coarse / 5);  // first order in Ts (the hold of u)
  EXPECT_NEAR(fine.t_arrival, continuous.t_arrival, 2e-3);
}

TEST(HomotopyRuntime, SampledTrajectoryConvergesToTheContinuousOne) {
  ExpectConvergenceToContinuous<stabilis_generated::fold_scalar::Export>("fold_scalar", 5, 5);
  ExpectConvergenceToContinuous<stabilis_generated::mimo_example::Export>("mimo_example", 1, 1);
}

TEST(HomotopyRuntime, NonFiniteMeasurementHoldsTheCommandAndTheRunStillArrives) {
  const HomotopyProblem problem = Load("fold_scalar");
  const SampledRun run =
      RunSampled<stabilis_generated::fold_scalar::Export>(problem, 1e-3, 20, 1000);
  EXPECT_EQ(run.faults, runtime::kFaultNonFiniteInput);
  EXPECT_EQ(run.lambda.back(), 1.0);
  EXPECT_NEAR(run.x_end[0], kRoot, 1e-6);
}

TEST(HomotopyRuntime, InvalidParametersHoldAZeroCommand) {
  stabilis_generated::fold_scalar::Params params = stabilis_generated::fold_scalar::kParams;
  params.sample_period = 0;
  stabilis_generated::fold_scalar::Controller controller(params);
  EXPECT_FALSE(controller.valid());
  double x[1] = {1}, u[1] = {42};
  EXPECT_EQ(controller.update(x, u), runtime::kFaultBadParameters);
  EXPECT_EQ(u[0], 0.0);
  EXPECT_EQ(controller.lambda(), 0.0);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

TEST(HomotopyRuntime, ExportedHeaderCarriesTheBannerWithTheSpecHash) {
  for (const std::string name : {"fold_scalar", "mimo_example"}) {
    const std::string header =
        ReadText(std::string(STABILIS_HOMOTOPY_EXPORT_DIR) + "/" + name + ".hpp");
    const model::PlantSpec spec =
        model::ReadPlantSpec(std::string(STABILIS_SOURCE_DIR) + "/problems/" + name + ".yaml");
    EXPECT_EQ(header.rfind("// GENERATED by stabilis", 0), 0u) << name;
    EXPECT_NE(header.find("sha256 " + spec.hash), std::string::npos) << name;
    EXPECT_NE(header.find("stabilis export"), std::string::npos) << name;
  }
}

// `stabilis export SPEC.yaml`: exit 2 and no file for what cannot be exported.
TEST(HomotopyRuntime, ExportRejectsWhatItCannotEmbed) {
  const std::string cli = std::string(STABILIS_BINARY_DIR) + "/bin/stabilis";
  const std::string problems = std::string(STABILIS_SOURCE_DIR) + "/problems/";
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / "stabilis_homotopy_export_test.hpp";
  const std::string cases[] = {
      problems + "fuel_cell.yaml --format cpp-header",                        // no homotopy section
      problems + "fold_scalar.yaml --format json",                            // not a header
      problems + "fold_scalar.yaml --format cpp-header --sample-period 0",    // Ts ≤ 0
      problems + "fold_scalar.yaml --format cpp-header --sample-period 1.5",  // α·Ts ≥ 1
  };
  for (const std::string& args : cases) {
    std::filesystem::remove(out);
    const int status =
        std::system((cli + " export " + args + " -o " + out.string() + " 2>/dev/null").c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << args;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

}  // namespace
}  // namespace stabilis::homotopy
