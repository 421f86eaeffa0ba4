// The design stage (lib/stabilis/pipeline/design_stage.hpp) with the CLI's command line.
#pragma once

#include "pipeline.hpp"
#include "stabilis/pipeline/design_stage.hpp"

namespace stabilis::cli {

using pipeline::DesignOutcome;
using pipeline::DesignRequest;
using pipeline::MakeClosedLoopModel;

inline DesignOutcome RunDesignStage(const LoadedPlant& p, DesignRequest request) {
  request.command = g_command_line;
  return pipeline::ComputeDesign(p, request);
}

inline certify::CertificateOptions CliProvingOptions(const LoadedPlant& p, const design::Design& d,
                                                  certify::CertificateOptions options) {
  return pipeline::ProvingOptions(p, d, std::move(options), g_command_line);
}

}  // namespace stabilis::cli
