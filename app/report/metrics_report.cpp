#include "app/report/metrics_report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "app/report/metrics_plot.h"

namespace lapar {
namespace {


std::string number(double v) {
  char buffer[64];
  const double a = std::abs(v);
  const int decimals = a >= 100 ? 0 : a >= 10 ? 1 : a >= 1 ? 2 : 3;
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, v);
  return buffer;
}

std::string rangeText(const Range& r) {
  if (r.low && r.high) return number(*r.low) + "&ndash;" + number(*r.high);
  if (r.low) return "&ge; " + number(*r.low);
  if (r.high) return "&le; " + number(*r.high);
  return "any";
}

std::string bandText(const Band* band) {
  if (!band) return "";
  std::string s = rangeText(band->good);
  if (band->acceptable) s += " <span class=\"dim\">(ok " + rangeText(*band->acceptable) + ")</span>";
  return s;
}

std::string cell(const std::optional<double>& v, const Band* band, const std::string& why,
                 bool integer = false) {
  if (!v) return "<td class=\"na\" title=\"" + escapeXml(why.empty() ? "not available" : why) +
                 "\">n/a</td>";
  const BandStatus status = classify(band, v);
  const std::string text = integer ? std::to_string(std::llround(*v)) : number(*v);
  return "<td class=\"" + toString(status) + "\">" + text + "</td>";
}

std::string unitText(const std::string& unit) {
  std::string u = unit;
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"^2.5", "<sup>2.5</sup>"},
                                 {"^2", "<sup>2</sup>"}, {"^3", "<sup>3</sup>"}}) {
    const size_t at = u.find(from);
    if (at != std::string::npos) u.replace(at, from.size(), to);
  }
  return u;
}

std::string whyMissing(const ToolMetrics& m, Metric metric, const RunMetrics& run) {
  if ((metric == Metric::kDepth || metric == Metric::kEconomyOfVolume) && !run.has_depth)
    return "needs depth (3D tracks)";
  return m.note;
}

void scopeTable(std::ostringstream& h, const ScopeMetrics& scope, const RunMetrics& run,
                const ReferenceBands* bands, const std::string& step) {
  std::vector<std::pair<std::string, const ToolMetrics*>> columns;
  for (const auto& [id, m] : scope.tools) columns.emplace_back(escapeXml(id), &m);
  if (scope.dominant) {
    columns.emplace_back("Dominant<br><span class=\"dim\">" + escapeXml(run.hands.dominant()) +
                             "</span>",
                         &*scope.dominant);
    columns.emplace_back("Non-dominant<br><span class=\"dim\">" +
                             escapeXml(run.hands.nonDominant()) + "</span>",
                         &*scope.non_dominant);
    columns.emplace_back("Average", &*scope.average);
  }
  h << "<table class=\"metrics\"><thead><tr><th>Metric</th><th>Unit</th>";
  for (const auto& c : columns) h << "<th>" << c.first << "</th>";
  if (bands) h << "<th>Reference</th>";
  h << "</tr></thead><tbody>\n";
  for (const Metric metric : allMetrics()) {
    const Band* band = bands ? bands->find(step, metricKey(metric)) : nullptr;
    h << "<tr><th>" << metricLabel(metric) << "</th><td class=\"unit\">"
      << unitText(metricUnit(metric, run.unit, run.has_depth)) << "</td>";
    // Movements are counts, except the hands' average.
    const bool count = metric == Metric::kNumberOfMovements;
    for (const auto& c : columns)
      h << cell((*c.second)[metric], band, whyMissing(*c.second, metric, run),
                count && !(scope.average && c.second == &*scope.average));
    if (bands) h << "<td class=\"ref\">" << bandText(band) << "</td>";
    h << "</tr>\n";
  }
  const Band* band = bands ? bands->find(step, "bimanual_dexterity") : nullptr;
  h << "<tr class=\"bimanual\"><th>Bimanual dexterity</th><td class=\"unit\">&minus;1&hellip;1</td>"
    << cell(scope.bimanual_dexterity, band, scope.bimanual_note) << "<td colspan=\""
    << columns.size() - 1 << "\" class=\"dim\">speed correlation of the two hands over "
    << scope.bimanual_pairs << " common timestamps</td>";
  if (bands) h << "<td class=\"ref\">" << bandText(band) << "</td>";
  h << "</tr>\n</tbody></table>\n";
}

const char* const kStyle = R"(
body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;color:#222;margin:24px auto;max-width:980px;padding:0 16px;line-height:1.4}
h1{font-size:26px;margin:0 0 4px} h2{font-size:19px;margin:28px 0 8px;border-bottom:2px solid #ddd;padding-bottom:4px}
h3{font-size:15px;margin:18px 0 6px}
.meta{color:#555;font-size:14px;margin:0 0 4px}
table{border-collapse:collapse;font-size:13px;margin:6px 0}
th,td{padding:3px 9px;border-bottom:1px solid #e4e4e4;text-align:right;white-space:nowrap}
thead th{background:#f2f4f7;text-align:center;vertical-align:bottom}
tbody th{text-align:left;font-weight:normal}
td.unit{color:#666;text-align:left}
td.good{background:#d9f2dd;color:#145a22;font-weight:bold}
td.acceptable{background:#fdf0cc;color:#7a5300;font-weight:bold}
td.outside{background:#f9d7d4;color:#8c1c13;font-weight:bold}
td.na{color:#999}
td.ref{color:#444;text-align:left}
.dim{color:#777;font-weight:normal;font-size:12px}
tr.bimanual th,tr.bimanual td{border-top:2px solid #ccc}
.legend span{display:inline-block;padding:1px 8px;margin-right:6px;border-radius:3px;font-size:12px}
svg.plot{display:block;margin:6px 0 14px;max-width:100%;height:auto;background:#fff}
.note{background:#fff6e0;border-left:4px solid #e0a800;padding:6px 10px;font-size:13px}
footer{margin-top:30px;font-size:12px;color:#666}
)";

}  // namespace

std::string metricsReportHtml(const RunMetrics& run, const std::string& source,
                              const ReferenceBands* bands,
                              const std::vector<std::string>& png_files) {
  std::ostringstream h;
  const double duration = run.task.t_end_s - run.task.t_start_s;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
    << "<title>lapar training-run report</title><style>" << kStyle << "</style></head><body>\n";
  h << "<h1>Training-run report</h1>\n<p class=\"meta\">" << escapeXml(source) << " &middot; "
    << number(duration) << " s &middot; " << run.series.size() << " instrument(s) &middot; "
    << "dominant hand: <b>" << escapeXml(run.hands.dominant()) << "</b></p>\n<p class=\"meta\">"
    << (run.unit == LengthUnit::kMillimetre
            ? "Lengths in <b>millimetres</b> (calibrated" +
                  std::string(run.has_depth ? ", 3D)." : ", 2D: depth metrics not available).")
            : std::string("Lengths in <b>pixels</b> (uncalibrated 2D: depth and volume metrics "
                          "are not available)."))
    << "</p>\n";
  if (bands) {
    h << "<p class=\"meta legend\">Compared with <b>" << escapeXml(bands->label.empty() ? bands->source : bands->label)
      << "</b>: <span class=\"good\" style=\"background:#d9f2dd\">within</span>"
      << "<span style=\"background:#fdf0cc\">acceptable</span>"
      << "<span style=\"background:#f9d7d4\">outside</span></p>\n";
  }
  for (const std::string& note : run.notes) h << "<p class=\"note\">" << escapeXml(note) << "</p>\n";
  for (const auto& [id, m] : run.task.tools)
    if (!m.note.empty()) h << "<p class=\"note\"><b>" << escapeXml(id) << "</b>: " << escapeXml(m.note) << "</p>\n";

  h << "<h2 id=\"summary\">Whole task</h2>\n";
  scopeTable(h, run.task, run, bands, "");
  if (!run.steps.empty()) {
    h << "<h2 id=\"steps\">Steps</h2>\n";
    for (const ScopeMetrics& step : run.steps) {
      h << "<h3 class=\"step\">" << escapeXml(step.id) << " <span class=\"dim\">"
        << number(step.t_start_s) << "&ndash;" << number(step.t_end_s) << " s</span></h3>\n";
      scopeTable(h, step, run, bands, step.id);
    }
  }
  h << "<h2 id=\"plots\">Speed over time</h2>\n";
  for (const PlotFigure& f : speedFigures(run)) h << toSvg(f) << "\n";
  h << "<h2>Cumulative path length</h2>\n" << toSvg(pathFigure(run)) << "\n";
  h << "<h2>Trajectories</h2>\n<p class=\"meta\">"
    << (run.has_depth ? "Three projections of the 3D tip paths, equal scales."
                      : "The tip paths in the image plane (y down, as in the video).")
    << "</p>\n" << toSvg(trajectoryFigure(run)) << "\n";

  h << "<h2 id=\"quality\">Input</h2>\n<table><thead><tr><th>Tool</th><th>Rows</th>"
    << "<th>Visible</th><th>Median interval</th><th>Irregular</th><th>Duplicates merged</th>"
    << "<th>Out of order</th><th>Gaps</th><th>Longest gap</th><th>Segments</th></tr></thead><tbody>\n";
  for (const ToolQuality& q : run.quality)
    h << "<tr><th>" << escapeXml(q.tool) << "</th><td>" << q.rows << "</td><td>" << q.visible_samples
      << "</td><td>" << number(q.median_interval_s * 1000) << " ms</td><td>" << q.irregular_intervals
      << "</td><td>" << q.duplicates_merged << "</td><td>" << q.out_of_order << "</td><td>" << q.gaps
      << "</td><td>" << number(q.longest_gap_s) << " s</td><td>" << q.segments << "</td></tr>\n";
  h << "</tbody></table>\n";
  const MotionSettings& s = run.settings;
  h << "<footer><p>Smoothing: constant-velocity Kalman filter (Q = " << s.process_noise_q
    << " per 40 ms, R = " << s.measurement_noise_r << " " << toString(run.unit)
    << "<sup>2</sup>), forward and Rauch&ndash;Tung&ndash;Striebel backward. Derivatives: local "
    << "cubic least squares over " << s.derivative_window_s << " s (Savitzky&ndash;Golay on the "
    << "samples' own timestamps). Idle below " << number(run.idle_speed) << " " << toString(run.unit)
    << "/s. Gaps longer than " << s.gap_s << " s count as not seen. Definitions: docs/METRICS.md.</p>";
  if (!png_files.empty()) {
    h << "<p>PNG versions of the plots:";
    for (const std::string& f : png_files) h << " " << escapeXml(f);
    h << "</p>";
  }
  h << "<p>Made by lapar metrics.</p></footer>\n</body></html>\n";
  return h.str();
}

}  // namespace lapar
