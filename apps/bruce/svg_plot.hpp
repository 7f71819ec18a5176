#pragma once
// A small SVG line-plot writer for the figures of the run folders (CoM error and ZMP error
// against time, V/W/R of a verification, ILC iterations). Stacked panels share the x axis unless
// a panel has its own (Panel::x_label). A long series is decimated to min and max per pixel
// bucket, so a one-sample spike (the ZMP at a push) is always drawn.
#include <string>
#include <vector>

namespace bruce::app {

struct Series {
  std::string label;
  std::vector<double> x, y;
  bool dashed = false;  ///< drawn dashed (a line that may lie on top of another stays see-through)
};

struct Panel {
  std::string title;
  std::string y_label;
  std::vector<Series> series;
  /// Non-empty: this panel has its own x range and this x label under it (not the figure's).
  std::string x_label{};
};

/// A vertical line across every panel sharing the figure's x axis, labelled at its top.
struct Marker {
  double x = 0;
  std::string label;
};

struct Figure {
  std::string title;
  std::string x_label{};
  std::vector<Panel> panels;
  std::vector<Marker> markers;
  int width = 900;
  int panel_height = 260;
};

/// SVG text of the figure (finite points only; NaN breaks a line).
std::string renderSvg(const Figure& fig);

/// Text for XML / HTML content and attributes: <, >, & and " escaped.
std::string xmlEscape(const std::string& s);

}  // namespace bruce::app
