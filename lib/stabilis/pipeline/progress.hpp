// What a long stage tells the person waiting (`report`, `tune`, `simulate --seeds`): one callback,
// called with a stage's name when it begins (total = 0) and, inside a stage that counts, after
// each step (a Monte Carlo run, a ψ or Ts evaluation) with the steps done and the total.
// The CLI draws it on a terminal only (tools/stabilis/cli.cpp TerminalProgress); Python and
// other callers leave it empty, and nothing is computed differently either way.
#pragma once

#include <functional>
#include <string>

namespace stabilis::pipeline {

using Progress = std::function<void(const std::string& label, int done, int total)>;

// Calls progress(stage, 0, 0) when there is a callback.
inline void BeginStage(const Progress& progress, const std::string& stage) {
  if (progress) progress(stage, 0, 0);
}

}  // namespace stabilis::pipeline
