#pragma once
// `lapar metrics` outputs other than the report: the JSON document (the metrics, with
// hands, units per metric, settings and input quality) and the CSV table. Formats are described
// in docs/METRICS.md. Does NOT compute metrics.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "lesson/player/reference_bands.h"
#include "tracking/motion/motion_analyzer.h"

namespace lapar {

nlohmann::ordered_json metricsJson(const RunMetrics& run, const std::string& source);
// One row per (scope, tool or hand): scope,step,tool,<metric (unit)>...,bimanual_dexterity,note
std::string metricsCsv(const RunMetrics& run);

void writeTextFile(const std::filesystem::path& path, const std::string& text);

}  // namespace lapar
