#include "app/report/metrics_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace lapar {
namespace {

const Color kGrid{0.88f, 0.88f, 0.88f, 1}, kAxis{0.35f, 0.35f, 0.35f, 1};
const Color kIdleFill{1.0f, 0.78f, 0.25f, 0.35f}, kUnseenFill{0.55f, 0.55f, 0.6f, 0.3f};
const Color kText{0.2f, 0.2f, 0.2f, 1};

std::string format(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, v + 0.0);
  std::string out = buffer;
  if (out.find_first_not_of("-0.") == std::string::npos) out = "0";  // no "-0"
  return out;
}

struct Axes {
  cv::Rect2d area;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  bool y_down = false;  // image-style: y grows downwards
  cv::Point2d map(double x, double y) const {
    const double u = (x - x0) / (x1 - x0), v = (y - y0) / (y1 - y0);
    return {area.x + u * area.width, y_down ? area.y + v * area.height : area.br().y - v * area.height};
  }
};

std::vector<double> niceTicks(double lo, double hi, int count, int& decimals) {
  const double raw = (hi - lo) / std::max(count, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step))));
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) ticks.push_back(t);
  return ticks;
}

void drawAxes(PlotFigure& f, const Axes& a, const std::string& x_label, const std::string& y_label) {
  int dx = 0, dy = 0;
  for (const double t : niceTicks(a.x0, a.x1, 8, dx)) {
    const double x = a.map(t, a.y0).x;
    f.lines.push_back({{{x, a.area.y}, {x, a.area.br().y}}, kGrid, 1});
    f.labels.push_back({format(t, dx), {x, a.area.br().y + 14}, 10, kText, PlotFigure::Anchor::kMiddle});
  }
  for (const double t : niceTicks(a.y0, a.y1, a.y_down ? 6 : 4, dy)) {
    const double y = a.map(a.x0, t).y;
    f.lines.push_back({{{a.area.x, y}, {a.area.br().x, y}}, kGrid, 1});
    f.labels.push_back({format(t, dy), {a.area.x - 5, y + 4}, 10, kText, PlotFigure::Anchor::kEnd});
  }
  const cv::Rect2d r = a.area;
  f.lines.push_back({{r.tl(), {r.br().x, r.y}, r.br(), {r.x, r.br().y}, r.tl()}, kAxis, 1});
  f.labels.push_back({x_label, {r.x + r.width / 2, r.br().y + 30}, 11, kText, PlotFigure::Anchor::kMiddle});
  f.labels.push_back({y_label, {r.x - 42, r.y + r.height / 2}, 11, kText, PlotFigure::Anchor::kMiddle,
                      false, true});
}

// Keeps a polyline's shape at plot resolution: per pixel column, the first, min, max and last.
std::vector<cv::Point2d> decimate(const std::vector<cv::Point2d>& pts) {
  if (pts.size() < 2000) return pts;
  std::vector<cv::Point2d> out;
  size_t i = 0;
  while (i < pts.size()) {
    const double column = std::floor(pts[i].x);
    size_t lo = i, hi = i, j = i;
    while (j < pts.size() && std::floor(pts[j].x) == column) {
      if (pts[j].y < pts[lo].y) lo = j;
      if (pts[j].y > pts[hi].y) hi = j;
      ++j;
    }
    out.push_back(pts[i]);
    out.push_back(pts[std::min(lo, hi)]);
    out.push_back(pts[std::max(lo, hi)]);
    out.push_back(pts[j - 1]);
    i = j;
  }
  return out;
}

std::string unitOf(const RunMetrics& run) { return toString(run.unit); }

void stepMarkers(PlotFigure& f, const Axes& a, const RunMetrics& run) {
  for (const ScopeMetrics& step : run.steps) {
    for (const double t : {step.t_start_s, step.t_end_s}) {
      if (t < a.x0 || t > a.x1) continue;
      const double x = a.map(t, 0).x;
      f.lines.push_back({{{x, a.area.y}, {x, a.area.br().y}}, {0.3f, 0.3f, 0.3f, 1}, 1, true});
    }
    const double mid = a.map(std::clamp(0.5 * (step.t_start_s + step.t_end_s), a.x0, a.x1), 0).x;
    f.labels.push_back({step.id, {mid, a.area.y - 4}, 10, kText, PlotFigure::Anchor::kMiddle, true});
  }
}

std::string css(const Color& c) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "rgb(%d,%d,%d)", static_cast<int>(c.r * 255 + 0.5),
                static_cast<int>(c.g * 255 + 0.5), static_cast<int>(c.b * 255 + 0.5));
  return buffer;
}


cv::Scalar bgr(const Color& c) { return cv::Scalar(c.b * 255, c.g * 255, c.r * 255); }

}  // namespace

std::string escapeXml(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

Color toolColor(size_t index) {
  static const Color kColors[] = {{0.12f, 0.47f, 0.71f, 1}, {0.84f, 0.37f, 0.0f, 1},
                                  {0.17f, 0.63f, 0.17f, 1}, {0.58f, 0.4f, 0.74f, 1}};
  return kColors[index % 4];
}

std::string toSvg(const PlotFigure& f) {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" viewBox=\"0 0 " << f.width << ' '
    << f.height << "\" width=\"" << f.width << "\" height=\"" << f.height
    << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\"><title>" << escapeXml(f.title)
    << "</title>\n";
  for (const auto& b : f.boxes)
    s << "<rect x=\"" << format(b.rect.x, 1) << "\" y=\"" << format(b.rect.y, 1) << "\" width=\""
      << format(b.rect.width, 1) << "\" height=\"" << format(b.rect.height, 1) << "\" fill=\""
      << css(b.fill) << "\" fill-opacity=\"" << format(b.fill.a, 2) << "\"/>\n";
  for (const auto& l : f.lines) {
    s << "<polyline fill=\"none\" stroke=\"" << css(l.color) << "\" stroke-width=\""
      << format(l.width, 1) << "\"" << (l.dashed ? " stroke-dasharray=\"4 3\"" : "")
      << " stroke-linejoin=\"round\" points=\"";
    for (const auto& p : l.points) s << format(p.x, 1) << ',' << format(p.y, 1) << ' ';
    s << "\"/>\n";
  }
  for (const auto& t : f.labels) {
    const char* anchor = t.anchor == PlotFigure::Anchor::kStart    ? "start"
                         : t.anchor == PlotFigure::Anchor::kMiddle ? "middle"
                                                                   : "end";
    s << "<text x=\"" << format(t.at.x, 1) << "\" y=\"" << format(t.at.y, 1) << "\" font-size=\""
      << format(t.size, 0) << "\" fill=\"" << css(t.color) << "\" text-anchor=\"" << anchor << "\""
      << (t.bold ? " font-weight=\"bold\"" : "");
    if (t.vertical)
      s << " transform=\"rotate(-90 " << format(t.at.x, 1) << ' ' << format(t.at.y, 1) << ")\"";
    s << '>' << escapeXml(t.text) << "</text>\n";
  }
  s << "</svg>";
  return s.str();
}

cv::Mat toImage(const PlotFigure& f, double scale) {
  cv::Mat image(static_cast<int>(f.height * scale), static_cast<int>(f.width * scale), CV_8UC3,
                cv::Scalar::all(255));
  const auto px = [scale](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x * scale * 16)),
                     static_cast<int>(std::lround(p.y * scale * 16)));
  };
  for (const auto& b : f.boxes) {
    const cv::Rect r = cv::Rect(cv::Point(static_cast<int>(b.rect.x * scale), static_cast<int>(b.rect.y * scale)),
                                cv::Point(static_cast<int>(b.rect.br().x * scale),
                                          static_cast<int>(b.rect.br().y * scale))) &
                       cv::Rect(0, 0, image.cols, image.rows);
    if (r.area() <= 0) continue;
    cv::Mat roi = image(r);
    cv::Mat fill(roi.size(), roi.type(), bgr(b.fill));
    cv::addWeighted(fill, b.fill.a, roi, 1 - b.fill.a, 0, roi);
  }
  for (const auto& l : f.lines) {
    const int thickness = std::max(1, static_cast<int>(std::lround(l.width * scale)));
    for (size_t i = 1; i < l.points.size(); ++i) {
      if (!l.dashed) {
        cv::line(image, px(l.points[i - 1]), px(l.points[i]), bgr(l.color), thickness, cv::LINE_AA, 4);
        continue;
      }
      const cv::Point2d d = l.points[i] - l.points[i - 1];
      const double length = std::hypot(d.x, d.y);
      for (double s = 0; s < length; s += 7)
        cv::line(image, px(l.points[i - 1] + d * (s / length)),
                 px(l.points[i - 1] + d * (std::min(s + 4, length) / length)), bgr(l.color),
                 thickness, cv::LINE_AA, 4);
    }
  }
  for (const auto& t : f.labels) {
    const double font_scale = t.size * scale / 30.0;
    const int thickness = t.bold ? 2 : 1;
    int baseline = 0;
    const cv::Size size = cv::getTextSize(t.text, cv::FONT_HERSHEY_SIMPLEX, font_scale, thickness, &baseline);
    const double shift = t.anchor == PlotFigure::Anchor::kStart ? 0
                         : t.anchor == PlotFigure::Anchor::kMiddle ? size.width / 2.0
                                                                   : size.width;
    if (!t.vertical) {
      cv::putText(image, t.text, cv::Point(static_cast<int>(t.at.x * scale - shift), static_cast<int>(t.at.y * scale)),
                  cv::FONT_HERSHEY_SIMPLEX, font_scale, bgr(t.color), thickness, cv::LINE_AA);
      continue;
    }
    cv::Mat strip(size.height + baseline + 2, size.width + 2, CV_8UC3, cv::Scalar::all(255));
    cv::putText(strip, t.text, cv::Point(1, size.height), cv::FONT_HERSHEY_SIMPLEX, font_scale,
                bgr(t.color), thickness, cv::LINE_AA);
    cv::rotate(strip, strip, cv::ROTATE_90_COUNTERCLOCKWISE);
    const cv::Rect r(static_cast<int>(t.at.x * scale - strip.cols / 2.0),
                     static_cast<int>(t.at.y * scale - strip.rows / 2.0), strip.cols, strip.rows);
    if ((r & cv::Rect(0, 0, image.cols, image.rows)) == r) {
      cv::Mat target = image(r);
      cv::min(target, strip, target);  // dark text over the white plot
    }
  }
  return image;
}

std::vector<PlotFigure> speedFigures(const RunMetrics& run) {
  std::vector<PlotFigure> figures;
  const double t0 = run.task.t_start_s, t1 = std::max(run.task.t_end_s, t0 + 1e-3);
  for (size_t k = 0; k < run.series.size(); ++k) {
    const ToolSeries& series = run.series[k];
    PlotFigure f;
    f.width = 900;
    f.height = 240;
    f.title = "speed_" + series.tool;
    Axes a;
    a.area = {64, 26, f.width - 80.0, f.height - 70.0};
    a.x0 = t0;
    a.x1 = t1;
    double peak = 4 * run.idle_speed;
    for (const MotionSample& m : series.samples) peak = std::max(peak, m.speed);
    a.y1 = peak * 1.05;
    // Not seen: before the first sample, after the last, and between segments.
    const auto unseen = [&](double from, double to) {
      if (to <= from) return;
      const cv::Point2d p = a.map(from, a.y1), q = a.map(to, a.y0);
      f.boxes.push_back({cv::Rect2d(p, q), kUnseenFill});
    };
    const auto& s = series.samples;
    unseen(t0, s.empty() ? t1 : s.front().t_s);
    for (size_t i = 1; i < s.size(); ++i)
      if (s[i].segment != s[i - 1].segment) unseen(s[i - 1].t_s, s[i].t_s);
    if (!s.empty()) unseen(s.back().t_s, t1);
    // Idle: runs of samples below the idle speed.
    for (size_t i = 0; i < s.size();) {
      if (!s[i].has_derivatives || s[i].speed >= run.idle_speed) {
        ++i;
        continue;
      }
      size_t j = i;
      while (j + 1 < s.size() && s[j + 1].has_derivatives && s[j + 1].speed < run.idle_speed &&
             s[j + 1].segment == s[i].segment)
        ++j;
      const cv::Point2d p = a.map(s[i].t_s, a.y1), q = a.map(std::max(s[j].t_s, s[i].t_s + 1e-3), a.y0);
      f.boxes.push_back({cv::Rect2d(p, q), kIdleFill});
      i = j + 1;
    }
    drawAxes(f, a, "time (s)", "speed (" + unitOf(run) + "/s)");
    std::vector<cv::Point2d> line;
    const auto flush = [&] {
      if (line.size() > 1) f.lines.push_back({decimate(line), toolColor(k), 1.4});
      line.clear();
    };
    for (size_t i = 0; i < s.size(); ++i) {
      if (i > 0 && s[i].segment != s[i - 1].segment) flush();
      if (s[i].has_derivatives) line.push_back(a.map(s[i].t_s, s[i].speed));
    }
    flush();
    const double y_idle = a.map(t0, run.idle_speed).y;
    f.lines.push_back({{{a.area.x, y_idle}, {a.area.br().x, y_idle}}, {0.75f, 0.45f, 0.0f, 1}, 1, true});
    stepMarkers(f, a, run);
    f.labels.push_back({series.tool, {a.area.x + 6, a.area.y + 14}, 12, toolColor(k),
                        PlotFigure::Anchor::kStart, true});
    f.labels.push_back({"shaded: idle (< " + format(run.idle_speed, 1) + " " + unitOf(run) +
                            "/s, amber), not seen (grey)",
                        {a.area.br().x, f.height - 8.0}, 10, kText, PlotFigure::Anchor::kEnd});
    figures.push_back(std::move(f));
  }
  return figures;
}

PlotFigure pathFigure(const RunMetrics& run) {
  PlotFigure f;
  f.width = 900;
  f.height = 240;
  f.title = "path_length";
  Axes a;
  a.area = {64, 26, f.width - 80.0, f.height - 70.0};
  a.x0 = run.task.t_start_s;
  a.x1 = std::max(run.task.t_end_s, a.x0 + 1e-3);
  std::vector<std::vector<cv::Point2d>> curves;  // (t, cumulative path)
  double top = 1;
  for (const ToolSeries& series : run.series) {
    std::vector<cv::Point2d> c;
    double path = 0;
    for (size_t i = 0; i < series.samples.size(); ++i) {
      if (i > 0) path += cv::norm(series.samples[i].p - series.samples[i - 1].p);
      c.emplace_back(series.samples[i].t_s, path);
    }
    top = std::max(top, path);
    curves.push_back(std::move(c));
  }
  a.y1 = top * 1.05;
  drawAxes(f, a, "time (s)", "path length (" + unitOf(run) + ")");
  for (size_t k = 0; k < curves.size(); ++k) {
    std::vector<cv::Point2d> pts;
    for (const auto& p : curves[k]) pts.push_back(a.map(p.x, p.y));
    if (pts.size() > 1) f.lines.push_back({decimate(pts), toolColor(k), 1.8});
    f.labels.push_back({run.series[k].tool, {a.area.x + 8 + 90.0 * k, a.area.y + 14}, 12,
                        toolColor(k), PlotFigure::Anchor::kStart, true});
  }
  stepMarkers(f, a, run);
  return f;
}

PlotFigure trajectoryFigure(const RunMetrics& run) {
  PlotFigure f;
  const int panels = run.has_depth ? 3 : 1;
  const double side = 280;
  f.width = static_cast<int>(panels * (side + 80) + 20);
  f.height = static_cast<int>(side + 70);
  f.title = "trajectory";
  const char* names[3][2] = {{"x", "y"}, {"x", "z"}, {"z", "y"}};
  const int axes[3][2] = {{0, 1}, {0, 2}, {2, 1}};
  const auto coord = [](const cv::Point3d& p, int i) { return i == 0 ? p.x : i == 1 ? p.y : p.z; };
  for (int panel = 0; panel < panels; ++panel) {
    const int ax = axes[panel][0], ay = axes[panel][1];
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (const ToolSeries& s : run.series)
      for (const MotionSample& m : s.samples)
        for (int d = 0; d < 2; ++d) {
          const double v = coord(m.p, d == 0 ? ax : ay);
          lo[d] = std::min(lo[d], v);
          hi[d] = std::max(hi[d], v);
        }
    if (!(hi[0] >= lo[0])) lo[0] = lo[1] = 0, hi[0] = hi[1] = 1;
    // Equal scales on both axes, with a margin.
    const double span = std::max({hi[0] - lo[0], hi[1] - lo[1], 1e-6}) * 1.08;
    Axes a;
    a.area = {60 + panel * (side + 80), 26, side, side};
    a.x0 = 0.5 * (lo[0] + hi[0]) - span / 2;
    a.x1 = a.x0 + span;
    a.y0 = 0.5 * (lo[1] + hi[1]) - span / 2;
    a.y1 = a.y0 + span;
    a.y_down = ay == 1;  // image y points down, as in the video
    const std::string u = " (" + unitOf(run) + ")";
    drawAxes(f, a, std::string(names[panel][0]) + u, std::string(names[panel][1]) + u +
                                                         (a.y_down ? ", down" : ""));
    for (size_t k = 0; k < run.series.size(); ++k) {
      const auto& samples = run.series[k].samples;
      const size_t stride = std::max<size_t>(1, samples.size() / 4000);
      std::vector<cv::Point2d> line;
      for (size_t i = 0; i < samples.size(); i += stride) {
        if (i > 0 && samples[i].segment != samples[i - stride].segment && line.size() > 1) {
          f.lines.push_back({line, toolColor(k), 1.2});
          line.clear();
        }
        line.push_back(a.map(coord(samples[i].p, ax), coord(samples[i].p, ay)));
      }
      if (line.size() > 1) f.lines.push_back({line, toolColor(k), 1.2});
    }
  }
  for (size_t k = 0; k < run.series.size(); ++k)
    f.labels.push_back({run.series[k].tool, {66 + 90.0 * k, 18}, 12, toolColor(k),
                        PlotFigure::Anchor::kStart, true});
  return f;
}

}  // namespace lapar
