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

// The `plot` command of one panel and its inline data (gnuplot's '-' blocks, in order).
std::string GnuplotPlotCommand(const PlotSpec& plot) {
  std::string script = "plot ";
  bool first = true;
  if (plot.reference) {
    // Under the curves: thin, grey and dotted, whatever the panel's colours.
    script += fmt::format("{:.10g} with lines lw 0.8 dt 3 lc rgb '#7f7f7f' title {}", plot.reference->value,
                          Quote(plot.reference->title));
    first = false;
  }
  for (const auto& s : plot.series) {
    script += (first ? "" : ", ") + fmt::format("'-' using 1:2 with lines lw {:g} ", s.line_width) +
              (s.dashed ? "dt 2 " : "") + (s.color.empty() ? "" : "lc rgb '" + s.color + "' ") + "title " +
              Quote(s.title);
    first = false;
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
  return script;
}

std::string GnuplotTerminal(int width, int height) {
  return fmt::format("set terminal svg size {},{} dynamic font 'Helvetica,11' background '#ffffff'\n", width,
                     height);
}

// Runs gnuplot on `script` and returns the SVG it wrote to stdout.
std::string RunGnuplot(const std::string& script) {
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

}  // namespace

std::string RenderSvg(const PlotSpec& plot) {
  std::string script = GnuplotTerminal(plot.width, plot.height);
  script += "set output\nset grid\nset key outside right\n";
  script += "set title " + Quote(plot.title) + "\nset xlabel " + Quote(plot.xlabel) + "\nset ylabel " +
            Quote(plot.ylabel) + "\n";
  if (plot.log_y) script += "set logscale y\n";
  return RunGnuplot(script + GnuplotPlotCommand(plot));
}

std::string RenderPanelsSvg(const PanelFigure& figure) {
  if (figure.panels.empty()) throw std::runtime_error("RenderPanelsSvg: a figure needs at least one panel");
  const int n = static_cast<int>(figure.panels.size());
  // Fixed pixel margins, as fractions of the figure: the title on top, the shared x axis's tick
  // labels and label at the bottom, the y labels on the left, the keys on the right. The plot
  // areas then line up, and the panels share one time axis.
  const int top = figure.title.empty() ? 12 : 36, bottom = 48, gap = 14;
  const int height = top + bottom + n * figure.panel_height;
  const auto frac = [&](int px) { return static_cast<double>(px) / height; };
  std::string script = GnuplotTerminal(figure.width, height);
  // The time axis exactly the runs' span; 5 % room above and below the data, so that a reference
  // line at the data's edge (a run that starts at x*) is not hidden by the frame.
  script += "set output\nset grid\nset key outside right top\nset autoscale xfix\n"
            "set offsets 0, 0, graph 0.05, graph 0.05\n";
  script += fmt::format("set multiplot layout {},1 {}margins 0.11,0.82,{:.6f},{:.6f} spacing 0,{:.6f}\n", n,
                        figure.title.empty() ? "" : "title " + Quote(figure.title) + " ", frac(bottom),
                        1 - frac(top), frac(gap));
  for (int i = 0; i < n; ++i) {
    const PlotSpec& panel = figure.panels[static_cast<std::size_t>(i)];
    const bool last = i + 1 == n;
    script += "set title " + Quote(panel.title) + "\nset ylabel " + Quote(panel.ylabel) + "\n";
    script += last ? "set format x\nset xlabel " + Quote(figure.xlabel) + "\n" : "set format x ''\nunset xlabel\n";
    script += panel.log_y ? "set logscale y\n" : "unset logscale y\n";
    script += GnuplotPlotCommand(panel);
  }
  script += "unset multiplot\n";
  return RunGnuplot(script);
}

std::string PanelColor(std::size_t k) {
  // Okabe & Ito (2008), without the yellow that vanishes on white.
  static const char* const kColors[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#000000"};
  return kColors[k % (sizeof kColors / sizeof kColors[0])];
}

}  // namespace stabilis::report
