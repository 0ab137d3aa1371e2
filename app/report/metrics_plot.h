#pragma once
// The report's plots as plain figures (lines, rectangles, text in figure pixels) with two
// back ends: inline SVG for the HTML report and a PNG picture drawn with OpenCV. Builders turn
// a run's metrics into the speed, cumulative-path and trajectory figures.
// Does NOT write files or know HTML beyond the <svg> element.

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "lesson/draw/draw_list.h"
#include "tracking/motion/motion_analyzer.h"

namespace lapar {

struct PlotFigure {
  struct Line {
    std::vector<cv::Point2d> points;
    Color color;
    double width = 1.5;
    bool dashed = false;
  };
  struct Box {
    cv::Rect2d rect;
    Color fill;
  };
  enum class Anchor { kStart, kMiddle, kEnd };
  struct Label {
    std::string text;
    cv::Point2d at;  // baseline point
    double size = 12;
    Color color{0.2f, 0.2f, 0.2f, 1};
    Anchor anchor = Anchor::kStart;
    bool bold = false;
    bool vertical = false;
  };
  int width = 640, height = 300;
  std::string title;  // for the SVG's <title> and the PNG's file name
  std::vector<Box> boxes;
  std::vector<Line> lines;
  std::vector<Label> labels;
};

std::string toSvg(const PlotFigure& figure);

// Text for XML/HTML content and attribute values (<, >, &, ").
std::string escapeXml(const std::string& s);
cv::Mat toImage(const PlotFigure& figure, double scale = 2.0);  // BGR

// The colour of the i-th tool in every plot and table.
Color toolColor(size_t index);

std::vector<PlotFigure> speedFigures(const RunMetrics& run);  // one per tool
PlotFigure pathFigure(const RunMetrics& run);
PlotFigure trajectoryFigure(const RunMetrics& run);  // x-y (and x-z, y-z with depth)

}  // namespace lapar
