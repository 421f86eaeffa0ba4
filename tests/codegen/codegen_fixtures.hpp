// The tapes the code-generation tests print and compare (tests/codegen): built the same way by
// the build-time generator (generate_codegen_fixtures.cpp, which writes them as C++) and by the
// test (tape_codegen_test.cpp, which evaluates them with Tape::Evaluate). Tape compilation does
// not depend on GiNaC's per-process term order (tape.hpp), so both processes get the same
// program.
//   <problem>_homotopy  A, B, H of eqs. (9)-(11) over (x, z, Λ), the very tape HomotopySystem
//                       evaluates, for the three homotopy problems of Borisevich & Schullerus
//   manipulator_f       f, ∂f/∂x, ∂f/∂u of problems/manipulator.yaml over (x, u)
//   functions           every tape operation (sqrt, pow in its three forms, exp, ..., abs,
//                       folded constants, negative powers) over two inputs a ∈ (0, 2), b
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/homotopy/homotopy_system.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/model/tape.hpp"

namespace stabilis::codegen_testing {

struct NamedTape {
  std::string name;
  model::Tape tape;
  // Random test points: input i uniform in [lo[i], hi[i]].
  std::vector<double> lo, hi;
};

inline std::string ProblemPath(const std::string& name, const std::string& source_dir) {
  return source_dir + "/problems/" + name + ".yaml";
}

inline std::vector<NamedTape> BuildFixtureTapes(const std::string& source_dir) {
  std::vector<NamedTape> tapes;
  for (const char* problem : {"fold_scalar", "mimo_example", "induction_motor"}) {
    const model::PlantSpec spec = model::ReadPlantSpec(ProblemPath(problem, source_dir));
    const homotopy::HomotopyProblem hp = homotopy::LoadHomotopyProblem(spec);
    const homotopy::HomotopySystem system(hp.model, hp.fl);
    NamedTape t{std::string(problem) + "_homotopy", system.tape(), {}, {}};
    for (int i = 0; i < system.n() + system.nz(); ++i) {
      t.lo.push_back(-2);
      t.hi.push_back(2);
    }
    for (int l = 0; l < system.r_max(); ++l) {
      t.lo.push_back(l == 0 ? 0 : -2);
      t.hi.push_back(l == 0 ? 1 : 2);
    }
    tapes.push_back(std::move(t));
  }
  {
    const model::PlantModel plant(model::ReadPlantSpec(ProblemPath("manipulator", source_dir)));
    std::vector<GiNaC::symbol> inputs = plant.x();
    inputs.insert(inputs.end(), plant.u().begin(), plant.u().end());
    std::vector<GiNaC::ex> outputs = plant.f();
    outputs.insert(outputs.end(), plant.dfdx().entries.begin(), plant.dfdx().entries.end());
    outputs.insert(outputs.end(), plant.dfdu().entries.begin(), plant.dfdu().entries.end());
    NamedTape t{"manipulator_f", model::Tape::Compile(outputs, inputs), {}, {}};
    t.lo.assign(inputs.size(), -2);
    t.hi.assign(inputs.size(), 2);
    tapes.push_back(std::move(t));
  }
  {
    const GiNaC::symbol a("a"), b("b");
    const std::vector<GiNaC::ex> outputs = {
        GiNaC::sin(a) + GiNaC::cos(b),
        GiNaC::tan(a) * GiNaC::tanh(b),
        GiNaC::atan(a) / GiNaC::exp(b),
        GiNaC::log(a) * GiNaC::abs(b),
        GiNaC::sqrt(a) + GiNaC::pow(a, b),
        GiNaC::pow(2, b) - 3 * a * b,
        GiNaC::pow(a, GiNaC::numeric(3, 10)) + GiNaC::pow(a, -3) +
            GiNaC::pow(a, GiNaC::numeric(5, 2)),
        GiNaC::numeric(13, 4),
        GiNaC::Pi * a + GiNaC::numeric(1, 3) * b * b - a / (1 + b * b),
        GiNaC::numeric(-7, 10) * a + GiNaC::numeric(2, 9) * b,
        a,
    };
    NamedTape t{"functions", model::Tape::Compile(outputs, {a, b}), {0.05, -2}, {2, 2}};
    tapes.push_back(std::move(t));
  }
  return tapes;
}

}  // namespace stabilis::codegen_testing
