#include "cli.hpp"

#include <unistd.h>


#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>

#include "stabilis/model/error.hpp"

namespace stabilis::cli {

void WriteFileAtomically(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::random_device entropy;
  const fs::path temporary =
      folder / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                std::to_string(entropy()));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError({path, 0, 0}, "cannot write into " + folder.string());
    out << text;
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw InputError({path, 0, 0}, "writing failed (disk full?)");
    }
  }
  std::error_code error;
  fs::rename(temporary, target, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw InputError({path, 0, 0}, "cannot create the file: " + error.message());
  }
}

void WriteFilesInto(const std::string& out_dir, const std::map<std::string, std::string>& files) {
  CreateOutputFolder(out_dir);
  for (const auto& [name, text] : files) {
    WriteFileAtomically((std::filesystem::path(out_dir) / name).string(), text);
  }
}

void WriteReportFiles(const std::string& out_dir, const std::map<std::string, std::string>& files, bool json,
                      int exit_code) {
  WriteFilesInto(out_dir, files);
  if (!json) {
    std::cout << "wrote " << files.size() << " files to " << out_dir << "\n";
    return;
  }
  nlohmann::json names = nlohmann::json::array();
  for (const auto& entry : files) names.push_back(entry.first);
  nlohmann::json doc = {{"out_dir", out_dir}, {"files", names}, {"exit_code", exit_code}};
  if (const auto it = files.find("summary.json"); it != files.end()) doc["summary"] = nlohmann::json::parse(it->second);
  PrintJson(doc);
}

void CreateOutputFolder(const std::string& path) {
  std::error_code error;
  std::filesystem::create_directories(path, error);
  if (error || !std::filesystem::is_directory(path)) {
    throw InputError({path, 0, 0}, "cannot create the output folder: " +
                                       (error ? error.message() : std::string("a file is in the way")));
  }
}

void PrintJson(const nlohmann::json& document) { std::cout << document.dump(2) << "\n"; }

pipeline::Progress TerminalProgress() {
  if (!isatty(STDERR_FILENO)) return {};
  auto bar_open = std::make_shared<bool>(false);  // a bar is drawn and its line not yet ended
  return [bar_open](const std::string& label, int done, int total) {
    if (total <= 0) {  // a stage begins
      std::fprintf(stderr, "%s%s ...\n", *bar_open ? "\n" : "", label.c_str());
      *bar_open = false;
      return;
    }
    done = std::clamp(done, 0, total);
    const int width = 30, filled = done * width / total;
    std::fprintf(stderr, "\r%-28s [%s%s] %d/%d", label.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), done, total);
    *bar_open = done != total;
    if (done == total) std::fprintf(stderr, "\n");
  };
}

}  // namespace stabilis::cli
