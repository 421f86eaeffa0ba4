// Soak test of the whole-design verifier on random nonlinear plants (issue #15, item 6;
// tools/soak/run.sh nonlinear).
//
// Each round draws a plant (nonlinear/random_plant.hpp: n ≤ 8, most n ≤ 5, m ≤ min(n, 3),
// products, squares, cubes, sin, cos, tanh, atan, decimal parameters, an explicit operating
// point — an equilibrium by its offsets, or a non-equilibrium with a small residual —, random
// disturbance bounds, sometimes input bounds, gains from a random stable spectrum or by Bass's
// method, ψ random below ψ_max or the default, in 30 % of the plants a sample period, so the
// design also writes a sampled certificate), writes it as spec YAML, parses it
// (model::ParsePlantSpec) and runs the design stage of `stabilis design`
// (pipeline::LoadPlant, pipeline::ComputeDesign). Then:
//
//  * honest: the design.json it writes, serialised and read back (report::DesignArtifactFromText),
//    goes to certify::verify::VerifyDesign with the spec parsed once more from the text (as
//    `stabilis verify` reads it, in a process of its own), and again with the design's own parse;
//    the two verdicts must agree (they are counted as two checks). A document that says `certified:
//    true` must be VERIFIED; designs are counted by certificate status, and the honest-but-unproven
//    rate is not_provable / (certified + not_provable), the designs whose interval proof found a
//    region that the verifier then did not prove. The honest certified claim is also put to the
//    soak's own witnesses (tampering.hpp, RefuteHonest): one that refutes it would make its
//    VERIFIED a verifier bug.
//  * tampered: for every certified design, each kind of nonlinear/tampering.hpp alters one field
//    of the document by a random factor. The soak decides falseness by itself (exact rationals on
//    the stored doubles, exact linear witnesses, δ̄ witnesses evaluated at 50 digits on the parsed
//    spec, RK4 trajectories confirmed by step halving); established-false tamperings go to the
//    verifier (one check each), the others are counted "uncertain" and not run. A VERIFIED
//    verdict on an established-false claim is a verifier bug: the case (spec YAML, document,
//    report) is printed and written to --dump, and the program exits 1 at once.
//
// The robust twin (issue 23): in a share of the plants (--robust-share, default 0.35), one to three
// coefficient parameters get a `range` or `tolerance` of 1–20 % (random_plant.hpp,
// AddParameterRanges, drawn from a stream of its own after the plant: a seed's nominal plants are
// those of the soak before, and its other plants differ only by the intervals in the YAML). Their
// designs are robust certificates (one R, the nominal x*, u*, K, claimed for every p in the box P),
// go through the same honest checks, and are counted apart (status, verdicts, verified rate). The
// witnesses that decide falseness run at the nominal p and at every vertex and a few random points
// of P (box_loops.hpp): the honest claim's δ̄ and linear numbers there (and invariance of Ω_c at a
// vertex), and the existing kinds' δ̄ and linear witnesses. Four robust kinds
// (robust_tampering.hpp): φ raised to the nominal φ, δ̄ lowered below a vertex witness but above
// the nominal one, and the honest document against a spec whose box is wider, once with the
// hashes as they are (a consistency refusal) and once with the document's spec hashes set to the
// widened spec's (the mathematics decides). The seeds' tamperings are drawn in the order of the
// kinds, so adding the four changed the tampering draws of a seed after the first pass over them.
//
// A check is one VerifyDesign call. Verdicts of the tampered checks are counted by kind (REFUTED,
// NOT PROVEN, NOT CERTIFIED, rejected by the document reader), with the share whose first failure
// names the tampered field (VerificationReport::first_failure_fields).
//
// Usage: soak_nonlinear N [--seed S] [--max-n 8] [--tampers-per-kind T] [--report-every K]
//                         [--dump FILE] [--keep DIR] [--show K] [--round R] [--robust-share F]
//   N checks; F the share of plants given parameter ranges (0: the nominal soak alone); T tamperings of each kind per certified design (default 2); --show prints the spec
//   and certificate of the first K certified designs; --keep writes the spec and design.json of
//   every design with an unexpected honest outcome (certified but not VERIFIED, an uncertified
//   document REFUTED, an exception) into DIR; --round R reproduces round R of seed S alone and
//   prints every check (each round draws from its own seeded streams).
// Exit: 0 no false VERIFIED, 1 a false VERIFIED (verifier bug), 2 usage.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nonlinear/box_loops.hpp"
#include "nonlinear/random_plant.hpp"
#include "nonlinear/tampering.hpp"
#include "nonlinear/witnesses.hpp"
#include "stabilis/certify/verify_design.hpp"
#include "stabilis/model/error.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/pipeline/design_stage.hpp"
#include "stabilis/pipeline/plant.hpp"
#include "stabilis/report/design_json.hpp"
#include "stabilis/report/json_values.hpp"

namespace {

namespace soak = stabilis::soak;
namespace verify = stabilis::certify::verify;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using Verdict = verify::VerificationReport::Verdict;

struct Options {
  long count = 1000;
  unsigned long seed = 1;
  int max_n = 8;
  long report_every = 10000;
  std::string dump = "soak_nonlinear_false_verified.txt";
  std::string keep;  // folder for unexpected honest outcomes (empty: none written)
  long show = 0;     // print the spec and certificate of the first `show` certified designs
  int per_kind = 2;  // tamperings of each kind per certified design
  long only = 0;     // > 0: run this round alone (a reproduction), with every check printed
  double robust_share = 0.35;  // share of plants with parameter ranges (the robust twin)
  int box_points = 3;          // random points of the box beside its vertices, for the witnesses
};

// Round r of seed S draws its plant and its witnesses from streams of their own, so that a case
// is reproduced by --seed S --round r alone.
unsigned long StreamSeed(unsigned long seed, long round, int stream) {
  return seed * 1000003UL + static_cast<unsigned long>(round) * 7919UL +
         static_cast<unsigned long>(stream);
}

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// The verdict of one document, or what stopped the verifier from giving one.
struct Checked {
  std::string verdict;  // "VERIFIED", "REFUTED", "NOT PROVEN", "NOT CERTIFIED", "rejected: ..."
  verify::VerificationReport report;
  bool has_report = false;
};

Checked Check(const stabilis::model::PlantSpec& spec, const json& document,
              const std::string& path) {
  Checked out;
  try {
    const stabilis::report::DesignArtifact doc = stabilis::report::DesignArtifactFromText(document.dump(1), path);
    out.report = verify::VerifyDesign(spec, stabilis::report::ClaimOf(doc, path)).report;
    out.has_report = true;
    out.verdict = verify::VerdictToString(out.report.verdict);
  } catch (const stabilis::InputError& e) {
    out.verdict = "rejected (InputError)";
    out.report.first_failure = e.what();
  } catch (const std::exception& e) {
    out.verdict = std::string("EXCEPTION ") + e.what();
    out.report.first_failure = e.what();
  }
  return out;
}

struct KindStats {
  long tried = 0, established = 0, uncertain = 0, not_applicable = 0, names_field = 0;
  std::map<std::string, long> verdicts;
  std::map<std::string, long> reasons;  // how falseness was established (TamperCase::method)
};

struct Stats {
  long rounds = 0, checks = 0;
  long spec_errors = 0, design_errors = 0,
       soak_errors = 0;                // soak_errors: the soak's own witness code threw
  std::map<std::string, long> status;  // certificate status (or the design's error)
  std::map<std::string, long> sampled_status;  // sampled_certificate status, for sampled controllers
  std::map<std::string, long> status_small, status_large;              // n ≤ 5, n ≥ 6
  std::map<std::string, std::map<std::string, long>> honest_verdicts;  // status → verdict
  long certified_unverified = 0, honest_refuted_by_witness_tests = 0, honest_witness_tests = 0;
  long parse_dependent =
      0;  // honest verdicts that differ between the design's parse and a fresh one
  std::map<std::string, std::string> first_messages;  // error kind → first message
  std::map<std::string, long> kept;                   // cases written to --keep, by kind
  std::vector<KindStats> kinds =
      std::vector<KindStats>(static_cast<std::size_t>(soak::Tamper::kCount));
  std::map<std::string, std::pair<long, double>> design_time;  // status → designs, seconds
  double design_s = 0, verify_s = 0, witness_s = 0;
  long false_verified = 0;
  // The robust twin: plants with parameter ranges.
  long robust_plants = 0, robust_certified_unverified = 0, robust_witness_tests = 0;
  std::map<std::string, long> robust_status, robust_sampled_status;
  std::map<std::string, std::map<std::string, long>> robust_honest_verdicts;  // status → verdict
  std::map<int, long> robust_parameters;  // ranges per robust plant → plants
  double robust_design_s = 0;
};

double Percent(long a, long b) {
  return b > 0 ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 0.0;
}

void PrintSummary(const Stats& s, double wall, bool final) {
  const long certified = s.status.count("certified") ? s.status.at("certified") : 0;
  const long not_provable = s.status.count("not_provable") ? s.status.at("not_provable") : 0;
  long tampered = 0, tampered_names = 0, established = 0, uncertain = 0;
  for (const KindStats& k : s.kinds) {
    established += k.established;
    uncertain += k.uncertain;
    tampered_names += k.names_field;
    for (const auto& [v, count] : k.verdicts) tampered += count;
  }
  std::printf(
      "%s checks %ld (%.2f/s wall) in %ld designs | certified %ld, not_provable %ld: "
      "honest-unproven %.2f %% | "
      "certified but not VERIFIED %ld, parse-dependent verdicts %ld | tampered %ld "
      "established-false (uncertain %ld), first "
      "failure names "
      "the field %.1f %% | FALSE-VERIFIED %ld | design %.0f s, verify %.0f s, witnesses %.0f s\n",
      final ? "final:" : "progress:", s.checks, s.checks / std::max(wall, 1e-9), s.rounds,
      certified, not_provable, Percent(not_provable, certified + not_provable),
      s.certified_unverified, s.parse_dependent, established, uncertain,
      Percent(tampered_names, tampered), s.false_verified, s.design_s, s.verify_s, s.witness_s);
  if (final) {
    std::printf("  sampled controllers by sampled_certificate status:");
    for (const auto& [status, count] : s.sampled_status) std::printf(" %s %ld", status.c_str(), count);
    std::printf("\n");
    std::printf("  designs by status (all n / n <= 5 / n >= 6):\n");
    for (const auto& [status, count] : s.status) {
      const long a = s.status_small.count(status) ? s.status_small.at(status) : 0;
      const long b = s.status_large.count(status) ? s.status_large.at(status) : 0;
      std::printf("    %-28s %7ld / %7ld / %7ld\n", status.c_str(), count, a, b);
    }
    auto rate = [&](const std::map<std::string, long>& m) {
      const long c = m.count("certified") ? m.at("certified") : 0,
                 p = m.count("not_provable") ? m.at("not_provable") : 0;
      return Percent(p, c + p);
    };
    std::printf("  honest-unproven rate: n <= 5 %.2f %%, n >= 6 %.2f %%\n", rate(s.status_small),
                rate(s.status_large));
    std::printf("  design time by status:\n");
    for (const auto& [status, t] : s.design_time) {
      std::printf("    %-32s %6ld designs, mean %.2f s\n", status.c_str(), t.first,
                  t.second / std::max(1L, t.first));
    }
    std::printf("  honest verdicts by status:\n");
    for (const auto& [status, verdicts] : s.honest_verdicts) {
      for (const auto& [verdict, count] : verdicts)
        std::printf("    %-20s %-24s %ld\n", status.c_str(), verdict.c_str(), count);
    }
    std::printf(
        "  honest certified claims put to the witness tests: %ld, refuted: %ld; errors of the "
        "soak's own "
        "witness code (counted uncertain): %ld\n",
        s.honest_witness_tests, s.honest_refuted_by_witness_tests, s.soak_errors);
    std::printf(
        "  tamperings: kind | tried | established-false | uncertain | n/a | verdicts | first "
        "failure names field\n");
    for (std::size_t k = 0; k < s.kinds.size(); ++k) {
      const KindStats& t = s.kinds[k];
      std::printf("    %-46s %6ld %6ld %6ld %5ld |", soak::TamperName(static_cast<soak::Tamper>(k)),
                  t.tried, t.established, t.uncertain, t.not_applicable);
      for (const auto& [verdict, count] : t.verdicts)
        std::printf(" %s %ld;", verdict.c_str(), count);
      std::printf(" | %ld (%.1f %%)\n", t.names_field, Percent(t.names_field, t.established));
    }
    std::printf("  how falseness was established:\n");
    for (std::size_t k = 0; k < s.kinds.size(); ++k) {
      for (const auto& [reason, count] : s.kinds[k].reasons) {
        std::printf("    %-46s %6ld x %s\n", soak::TamperName(static_cast<soak::Tamper>(k)), count,
                    reason.c_str());
      }
    }
    const long robust_certified =
        s.robust_status.count("certified") ? s.robust_status.at("certified") : 0;
    long robust_verified = 0;
    if (s.robust_honest_verdicts.count("certified") &&
        s.robust_honest_verdicts.at("certified").count("VERIFIED"))
      robust_verified = s.robust_honest_verdicts.at("certified").at("VERIFIED");
    std::printf(
        "  robust plants (parameter ranges): %ld designs (%.0f s), by ranges:", s.robust_plants,
        s.robust_design_s);
    for (const auto& [count, plants] : s.robust_parameters) std::printf(" %d: %ld", count, plants);
    std::printf("\n    certified %ld, VERIFIED %ld (%.2f %%), certified but not VERIFIED %ld, "
                "honest claims put to the box witnesses %ld\n",
                robust_certified, robust_verified, Percent(robust_verified, robust_certified),
                s.robust_certified_unverified, s.robust_witness_tests);
    std::printf("    by status:");
    for (const auto& [status, count] : s.robust_status) std::printf(" %s %ld;", status.c_str(), count);
    std::printf("\n    sampled_certificate status:");
    for (const auto& [status, count] : s.robust_sampled_status)
      std::printf(" %s %ld;", status.c_str(), count);
    std::printf("\n    honest verdicts by status:\n");
    for (const auto& [status, verdicts] : s.robust_honest_verdicts) {
      for (const auto& [verdict, count] : verdicts)
        std::printf("      %-20s %-24s %ld\n", status.c_str(), verdict.c_str(), count);
    }
    for (const auto& [kind, message] : s.first_messages)
      std::printf("  first %s: %s\n", kind.c_str(), message.c_str());
  }
  std::fflush(stdout);
}

// `spec_yaml`: the spec the document was verified against (empty: the plant's).
void WriteCase(const std::string& path, const std::string& title, const soak::RandomPlant& plant,
               const json& document, const std::string& detail, const std::string& reproduce,
               const std::string& spec_yaml = {}) {
  std::ofstream out(path);
  out << "# " << title << "\n# " << reproduce << "\n# plant: " << plant.description << "\n# "
      << detail << "\n--- spec.yaml\n"
      << (spec_yaml.empty() ? plant.yaml : spec_yaml) << "--- design.json\n"
      << document.dump(1) << "\n";
}

bool ParseArgs(int argc, char** argv, Options* o) {
  if (argc < 2) return false;
  o->count = std::atol(argv[1]);
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    const char* v = nullptr;
    if (a == "--seed" && (v = value()))
      o->seed = std::strtoul(v, nullptr, 10);
    else if (a == "--max-n" && (v = value()))
      o->max_n = std::atoi(v);
    else if (a == "--report-every" && (v = value()))
      o->report_every = std::atol(v);
    else if (a == "--dump" && (v = value()))
      o->dump = v;
    else if (a == "--keep" && (v = value()))
      o->keep = v;
    else if (a == "--show" && (v = value()))
      o->show = std::atol(v);
    else if (a == "--tampers-per-kind" && (v = value()))
      o->per_kind = std::atoi(v);
    else if (a == "--round" && (v = value()))
      o->only = std::atol(v);
    else if (a == "--robust-share" && (v = value()))
      o->robust_share = std::atof(v);
    else
      return false;
  }
  return o->count > 0 && o->max_n >= 1 && o->max_n <= 8 && o->report_every > 0 &&
         o->per_kind >= 1 && o->only >= 0 && o->robust_share >= 0 && o->robust_share <= 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!ParseArgs(argc, argv, &o)) {
    std::fprintf(
        stderr,
        "usage: soak_nonlinear N [--seed S] [--max-n 8] [--tampers-per-kind T] [--report-every K] "
        "[--dump FILE] [--keep DIR] [--show K] [--round R] [--robust-share F]\n");
    return 2;
  }
  Stats s;
  const Clock::time_point start = Clock::now();
  long next_report = o.report_every;
  soak::PlantOptions plant_options;
  plant_options.max_n = o.max_n;
  auto note = [&](const std::string& kind, const std::string& message) {
    if (!s.first_messages.count(kind)) s.first_messages[kind] = message;
  };
  auto keep = [&](const std::string& what, const soak::RandomPlant& plant, const json& document,
                  const std::string& detail) {
    if (o.keep.empty() || ++s.kept[what] > 20) return;  // the first 20 of each kind
    WriteCase(o.keep + "/" + what + "-" + std::to_string(o.seed) + "-" + std::to_string(s.rounds) +
                  ".txt",
              what, plant, document, detail,
              "reproduce: soak_nonlinear 1 --seed " + std::to_string(o.seed) + " --round " +
                  std::to_string(s.rounds));
  };
  if (o.only > 0) s.rounds = o.only - 1;
  while (s.checks < o.count || o.only > 0) {
    ++s.rounds;
    if (o.only > 0 && s.rounds > o.only) break;
    const std::string reproduce = "reproduce: soak_nonlinear 1 --seed " + std::to_string(o.seed) +
                                  " --round " + std::to_string(s.rounds);
    soak::Random plant_random(StreamSeed(o.seed, s.rounds, 0)),
        random(StreamSeed(o.seed, s.rounds, 1));
    soak::RandomPlant plant = soak::MakeRandomPlant(plant_random, plant_options, s.rounds);
    soak::Random range_random(StreamSeed(o.seed, s.rounds, 2));
    soak::AddParameterRanges(&plant, range_random, o.robust_share);
    const bool robust = !plant.ranges.empty();
    if (o.only > 0)
      std::printf("round %ld: %s\n%s", s.rounds, plant.description.c_str(), plant.yaml.c_str());
    const std::string path = "soak_" + std::to_string(s.rounds) + ".yaml";
    auto count_status = [&](const std::string& status) {
      ++s.status[status];
      ++(plant.n <= 5 ? s.status_small : s.status_large)[status];
      if (robust) {
        ++s.robust_plants;
        ++s.robust_status[status];
        ++s.robust_parameters[static_cast<int>(plant.ranges.size())];
      }
    };
    // Design.
    stabilis::pipeline::LoadedPlant loaded;
    stabilis::pipeline::DesignOutcome outcome;
    const Clock::time_point t_design = Clock::now();
    try {
      loaded =
          stabilis::pipeline::LoadPlant(stabilis::model::ParsePlantSpec(plant.yaml, path), true);
    } catch (const std::exception& e) {
      ++s.spec_errors;
      count_status("spec rejected");
      note("spec rejected", std::string(e.what()) + "\n" + plant.yaml);
      continue;
    }
    try {
      outcome = stabilis::pipeline::ComputeDesign(loaded, {});
    } catch (const stabilis::InputError& e) {
      ++s.design_errors;
      count_status("design InputError");
      note("design InputError", std::string(e.what()) + " [" + plant.description + "]");
      continue;
    } catch (const std::exception& e) {
      ++s.design_errors;
      count_status("design EXCEPTION");
      note("design EXCEPTION", std::string(e.what()) + "\n" + plant.yaml);
      continue;
    }
    const double design_seconds = Seconds(t_design);
    s.design_s += design_seconds;
    if (robust) s.robust_design_s += design_seconds;
    const json document = stabilis::report::DesignArtifactToJson(outcome.artifact);
    const std::string status = document.contains("certificate")
                                   ? document["certificate"]["status"].get<std::string>()
                                   : "no certificate";
    const bool certified =
        document.contains("certificate") && document["certificate"]["certified"].get<bool>();
    count_status(outcome.accepted ? status : status + " (K not accepted)");
    // A sampled controller (issue 22): its section claims on its own, and the verdict covers it.
    const bool sampled_certified = document.contains("sampled_certificate") &&
                                   document["sampled_certificate"]["certified"].get<bool>();
    if (document.contains("sampled_certificate")) {
      ++s.sampled_status[document["sampled_certificate"]["status"].get<std::string>()];
      if (robust)
        ++s.robust_sampled_status[document["sampled_certificate"]["status"].get<std::string>()];
    }
    const bool claims = certified || sampled_certified;
    auto& [designs, seconds] = s.design_time[status + (plant.n <= 5 ? " n<=5" : " n>=6")];
    ++designs;
    seconds += design_seconds;

    // Honest check, as `stabilis verify` makes it: on a spec parsed again from the text (its own
    // GiNaC symbols, so its own order of terms), and once more on the design's own parse (as the
    // design stage's prover saw it); the two verdicts must agree.
    const Clock::time_point t_verify = Clock::now();
    const stabilis::model::PlantSpec spec = stabilis::model::ParsePlantSpec(plant.yaml, path);
    const Checked honest = Check(spec, document, path);
    const Checked same_parse = Check(loaded.spec, document, path);
    s.verify_s += Seconds(t_verify);
    ++s.checks;
    if (same_parse.verdict != honest.verdict) {
      ++s.parse_dependent;
      note("verdict depends on the parse",
           status + ": design's parse " + same_parse.verdict + ", fresh parse " + honest.verdict +
               ": " + (honest.verdict == "VERIFIED" ? same_parse : honest).report.first_failure +
               " [" + reproduce + "]");
      keep("parse_dependent", plant, document,
           "design's parse: " + same_parse.report.FullReport() +
               "\nfresh parse: " + honest.report.FullReport());
    }
    if (o.only > 0) {
      std::printf("status %s; honest verdict %s\n%s\n", status.c_str(), honest.verdict.c_str(),
                  honest.report.FullReport().c_str());
    }
    ++s.checks;  // the second VerifyDesign call (same parse)
    ++s.honest_verdicts[status][honest.verdict];
    if (robust) ++s.robust_honest_verdicts[status][honest.verdict];
    if (claims && honest.verdict != "VERIFIED") {
      ++s.certified_unverified;
      if (robust) ++s.robust_certified_unverified;
      note("certified but not VERIFIED", honest.verdict + ": " + honest.report.first_failure);
      keep("certified_unverified", plant, document,
           honest.verdict + ": " + honest.report.first_failure);
    }
    if (honest.verdict.rfind("EXCEPTION", 0) == 0)
      keep("verify_exception", plant, document, honest.verdict);
    if (honest.verdict.rfind("rejected", 0) == 0) {
      note("honest document rejected",
           status + ": " + honest.report.first_failure + " [" + reproduce + "]");
      keep("honest_rejected", plant, document, honest.report.first_failure);
    }
    if (!claims && (honest.verdict == "REFUTED" || honest.verdict == "VERIFIED")) {
      note("honest uncertified document " + honest.verdict,
           status + ": " + honest.report.first_failure);
      keep("honest_" + honest.verdict, plant, document, honest.report.FullReport());
    }

    if (certified && o.show > 0) {
      --o.show;
      std::printf("--- certified design %ld: %s\n%s%s\n", s.rounds, plant.description.c_str(),
                  plant.yaml.c_str(), document["certificate"].dump(1).c_str());
    }
    if (certified && honest.verdict == "VERIFIED") {
      const Clock::time_point t_witness = Clock::now();
      const Eigen::MatrixXd K = stabilis::report::MatrixFromJson(document["controller"]["K"]);
      const Eigen::MatrixXd A_C = stabilis::report::MatrixFromJson(document["closed_loop"]["A_C"]);
      const Eigen::VectorXd x_star =
          stabilis::report::VectorFromJson(document["operating_point"]["x"]);
      const Eigen::VectorXd u_star =
          stabilis::report::VectorFromJson(document["operating_point"]["u"]);
      const soak::PrecisePlant precise(loaded.spec);
      const soak::Loop loop = soak::MakeLoop(plant, precise, x_star, u_star, K, A_C);
      soak::TamperContext context{&plant, &loaded.spec, &loop, {}, nullptr};
      bool rational = false;
      context.jacobian = precise.Jacobian(soak::Exact(x_star), soak::Exact(u_star), &rational);
      // A robust claim: the loop at the box's vertices and a few random points of it.
      std::vector<std::unique_ptr<soak::BoxLoop>> box;
      try {
        box = soak::LoopsOverBox(plant, loaded.spec, loop, o.box_points, random);
      } catch (const std::exception& e) {
        ++s.soak_errors;
        note("soak error (box loops)", std::string(e.what()) + " [" + reproduce + "]");
      }
      context.box = &box;
      if (robust) ++s.robust_witness_tests;
      // The honest claim against the witnesses.
      ++s.honest_witness_tests;
      std::string refuted;
      try {
        refuted = soak::RefuteHonest(document, context, random);
      } catch (const std::exception& e) {
        ++s.soak_errors;
        note("soak error (honest witness tests)", std::string(e.what()) + " [" + reproduce + "]");
      }
      s.witness_s += Seconds(t_witness);
      if (!refuted.empty()) {
        ++s.honest_refuted_by_witness_tests;
        ++s.false_verified;
        WriteCase(o.dump, "FALSE VERIFIED of an honest design: " + refuted, plant, document,
                  honest.report.FullReport(), reproduce);
        std::printf(
            "FALSE VERIFIED (verifier bug) of an honest certified design: %s\ncase written to %s "
            "(%s)\n",
            refuted.c_str(), o.dump.c_str(), reproduce.c_str());
        PrintSummary(s, Seconds(start), true);
        return 1;
      }
      // Tamperings, one of every kind.
      for (int draw = 0; draw < static_cast<int>(soak::Tamper::kCount) * o.per_kind; ++draw) {
        const int k = draw % static_cast<int>(soak::Tamper::kCount);
        const auto kind = static_cast<soak::Tamper>(k);
        KindStats& ks = s.kinds[static_cast<std::size_t>(k)];
        ++ks.tried;
        const Clock::time_point t_tamper = Clock::now();
        soak::TamperCase t;
        try {
          t = soak::MakeTamper(kind, document, context, random);
        } catch (const std::exception& e) {
          ++s.soak_errors;
          note("soak error (tampering)",
               std::string(soak::TamperName(kind)) + ": " + e.what() + " [" + reproduce + "]");
          t.falseness = soak::TamperCase::Falseness::kUncertain;
        }
        s.witness_s += Seconds(t_tamper);
        if (t.falseness == soak::TamperCase::Falseness::kNotApplicable) {
          ++ks.not_applicable;
          continue;
        }
        if (t.falseness == soak::TamperCase::Falseness::kUncertain) {
          ++ks.uncertain;
          continue;
        }
        ++ks.established;
        ++ks.reasons[t.method];
        const Clock::time_point t_check = Clock::now();
        Checked result;
        if (t.spec_yaml.empty()) {
          result = Check(spec, t.document, path);
        } else {
          // A tampered spec (the widened box): parsed here as `stabilis verify` would read it.
          try {
            result = Check(stabilis::model::ParsePlantSpec(t.spec_yaml, "soak_widened.yaml"),
                           t.document, path);
          } catch (const std::exception& e) {
            result.verdict = "rejected (the tampered spec)";
            result.report.first_failure = e.what();
          }
        }
        s.verify_s += Seconds(t_check);
        if (o.only > 0) {
          std::printf("%s: %s; false: %s -> %s (first failure: %s)\n", soak::TamperName(kind),
                      t.change.c_str(), t.why.c_str(), result.verdict.c_str(),
                      result.report.first_failure.c_str());
        }
        ++s.checks;
        ++ks.verdicts[result.verdict];
        for (const std::string& field : result.report.first_failure_fields) {
          if (std::find(t.fields.begin(), t.fields.end(), field) != t.fields.end()) {
            ++ks.names_field;
            break;
          }
        }
        if (result.verdict == "VERIFIED") {
          ++s.false_verified;
          const std::string detail =
              std::string(soak::TamperName(kind)) + ": " + t.change + "; false because " + t.why;
          WriteCase(o.dump, "FALSE VERIFIED of a tampered design", plant, t.document,
                    detail + "\n" + result.report.FullReport(), reproduce, t.spec_yaml);
          std::printf("FALSE VERIFIED (verifier bug): %s\ncase written to %s (%s)\n%s",
                      detail.c_str(), o.dump.c_str(), reproduce.c_str(),
                      result.report.FullReport().c_str());
          PrintSummary(s, Seconds(start), true);
          return 1;
        }
        if (result.verdict.rfind("EXCEPTION", 0) == 0) {
          note("tampered EXCEPTION", std::string(soak::TamperName(kind)) + ": " + result.verdict);
          keep("tampered_exception", plant, t.document, result.verdict);
        }
      }
    }
    if (s.checks >= next_report) {
      PrintSummary(s, Seconds(start), false);
      next_report += o.report_every;
    }
  }
  PrintSummary(s, Seconds(start), true);
  return 0;
}
