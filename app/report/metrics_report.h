#pragma once
// The training-run report: one self-contained HTML file (inline CSS and SVG, no scripts, no
// external resources) with summary tables per instrument, hand and step, coloured against
// reference bands when given, the speed (idle and unseen time shaded), cumulative path and
// trajectory plots, and what was done to the input. Does NOT compute metrics or write PNGs.

#include <string>
#include <vector>

#include "lesson/player/reference_bands.h"
#include "tracking/motion/motion_analyzer.h"

namespace lapar {

std::string metricsReportHtml(const RunMetrics& run, const std::string& source,
                              const ReferenceBands* bands,
                              const std::vector<std::string>& png_files);

}  // namespace lapar
