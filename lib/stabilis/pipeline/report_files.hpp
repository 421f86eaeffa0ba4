// A rendered report: file name → contents, everything in memory until the caller writes it.
#pragma once

#include <map>
#include <string>

namespace stabilis::pipeline {

using ReportFiles = std::map<std::string, std::string>;

}  // namespace stabilis::pipeline
