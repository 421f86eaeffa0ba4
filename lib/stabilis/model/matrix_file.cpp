#include "stabilis/model/matrix_file.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "stabilis/model/error.hpp"
#include "stabilis/model/matrix_market.hpp"
#include "stabilis/model/npy.hpp"

namespace stabilis::model {
namespace {

std::string MatrixFileExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

}  // namespace

Eigen::MatrixXd ReadMatrixFile(const std::string& path) {
  const std::string extension = MatrixFileExtension(path);
  if (extension == ".mtx") return ReadMatrixMarket(path);
  if (extension == ".npy") return ReadNpy(path);
  const std::string found =
      extension.empty() ? "no extension" : "the extension '" + extension + "'";
  throw InputError({path, 0, 0}, "unknown matrix file type (" + found +
                                     "): expected Matrix Market (.mtx) or NumPy (.npy)");
}

std::string FormatMatrixFile(const std::string& path, const Eigen::MatrixXd& M,
                             std::string_view comment) {
  return MatrixFileExtension(path) == ".npy" ? FormatNpy(M) : FormatMatrixMarket(M, comment);
}

}  // namespace stabilis::model
