// Line plots as SVG text, drawn by gnuplot's svg terminal (Debian gnuplot-nox): the report's
// trajectories (Rubio 2018 Figs. 4–7) and the ε(ψ) curve. Data go to gnuplot inline, the SVG
// comes back on its stdout; nothing is written to disk here.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace stabilis::report {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  bool dashed = false;
  std::string color{};      // "#rrggbb"; empty: gnuplot's next colour
  double line_width = 1.5;  // gnuplot lw
};

// A horizontal reference line y = value across the panel (e.g. the operating point x*_i).
struct PlotReference {
  std::string title;
  double value = 0;
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  std::optional<PlotReference> reference;  // drawn first (under the series), thin and grey
  bool log_y = false;
  int width = 720, height = 360;
};

// Panels stacked vertically in one SVG over a shared x axis (aligned plot areas): one quantity
// a panel, so that quantities of different units and scales each get their own y axis. Each
// panel's own `title`, `ylabel` and series are drawn; their width and height are not used.
struct PanelFigure {
  std::string title;   // above the top panel
  std::string xlabel;  // under the bottom panel only
  std::vector<PlotSpec> panels;
  int width = 720;
  int panel_height = 170;  // per panel, in px
};

// @throws std::runtime_error when gnuplot is missing or fails (with its message).
std::string RenderSvg(const PlotSpec& plot);
// @throws std::runtime_error when gnuplot is missing or fails, or when there is no panel.
std::string RenderPanelsSvg(const PanelFigure& figure);

// The colour of the k-th quantity in panel figures (a fixed, colour-blind-safe cycle), so the
// proposed controller and the baseline of one quantity share it.
std::string PanelColor(std::size_t k);

}  // namespace stabilis::report
