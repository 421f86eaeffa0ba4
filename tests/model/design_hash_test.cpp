// The design hash (model/design_hash.hpp): what a design depends on changes it, experiments,
// presentation, comments and layout do not (issue 17, "No override of a start").
#include "stabilis/model/design_hash.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "stabilis/model/spec.hpp"

namespace stabilis::model {
namespace {

std::string FuelCellText() {
  std::ifstream in(std::string(STABILIS_SOURCE_DIR) + "/problems/fuel_cell.yaml", std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// `text` with its one occurrence of `from` replaced by `to`.
std::string Edited(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from << " is not unique";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

PlantSpec Parse(const std::string& text) { return ParsePlantSpec(text, "fuel_cell.yaml"); }

TEST(DesignHash, IsStoredAndRecomputedAlike) {
  const PlantSpec spec = Parse(FuelCellText());
  EXPECT_EQ(spec.design_hash.size(), 64u);
  EXPECT_EQ(spec.design_hash, SpecDesignHash(spec));
  EXPECT_NE(spec.design_hash, spec.hash);
  // A spec put together in code (no parsed tree) hashes its text.
  PlantSpec bare = spec;
  bare.parsed.reset();
  EXPECT_EQ(SpecDesignHash(bare), spec.design_hash);
}

TEST(DesignHash, ExperimentsPresentationAndLayoutDoNotChangeIt) {
  const std::string text = FuelCellText();
  const PlantSpec spec = Parse(text);
  struct Case {
    const char* what;
    std::string text;
  };
  const Case cases[] = {
      {"a comment", text + "\n# edited\n"},
      {"simulation.x0", Edited(text, "  x0: 5\n", "  x0: [1, 2, 3]\n")},
      {"simulation.t_final", Edited(text, "  t_final: 1\n", "  t_final: 0.5\n")},
      {"simulation seed", Edited(text, "  seed: 1\n", "  seed: 7\n")},
      {"baseline",
       Edited(text, "switching_gain: [0.875, 1.75, 8.75]", "switching_gain: [1, 1.75, 8.75]")},
      {"title", Edited(text, "title: ", "title: Edited ")},
      {"name", Edited(text, "name: fuel_cell\n", "name: fuel_cell_2\n")},
      {"notes", Edited(text, "notes: >\n", "notes: >\n  One more line.\n")},
      {"block instead of flow style",
       Edited(text, "  states: [0, 0, 0]\n", "  states:\n    - 0\n    - 0\n    - 0\n")},
      {"indentation",
       Edited(text, "  psi: 0.1\n  S: identity\n", "    psi: 0.1\n    S: identity\n")},
      {"top-level order", Edited(text, "certificate:\n  psi: 0.1\n  S: identity\n", "") +
                              "certificate:\n  psi: 0.1\n  S: identity\n"},
  };
  for (const Case& c : cases) {
    const PlantSpec edited = Parse(c.text);
    EXPECT_NE(edited.hash, spec.hash) << c.what;
    EXPECT_EQ(edited.design_hash, spec.design_hash) << c.what;
  }
}

TEST(DesignHash, WhatADesignDependsOnChangesIt) {
  const std::string text = FuelCellText();
  const PlantSpec spec = Parse(text);
  struct Case {
    const char* what;
    std::string text;
  };
  const Case cases[] = {
      {"a parameter", Edited(text, "{value: 353, unit: K}", "{value: 354, unit: K}")},
      {"a parameter written otherwise",
       Edited(text, "{value: 353, unit: K}", "{value: 353.0, unit: K}")},
      {"a unit", Edited(text, "{value: 353, unit: K}", "{value: 353, unit: degK}")},
      {"the dynamics", Edited(text, "Rm*Tm/VC*2*Kr*Ac*u3 + ", "Rm*Tm/VC*2*Kr*Ac*u3*1.01 + ")},
      {"the operating point", Edited(text, "  inputs: [0, 0, 0]\n", "  inputs: [0, 0, 1]\n")},
      {"the controller", Edited(text, "u3: {x3: 10}", "u3: {x3: 11}")},
      {"the certificate", Edited(text, "  psi: 0.1\n", "  psi: 0.2\n")},
      {"the uncertainty", Edited(text, "  state: [5, 5, 5]\n", "  state: [5, 5, 6]\n")},
      {"a bound", Edited(text, "{name: x1, unit: Pa,", "{name: x1, unit: Pa, bounds: [-10, 10],")},
      {"the states' order",
       Edited(text,
              "  - {name: x1, unit: Pa, description: hydrogen partial pressure P_H2}\n"
              "  - {name: x2, unit: Pa, description: oxygen partial pressure P_O2}\n",
              "  - {name: x2, unit: Pa, description: oxygen partial pressure P_O2}\n"
              "  - {name: x1, unit: Pa, description: hydrogen partial pressure P_H2}\n")},
      {"an input's bounds",
       Edited(text, "{name: u1, description:", "{name: u1, bounds: [-5, 5], description:")},
  };
  for (const Case& c : cases) {
    const PlantSpec edited = Parse(c.text);
    EXPECT_NE(edited.design_hash, spec.design_hash) << c.what;
  }
}

TEST(DesignHash, MatchComparesTheDesignHashWhenTheDocumentHasOne) {
  const std::string text = FuelCellText();
  const PlantSpec spec = Parse(text);
  const PlantSpec started_elsewhere = Parse(Edited(text, "  x0: 5\n", "  x0: 1\n"));
  const PlantSpec other_gain = Parse(Edited(text, "u3: {x3: 10}", "u3: {x3: 11}"));

  SpecMatch m = MatchSpecHashes(started_elsewhere, spec.hash, spec.design_hash);
  EXPECT_TRUE(m.same) << m.detail;
  EXPECT_EQ(m.field, "spec.design_sha256");
  EXPECT_NE(m.detail.find("differs only in what no design depends on"), std::string::npos)
      << m.detail;
  m = MatchSpecHashes(other_gain, spec.hash, spec.design_hash);
  EXPECT_FALSE(m.same);
  EXPECT_EQ(m.field, "spec.design_sha256");

  // An older document (no design hash) is compared by the file's hash: any edit counts.
  m = MatchSpecHashes(spec, spec.hash, "");
  EXPECT_TRUE(m.same) << m.detail;
  EXPECT_EQ(m.field, "spec.sha256");
  m = MatchSpecHashes(started_elsewhere, spec.hash, "");
  EXPECT_FALSE(m.same);
  EXPECT_EQ(m.field, "spec.sha256");
}

}  // namespace
}  // namespace stabilis::model
