// The `stabilis` command line: one binary, one subcommand per pipeline stage (DESIGN.md).
#include <fmt/core.h>

#include <exception>
#include <iostream>
#include <vector>

#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/design/designer.hpp"
#include "stabilis/model/error.hpp"

int main(int argc, char** argv) {
  using namespace stabilis::cli;
  CLI::App app{"Stabilis: design controllers for nonlinear plants and prove them stable"};
  app.set_version_flag("--version", std::string("stabilis ") + STABILIS_VERSION);
  app.require_subcommand(1);
  std::vector<Command> commands = {AddCheckCommand(app), AddDesignCommand(app), AddVerifyCommand(app), AddLyapCommand(app), AddTuneCommand(app),
                                   AddExportCommand(app), AddSimulateCommand(app),
                                   AddReportCommand(app), AddPlaceCommand(app), AddCtrbCommand(app)};
  for (auto& command : commands) command.app->set_version_flag("--version", std::string("stabilis ") + STABILIS_VERSION);

  g_command_line = CommandLine(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help/version or the usage error
    return code == 0 ? kSuccess : kBadInput;
  }
  try {
    for (auto& command : commands) {
      if (command.app->parsed()) return command.run();
    }
  } catch (const stabilis::design::UncontrollablePlantError& e) {
    std::cerr << e.what() << "\n";  // a negative verdict on a well-formed request
    return kNegativeVerdict;
  } catch (const stabilis::InputError& e) {
    std::cerr << e.what() << "\n";
    return kBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "stabilis: error: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "stabilis: internal error: " << e.what() << "\n";
    return kInternalError;
  }
  return kBadInput;
}
