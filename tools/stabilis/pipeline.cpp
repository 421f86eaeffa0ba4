#include "pipeline.hpp"

namespace stabilis::cli {

std::string g_command_line;

std::string CommandLine(int argc, char** argv) {
  std::string line = "stabilis";
  for (int i = 1; i < argc; ++i) line += std::string(" ") + argv[i];
  return line;
}

}  // namespace stabilis::cli
