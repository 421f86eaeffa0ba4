// The front of the pipeline (lib/stabilis/pipeline/plant.hpp) and the command line, for banners
// and design.json's generator field.
#pragma once

#include <string>

#include "stabilis/pipeline/plant.hpp"

namespace stabilis::cli {

using pipeline::LoadedPlant;
using pipeline::LoadPlant;

std::string CommandLine(int argc, char** argv);
extern std::string g_command_line;

}  // namespace stabilis::cli
