#include "stabilis/report/svg_plot.hpp"

#include <fmt/core.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace stabilis::report {
namespace {

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string RenderSvg(const PlotSpec& plot) {
  std::string script = fmt::format("set terminal svg size {},{} dynamic font 'Helvetica,11' background '#ffffff'\n",
                                   plot.width, plot.height);
  script += "set output\nset grid\nset key outside right\n";
  script += "set title " + Quote(plot.title) + "\nset xlabel " + Quote(plot.xlabel) + "\nset ylabel " +
            Quote(plot.ylabel) + "\n";
  if (plot.log_y) script += "set logscale y\n";
  script += "plot ";
  for (size_t i = 0; i < plot.series.size(); ++i) {
    script += (i ? ", " : "") + std::string("'-' using 1:2 with lines lw 1.5 ") +
              (plot.series[i].dashed ? "dt 2 " : "") + "title " + Quote(plot.series[i].title);
  }
  script += "\n";
  for (const auto& s : plot.series) {
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (std::isfinite(s.x[k]) && std::isfinite(s.y[k]) && (!plot.log_y || s.y[k] > 0)) {
        script += fmt::format("{:.10g} {:.10g}\n", s.x[k], s.y[k]);
      }
    }
    script += "e\n";
  }
  // gnuplot reads the script from a temporary file and writes the SVG to stdout.
  char path[] = "/tmp/stabilis-plot-XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) throw std::runtime_error("RenderSvg: cannot create a temporary file");
  {
    std::ofstream out(path);
    out << script;
  }
  close(fd);
  const std::string command = std::string("gnuplot ") + path + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    unlink(path);
    throw std::runtime_error("RenderSvg: cannot run gnuplot");
  }
  std::string svg;
  char buffer[65536];
  size_t got;
  while ((got = fread(buffer, 1, sizeof buffer, pipe)) > 0) svg.append(buffer, got);
  const int status = pclose(pipe);
  unlink(path);
  if (status != 0 || svg.find("<svg") == std::string::npos) {
    throw std::runtime_error("RenderSvg: gnuplot failed (is gnuplot-nox installed?): " + svg.substr(0, 300));
  }
  return svg.substr(svg.find("<?xml") != std::string::npos ? svg.find("<?xml") : svg.find("<svg"));
}

}  // namespace stabilis::report
