#pragma once
// A small SVG line-plot writer for the figures of the run folders (CoM error and ZMP error
// against time, V/W/R of a verification, ILC iterations). Stacked panels share the x axis.
#include <string>
#include <vector>

namespace bruce::app {

struct Series {
  std::string label;
  std::vector<double> x, y;
};

struct Panel {
  std::string title;
  std::string y_label;
  std::vector<Series> series;
};

struct Figure {
  std::string title;
  std::string x_label;
  std::vector<Panel> panels;
  int width = 900;
  int panel_height = 260;
};

/// SVG text of the figure (finite points only; NaN breaks a line).
std::string renderSvg(const Figure& fig);

}  // namespace bruce::app
