#include "tracking/tools/marker_detector.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "tracking/storage_file.h"
#include "tracking/tools/tool_geometry.h"

namespace lapar {
namespace {

constexpr int kShaftSatMax = 70;   // the shaft behind a band is grey or black
constexpr int kShaftValMax = 60;   // ... or too dark to have a hue at all

// Fraction of shaft-like (grey or dark) pixels beyond `end`, outward, at 1..6 band widths.
// Points off the image count as shaft: the instrument continues out of view.
double continuation(const cv::Mat& hsv, const cv::Point2d& end, const cv::Vec2d& out,
                    double width) {
  int shaft = 0, total = 0;
  for (double k = 1; k <= 6; k += 0.5) {
    for (double side : {-0.25, 0.0, 0.25}) {
      const cv::Point2d p = end + cv::Point2d(out[0], out[1]) * (k * width) +
                            cv::Point2d(-out[1], out[0]) * (side * width);
      const int x = cvRound(p.x), y = cvRound(p.y);
      ++total;
      if (x < 0 || y < 0 || x >= hsv.cols || y >= hsv.rows) {
        ++shaft;
        continue;
      }
      const cv::Vec3b v = hsv.at<cv::Vec3b>(y, x);
      shaft += v[1] < kShaftSatMax || v[2] < kShaftValMax;
    }
  }
  return static_cast<double>(shaft) / total;
}

void maskColour(const cv::Mat& hsv, const MarkerColour& c, cv::Mat& mask) {
  if (c.hue_lo <= c.hue_hi) {
    cv::inRange(hsv, cv::Scalar(c.hue_lo, c.sat_lo, c.val_lo), cv::Scalar(c.hue_hi, c.sat_hi, 255),
                mask);
    return;
  }
  cv::Mat upper;
  cv::inRange(hsv, cv::Scalar(c.hue_lo, c.sat_lo, c.val_lo), cv::Scalar(179, c.sat_hi, 255), mask);
  cv::inRange(hsv, cv::Scalar(0, c.sat_lo, c.val_lo), cv::Scalar(c.hue_hi, c.sat_hi, 255), upper);
  mask |= upper;
}

double percentile(std::vector<double> v, double q) {
  const size_t i = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + i, v.end());
  return v[i];
}

int wrapHue(double h) { return static_cast<int>(std::lround(std::fmod(h + 360.0, 180.0))) % 180; }

std::vector<int> hueRange(const StorageReader& in, const cv::FileNode& n, const std::string& where,
                          const std::string& key, int max) {
  const cv::FileNode v = n[key];
  if (!v.isSeq() || v.size() != 2)
    in.fail("markers", where + key + ": expected [low, high]");
  std::vector<int> out;
  for (int i = 0; i < 2; ++i) {
    const cv::FileNode e = v[i];
    if (!e.isInt() && !e.isReal()) in.fail("markers", where + key + ": expected two numbers");
    const double x = e.real();
    if (x < 0 || x > max)
      in.fail("markers", where + key + ": values must be in [0, " + std::to_string(max) +
                             "], got " + std::to_string(x));
    out.push_back(static_cast<int>(std::lround(x)));
  }
  return out;
}

}  // namespace

MarkerDetectorParams defaultMarkerParams() {
  MarkerDetectorParams p;
  MarkerColour green;
  green.tool = "left";
  green.hue_lo = 40;
  green.hue_hi = 85;
  green.sat_lo = 90;
  MarkerColour blue = green;
  blue.tool = "right";
  blue.hue_lo = 95;
  blue.hue_hi = 128;
  p.markers = {green, blue};
  return p;
}

MarkerColour sampleMarkerColour(const cv::Mat& bgr, const cv::Rect& region,
                                const std::string& tool) {
  CV_Assert(bgr.type() == CV_8UC3);
  const cv::Rect r = region & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (r.area() <= 0) throw Error("marker region is outside the frame");
  cv::Mat hsv;
  cv::cvtColor(bgr(r), hsv, cv::COLOR_BGR2HSV);
  // Only coloured pixels: glints and shadow inside the clicked region have no useful hue.
  std::vector<double> hue_x, hue_y, sats, vals, hues;
  for (int y = 0; y < hsv.rows; ++y)
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3b v = hsv.at<cv::Vec3b>(y, x);
      if (v[1] < 50 || v[2] < 40) continue;
      hues.push_back(v[0]);
      hue_x.push_back(std::cos(v[0] * std::numbers::pi / 90));
      hue_y.push_back(std::sin(v[0] * std::numbers::pi / 90));
      sats.push_back(v[1]);
      vals.push_back(v[2]);
    }
  if (hues.size() < 20)
    throw Error("marker region " + std::to_string(r.x) + "," + std::to_string(r.y) + "," +
                std::to_string(r.width) + "," + std::to_string(r.height) + " has only " +
                std::to_string(hues.size()) +
                " coloured pixels (saturation >= 50, value >= 40); click on the band itself");
  double mx = 0, my = 0;
  for (size_t i = 0; i < hues.size(); ++i) mx += hue_x[i], my += hue_y[i];
  const double mean = std::atan2(my, mx) * 90 / std::numbers::pi;  // hue units, may be negative
  std::vector<double> dev;
  for (double h : hues) dev.push_back(std::remainder(h - mean, 180.0));
  constexpr double kHueMargin = 6, kSatMargin = 25;
  MarkerColour c;
  c.tool = tool;
  c.hue_lo = wrapHue(mean + percentile(dev, 0.02) - kHueMargin);
  c.hue_hi = wrapHue(mean + percentile(dev, 0.98) + kHueMargin);
  c.sat_lo = std::max(40, static_cast<int>(percentile(sats, 0.02) - kSatMargin));
  c.sat_hi = 255;
  c.val_lo = std::clamp(static_cast<int>(percentile(vals, 0.02) * 0.5), 20, 60);
  return c;
}

double tipOffsetWidths(const ToolCandidate& band, const cv::Point2d& tip_px) {
  if (band.width_px <= 0) return 0;
  const cv::Point2d d = tip_px - band.tip_px;
  return -(d.x * band.shaft_dir[0] + d.y * band.shaft_dir[1]) / band.width_px;
}

ColourMarkerDetector::ColourMarkerDetector(MarkerDetectorParams params)
    : params_(std::move(params)) {
  if (params_.markers.empty()) throw Error("marker detector: no marker colours given");
}

std::vector<std::string> ColourMarkerDetector::tools() const {
  std::vector<std::string> out;
  for (const MarkerColour& m : params_.markers)
    if (std::find(out.begin(), out.end(), m.tool) == out.end()) out.push_back(m.tool);
  return out;
}

std::vector<ToolCandidate> ColourMarkerDetector::detect(const cv::Mat& bgr,
                                                        const cv::Rect& search_px) {
  CV_Assert(bgr.type() == CV_8UC3);
  const double scale = std::min(1.0, static_cast<double>(params_.work_width_px) / bgr.cols);
  if (scale < 1) areaDownscale(bgr, small_, scale);
  const cv::Mat& work = scale < 1 ? small_ : bgr;
  cv::Rect roi(0, 0, work.cols, work.rows);
  if (search_px.area() > 0) {
    const cv::Rect s(cvFloor(search_px.x * scale), cvFloor(search_px.y * scale),
                     cvCeil(search_px.width * scale), cvCeil(search_px.height * scale));
    roi &= s;
  }
  cv::cvtColor(work, hsv_, cv::COLOR_BGR2HSV);
  const cv::Mat kernel = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(params_.opening_px, params_.opening_px));
  std::vector<ToolCandidate> all;
  for (const MarkerColour& colour : params_.markers) {
    maskColour(hsv_(roi), colour, mask_);
    if (params_.opening_px > 1) cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, kernel);
    const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
    std::vector<ToolCandidate> found;
    for (int i = 1; i < n; ++i) {
      const int area = stats_.at<int>(i, cv::CC_STAT_AREA);
      if (area < params_.min_area_px) continue;
      const cv::Rect box(stats_.at<int>(i, cv::CC_STAT_LEFT), stats_.at<int>(i, cv::CC_STAT_TOP),
                         stats_.at<int>(i, cv::CC_STAT_WIDTH),
                         stats_.at<int>(i, cv::CC_STAT_HEIGHT));
      BlobAxis axis = blobAxis(labels_, i, box);
      const cv::Point2d offset(roi.x, roi.y);
      axis.centre += offset, axis.end_a += offset, axis.end_b += offset;
      // The shaft continues beyond the proximal end; the jaws and tissue beyond the distal one.
      const double cont_a = continuation(hsv_, axis.end_a, -axis.dir, axis.width);
      const double cont_b = continuation(hsv_, axis.end_b, axis.dir, axis.width);
      bool a_is_distal = cont_a < cont_b;
      if (std::abs(cont_a - cont_b) < 0.15)  // undecided: the proximal end is nearer the border
        a_is_distal = distanceToBorder(axis.end_a, hsv_.size()) >
                      distanceToBorder(axis.end_b, hsv_.size());
      const cv::Point2d distal = a_is_distal ? axis.end_a : axis.end_b;
      const cv::Vec2d to_trocar = a_is_distal ? axis.dir : -axis.dir;
      const cv::Point2d tip = distal - cv::Point2d(to_trocar[0], to_trocar[1]) *
                                           (colour.tip_offset_widths * axis.width);
      ToolCandidate c;
      c.tip_px = toFull(tip, scale);
      c.shaft_dir = to_trocar;
      c.box_px = cv::Rect2d((box.x + roi.x) / scale, (box.y + roi.y) / scale, box.width / scale,
                            box.height / scale);
      c.width_px = axis.width / scale;
      c.score = 1.0 - std::exp(-area / (4.0 * params_.min_area_px));
      c.label = colour.tool;
      found.push_back(c);
    }
    std::sort(found.begin(), found.end(),
              [](const ToolCandidate& a, const ToolCandidate& b) { return a.score > b.score; });
    if (static_cast<int>(found.size()) > params_.max_per_marker)
      found.resize(params_.max_per_marker);
    all.insert(all.end(), found.begin(), found.end());
  }
  std::sort(all.begin(), all.end(),
            [](const ToolCandidate& a, const ToolCandidate& b) { return a.score > b.score; });
  return all;
}

MarkerDetectorParams readMarkerFile(const std::filesystem::path& path) {
  StorageReader in(path, "a marker colour file (`lapar calibrate marker`)");
  if (in.text("detector") != "marker")
    in.fail("detector", "expected \"marker\", got \"" + in.text("detector") + "\"");
  MarkerDetectorParams p;
  if (in.has("opening_px")) p.opening_px = in.integer("opening_px", 1, 31);
  if (in.has("min_area_px")) p.min_area_px = in.number("min_area_px", 1, 1e6);
  if (in.has("work_width_px")) p.work_width_px = in.integer("work_width_px", 64, 8192);
  if (in.has("max_per_marker")) p.max_per_marker = in.integer("max_per_marker", 1, 16);
  const cv::FileNode list = in.node("markers");
  if (!list.isSeq() || list.size() == 0)
    in.fail("markers", "expected a list of {tool, hue: [lo, hi], saturation: [lo, hi], ...}");
  for (int i = 0; i < static_cast<int>(list.size()); ++i) {
    const cv::FileNode m = list[i];
    const std::string where = "item " + std::to_string(i + 1) + ": ";
    if (!m.isMap()) in.fail("markers", where + "expected a map");
    MarkerColour c;
    if (!m["tool"].isString() || m["tool"].string().empty())
      in.fail("markers", where + "tool: expected the instrument's name (left, right)");
    c.tool = m["tool"].string();
    const std::vector<int> hue = hueRange(in, m, where, "hue", 179);
    const std::vector<int> sat = hueRange(in, m, where, "saturation", 255);
    c.hue_lo = hue[0], c.hue_hi = hue[1], c.sat_lo = sat[0], c.sat_hi = sat[1];
    if (c.sat_lo > c.sat_hi) in.fail("markers", where + "saturation: low is above high");
    if (!m["value_min"].isNone()) c.val_lo = static_cast<int>(in.number(m["value_min"],
                                                                       "value_min", 0, 255));
    if (!m["tip_offset_widths"].isNone())
      c.tip_offset_widths = in.number(m["tip_offset_widths"], "tip_offset_widths", -50, 50);
    if (!m["width_mm"].isNone()) c.width_mm = in.number(m["width_mm"], "width_mm", 0, 100);
    p.markers.push_back(c);
  }
  return p;
}

void writeMarkerFile(const std::filesystem::path& path, const MarkerDetectorParams& p) {
  cv::FileStorage fs = openStorageForWriting(path);
  fs << "detector" << "marker";
  fs << "opening_px" << p.opening_px << "min_area_px" << p.min_area_px;
  fs << "work_width_px" << p.work_width_px << "max_per_marker" << p.max_per_marker;
  fs << "markers" << "[";
  for (const MarkerColour& c : p.markers) {
    fs << "{" << "tool" << c.tool;
    fs << "hue" << "[:" << c.hue_lo << c.hue_hi << "]";
    fs << "saturation" << "[:" << c.sat_lo << c.sat_hi << "]";
    fs << "value_min" << c.val_lo << "tip_offset_widths" << c.tip_offset_widths;
    fs << "width_mm" << c.width_mm << "}";
  }
  fs << "]";
  fs.release();
}

}  // namespace lapar
