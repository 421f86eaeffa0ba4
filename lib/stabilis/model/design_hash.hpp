// The design hash of a spec: SHA-256 of only what a design depends on, so that a design.json
// stays the design of its spec when the spec's experiments or presentation change (a new
// simulation.x0, a comment), and stops being it when anything a design, its certificate or the
// verifier reads changes (issue 17, "No override of a start").
//
// What is hashed: a canonical serialisation of the spec's parsed YAML tree (model/spec.cpp) with
// the top-level sections of kExperimentSections removed. The design, certify and verify stages
// read the plant (`stabilis`, `parameters`, `states`, `inputs`, `dynamics`, `outputs`,
// `operating_point`, `uncertainty`) and `controller`, `certificate` and `homotopy`; those and any
// other top-level key are hashed. Only `simulation`, `baseline` and `scenarios` (what
// `simulate` and `report` run: starts, durations, disturbances, seeds, published numbers, the
// sliding-mode baseline) and `name`, `title`, `source`, `notes` (labels and free text of the
// report; no stage computes anything from a problem's name, DESIGN.md) are left out.
//
// The serialisation: the remaining top-level sections in sorted key order (the readers look them
// up by name); inside a section, mappings in file order (the order of states, inputs and
// parameters is their meaning) and sequences in order; every scalar as its tag and its text
// exactly as parsed (so `1` and `1.0`, or a quoted and a plain `1`, differ), a null as null, all
// length-prefixed so that no two trees serialise alike. Comments, blank lines, indentation, flow
// or block style, and the excluded sections do not enter it; anchors and aliases enter as the
// nodes they stand for. Any change of dynamics, parameters, operating point, controller,
// certificate settings, uncertainty, bounds or units changes it.
#pragma once

#include <string>
#include <vector>

#include "stabilis/model/spec.hpp"

namespace stabilis::model {

// The top-level sections no design depends on: experiments and presentation only.
const std::vector<std::string>& ExperimentSections();

// The design hash of `spec` (lower-case hex), computed from its parsed tree (or its raw_text
// when it has none). ReadPlantSpec stores it as PlantSpec::design_hash.
std::string SpecDesignHash(const PlantSpec& spec);

// How a document's record of its spec compares with `spec`: by the design hash when the document
// has one (`design_sha256` non-empty), by the file's hash otherwise (documents written before the
// design hash existed). The verifier calls it with the spec it is given, which it trusts; the hash
// is recomputed from the spec's tree, never read from a field.
struct SpecMatch {
  bool same = false;
  std::string field;   // the document's field compared: "spec.design_sha256" or "spec.sha256"
  std::string detail;  // for people: which hashes were compared and, if different, that they are
};
SpecMatch MatchSpecHashes(const PlantSpec& spec, const std::string& file_sha256,
                          const std::string& design_sha256);

}  // namespace stabilis::model
