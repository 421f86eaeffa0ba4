// Shared plumbing of the `stabilis` subcommands: exit codes, error reporting, atomic output.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <string>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/pipeline/progress.hpp"
#include "stabilis/report/markdown.hpp"

namespace stabilis::cli {

// Exit codes of the CLI contract (DESIGN.md, README.md): 0 success, 1 a negative verdict, 2 bad
// input (nothing written), 3 an internal error (a bug or an unexpected failure of a dependency:
// stabilis: internal error: ... on stderr).
enum ExitCode : int { kSuccess = 0, kNegativeVerdict = 1, kBadInput = 2, kInternalError = 3 };

// A subcommand's body returns its exit code; InputError and CLI usage errors are turned into
// "FILE:LINE:COL: error: ..." on stderr and exit code 2 by the dispatcher.
using CommandBody = std::function<int()>;

struct Command {
  CLI::App* app;
  CommandBody run;
};

Command AddCheckCommand(CLI::App& parent);
Command AddDesignCommand(CLI::App& parent);
Command AddVerifyCommand(CLI::App& parent);
Command AddLyapCommand(CLI::App& parent);
Command AddTuneCommand(CLI::App& parent);
Command AddExportCommand(CLI::App& parent);
Command AddSimulateCommand(CLI::App& parent);
Command AddReportCommand(CLI::App& parent);
Command AddPlaceCommand(CLI::App& parent);
Command AddCtrbCommand(CLI::App& parent);

// A of --a and B of --b (Matrix Market or .npy, model::ReadMatrixFile), A n×n with n ≥ 1 and B n×m
// with m ≥ 1 (matrix_args.cpp). @throws InputError naming the file whose shape is wrong.
struct MatrixPair {
  Eigen::MatrixXd A, B;
};
MatrixPair ReadMatrixPair(const std::string& a_path, const std::string& b_path);

// Writes `text` to `path` atomically: a temporary file in the same folder, then rename, so a
// reader never sees a partial file and a failure leaves no file. @throws InputError.
void WriteFileAtomically(const std::string& path, const std::string& text);

// Creates an output folder (and its parents) if it is missing. @throws InputError naming the
// folder when it cannot be created (a file in the way, no permission, a read-only file system).
void CreateOutputFolder(const std::string& path);

// Creates `out_dir` and writes every file of `files` (name → contents) into it atomically.
void WriteFilesInto(const std::string& out_dir, const std::map<std::string, std::string>& files);

// A report's last step: WriteFilesInto, then prints "wrote N files to DIR" or, with `json`, one document {out_dir, files,
// exit_code, summary} (summary: the parsed summary.json of `files`, if there is one).
void WriteReportFiles(const std::string& out_dir, const std::map<std::string, std::string>& files, bool json,
                      int exit_code);

// The progress of a long command (pipeline/progress.hpp) on stderr when stderr is a terminal: a
// line per stage, a bar per counted stage (Monte Carlo, ψ or Ts evaluations); else nothing.
pipeline::Progress TerminalProgress();

// Prints a JSON document on stdout (the only thing printed there under --json).
void PrintJson(const nlohmann::json& document);

using report::Num;

}  // namespace stabilis::cli
