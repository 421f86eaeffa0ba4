// Runs the built `stabilis` binary and captures its exit code, stdout and stderr.
#pragma once

#include <sys/wait.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <filesystem>
#include <string>

#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/matrix_file.hpp"

namespace stabilis::testing {

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// `arguments` is pasted into a shell command line after the binary's path.
inline RunResult RunStabilis(const std::string& arguments) {
  static int counter = 0;
  const std::string base = std::string(STABILIS_BINARY_DIR) + "/cli_test_" +
                           std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string command = std::string(STABILIS_BINARY_DIR) + "/bin/stabilis " + arguments +
                              " >" + base + ".out 2>" + base + ".err";
  const int status = std::system(command.c_str());
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = Slurp(base + ".out");
  result.err = Slurp(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return result;
}

inline std::string Problem(const std::string& name) {
  return std::string(STABILIS_SOURCE_DIR) + "/problems/" + name;
}

// A scratch folder per test (removed afterwards): Path(name) inside it; Write() puts a matrix there
// in the format its extension names (.mtx or .npy), WriteText() any text.
class ScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("stabilis_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name() + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const Eigen::MatrixXd& M) const {
    const std::string path = Path(name);
    std::ofstream(path, std::ios::binary) << model::FormatMatrixFile(path, M);
    return path;
  }
  std::string WriteText(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name), std::ios::binary) << text;
    return Path(name);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

}  // namespace stabilis::testing
