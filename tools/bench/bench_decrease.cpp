// The direct decrease proof (certify/decrease_region.hpp) against its subdivision budget: for one
// spec, the design and its certificate once, then FindDecreaseRegion at each sub-box budget, each
// level checked by the independent verifier as the design stage checks it (decrease_only), with
// the time of both.
//
//   bench_decrease SPEC [BUDGET ...]     (default budgets 250 500 1000 1500 3000 6000 12000)
//
// Two tables. The Jacobian condition alone (the shell off), one line per budget: the level c, c / c_f (the falsification level of the same R), the
// sub-boxes the designer examined at that level, what limited it, the designer's and the
// verifier's seconds, and the verifier's verdict. The figure the issue asks for ("cost against the
// subdivision depth"): how the level and the time grow with the budget, and where the level stops
// growing (the Jacobian condition's own limit, not the enclosure's). Then the shell proof beyond it
// (decrease_shell.hpp; nominal, over the parameter box, or in the moving form about x_e(p) when the
// certificate is) at the shell budgets 1000 … 64000 with
// the default budget of the Jacobian condition: the level, c / c_f, the inner level, the shell's
// sub-boxes, the verifier's (v_boxes: those its own shell proof examined), the seconds and the
// verdict (the verifier with its default budgets, which grow with the dimension:
// VerifyOptions::DecreaseShellBoxesFor).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "stabilis/certify/decrease_region.hpp"
#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/report/design_json.hpp"

namespace {

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace stabilis;
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_decrease SPEC [BUDGET ...]\n");
    return 2;
  }
  std::vector<int> budgets;
  for (int a = 2; a < argc; ++a) budgets.push_back(std::atoi(argv[a]));
  if (budgets.empty()) budgets = {250, 500, 1000, 1500, 3000, 6000, 12000};
  try {
    const pipeline::LoadedPlant p = pipeline::LoadPlant(argv[1], true);
    pipeline::DesignRequest request;
    request.command = "bench_decrease";
    const pipeline::DesignOutcome outcome = pipeline::ComputeDesign(p, request);
    if (!outcome.certificate || !outcome.certificate->certified) {
      std::fprintf(stderr, "bench_decrease: the design is not certified; nothing to measure\n");
      return 1;
    }
    certify::Certificate c = *outcome.certificate;
    // About x_e(p) when the certificate is (the design stage's order: about x*, then the moving form).
    const certify::ClosedLoopModel fixed = pipeline::MakeClosedLoopModel(p, outcome.design);
    const std::optional<certify::ClosedLoopModel> moving =
        c.robust && c.robust->equilibrium ? certify::MovingFormOf(fixed) : std::nullopt;
    const certify::ClosedLoopModel& loop = moving ? *moving : fixed;
    std::printf("spec %s: n = %d, Rubio route c = %.6g, falsification level c_f = %.6g\n", argv[1],
                static_cast<int>(loop.x.size()), c.region_c, c.falsification_c);
    // The record checked by the independent verifier as the design stage checks it.
    const auto verification = [&](const certify::DecreaseRecord& record) {
      c.decrease = record;
      certify::verify::VerifyOptions only;
      only.decrease_only = true;
      const report::DesignArtifact a = report::MakeDesignArtifact(
          {&p.spec, p.model.get(), &p.point, &p.lin, &outcome.design, &c, request.command, nullptr, {}, {}});
      return certify::verify::VerifyDesign(p.spec, report::ClaimOf(report::AsWritten(a), "bench"), only);
    };
    const auto verify_record = [&](const certify::DecreaseRecord& record) { return verification(record).report.verified(); };
    std::printf("%8s %12s %10s %8s %10s %10s  %-10s %s\n", "budget", "c", "c/c_f", "boxes", "design_s", "verify_s",
                "verifier", "limited by");
    for (const int budget : budgets) {
      certify::DecreaseRegionOptions options;
      options.max_boxes = budget;
      options.shell_max_boxes = 0;
      const auto t0 = std::chrono::steady_clock::now();
      const std::optional<certify::DecreaseRecord> d = certify::FindDecreaseRegion(loop, c, options);
      const auto t1 = std::chrono::steady_clock::now();
      if (!d || !(d->region_c > 0)) {
        std::printf("%8d %12s %10s %8s %10.3f %10s  %-10s %s\n", budget, "-", "-", "-", Seconds(t0, t1), "-", "-",
                    d ? d->limited_by.c_str() : "no record");
        continue;
      }
      const bool verified = verify_record(*d);
      const auto t2 = std::chrono::steady_clock::now();
      const double share = c.falsification_c > 0 ? d->region_c / c.falsification_c : 0.0;
      std::printf("%8d %12.6g %10.4g %8d %10.3f %10.3f  %-10s %s\n", budget, d->region_c, share, d->boxes,
                  Seconds(t0, t1), Seconds(t1, t2), verified ? "proven" : "NOT PROVEN", d->limited_by.c_str());
    }
    std::printf("\nthe shell beyond the Jacobian condition (its budget %d):\n", certify::DecreaseRegionOptions{}.max_boxes);
    std::printf("%8s %12s %10s %12s %8s %8s %10s %10s  %-10s %s\n", "shell", "c", "c/c_f", "inner_c", "boxes", "v_boxes",
                "design_s", "verify_s", "verifier", "limited by");
    for (const int budget : {1000, 2000, 4000, 8000, 16000, 32000, 64000}) {
      certify::DecreaseRegionOptions options;
      options.shell_max_boxes = budget;
      options.shell_max_boxes_ceiling = budget;  // this budget in every dimension
      const auto t0 = std::chrono::steady_clock::now();
      const std::optional<certify::DecreaseRecord> d = certify::FindDecreaseRegion(loop, c, options);
      const auto t1 = std::chrono::steady_clock::now();
      if (!d || !(d->region_c > 0)) continue;
      const certify::verify::DesignVerification v = verification(*d);
      const auto t2 = std::chrono::steady_clock::now();
      const double share = c.falsification_c > 0 ? d->region_c / c.falsification_c : 0.0;
      std::printf("%8d %12.6g %10.4g %12.6g %8d %8d %10.3f %10.3f  %-10s %s\n", budget, d->region_c, share, d->inner_c,
                  d->shell_boxes, v.decrease_shell_boxes.value_or(0), Seconds(t0, t1), Seconds(t1, t2),
                  v.report.verified() ? "proven" : "NOT PROVEN", d->limited_by.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_decrease: %s\n", e.what());
    return 2;
  }
  return 0;
}
