// The objects the pipeline bindings share: a Problem (a spec read and checked once, with its
// plant loaded on first use) and the lock every pipeline call takes.
//
// Threads: GiNaC's expressions are reference-counted without atomics, so two pipeline calls must
// not run at once. Each call releases the GIL first (other Python threads run on: plotting, a
// notebook's UI) and then takes CoreLock(), in that order, so a call waiting for the lock never
// holds the GIL that a running call's progress callback needs. The matrix-level functions
// (place, lyap, controllability) touch no GiNaC and take no lock.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <string>

#include "stabilis/homotopy/homotopy_problem.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/pipeline/plant.hpp"
#include "stabilis/report/design_json.hpp"

namespace stabilis::python {

std::mutex& CoreMutex();

// Runs f() with the GIL released and CoreMutex() held (in that order).
template <class F>
auto WithCore(F&& f) {
  pybind11::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(CoreMutex());
  return f();
}

class Problem {
 public:
  // Reads and checks every section (positioned InputError before anything is computed).
  static std::shared_ptr<Problem> Load(const std::string& path);
  static std::shared_ptr<Problem> FromYaml(const std::string& text, const std::string& name);
  // Destroys under CoreMutex() too: GiNaC's shared numbers are reference-counted without atomics.
  static void Delete(Problem* problem);

  const model::PlantSpec& spec() const { return spec_; }
  bool is_homotopy() const { return is_homotopy_; }
  // The plant at its operating point (trim solved). Call with CoreMutex() held.
  // @throws InputError when the trim fails or for a homotopy spec.
  const pipeline::LoadedPlant& Plant() const;
  // The homotopy problem. Call with CoreMutex() held. @throws InputError for a state-feedback spec.
  const homotopy::HomotopyProblem& Homotopy() const;

 private:
  explicit Problem(model::PlantSpec spec);
  model::PlantSpec spec_;
  bool is_homotopy_ = false;
  mutable std::shared_ptr<pipeline::LoadedPlant> plant_;
  mutable std::shared_ptr<homotopy::HomotopyProblem> homotopy_;
};

// The Python-side design: design.json's text exactly as `stabilis design` writes it, parsed, and
// what the design stage said about it when it was computed in this process.
struct Design {
  std::string text;   // design.json
  std::string name;   // where it came from, for messages ("<design of fuel_cell>", a path)
  nlohmann::json document;
  bool homotopy = false;  // a homotopy design document (schema stabilis.homotopy-design)
  std::shared_ptr<const report::DesignArtifact> parsed;  // state feedback only
  std::vector<std::string> warnings;

  // @throws InputError for text that is not a design document.
  static std::shared_ptr<Design> FromText(std::string text, std::string name, std::vector<std::string> warnings = {});
};

}  // namespace stabilis::python
