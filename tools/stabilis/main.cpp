// The `stabilis` command line: one binary, one subcommand per pipeline stage (DESIGN.md).
#include <dlfcn.h>
#include <fmt/core.h>

#include <cstdlib>
#include <exception>
#include <iostream>
#include <vector>

#include "cli.hpp"
#include "pipeline.hpp"
#include "stabilis/design/designer.hpp"
#include "stabilis/model/error.hpp"

namespace {

// OpenBLAS (Debian's BLAS here) starts one thread per core and spins them on every call. The
// CLI's BLAS calls are small (the semidefinite programs' blocks are n x n; a design's Lyapunov
// solves are n <= tens) or gain nothing from a second thread (`stabilis lyap` at n = 800: 0.81 s
// with two threads, 0.82 s with one), while the spinning costs CPU that a second job on the other
// core wants (the 12-parameter robust benchmark: 24.4 s wall and 32.5 s CPU with two threads,
// 24.0 s and 23.9 s with one). So the CLI runs OpenBLAS on one thread, set
// here before any other thread exists (the call is not safe once they do), unless the user
// chose a thread count; without OpenBLAS underneath, the symbol is absent and nothing happens.
void OneBlasThreadUnlessChosen() {
  if (std::getenv("OPENBLAS_NUM_THREADS") != nullptr || std::getenv("OMP_NUM_THREADS") != nullptr) return;
  using SetThreads = void (*)(int);
  if (void* symbol = dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) reinterpret_cast<SetThreads>(symbol)(1);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace stabilis::cli;
  OneBlasThreadUnlessChosen();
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
