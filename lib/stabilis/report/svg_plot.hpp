// Line plots as SVG text, drawn by gnuplot's svg terminal (Debian gnuplot-nox): the report's
// trajectories (Rubio 2018 Figs. 4–7) and the ε(ψ) curve. Data go to gnuplot inline, the SVG
// comes back on its stdout; nothing is written to disk here.
#pragma once

#include <string>
#include <vector>

namespace stabilis::report {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  bool dashed = false;
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  bool log_y = false;
  int width = 720, height = 360;
};

// @throws std::runtime_error when gnuplot is missing or fails (with its message).
std::string RenderSvg(const PlotSpec& plot);

}  // namespace stabilis::report
