#include "lesson/draw/overlay_items.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "lesson/player/anchored_overlay.h"

namespace lapar {
namespace {

constexpr int kCircleSegments = 72;
constexpr int kMaxFillSide = 512;  // px of a target's fill picture

std::vector<cv::Point2d> circlePoints(const cv::Point2d& c, double r) {
  std::vector<cv::Point2d> points;
  for (int i = 0; i < kCircleSegments; ++i) {
    const double a = 2 * M_PI * i / kCircleSegments;
    points.emplace_back(c.x + r * std::cos(a), c.y + r * std::sin(a));
  }
  return points;
}

// The two barbs of an arrow head at `to`, in reference pixels.
std::vector<cv::Point2d> arrowHead(const cv::Point2d& from, const cv::Point2d& to, double head) {
  const cv::Point2d d = to - from;
  const double len = std::hypot(d.x, d.y);
  if (len <= 0) return {};
  const cv::Point2d u = d / len, n(-u.y, u.x);
  const double back = head * std::cos(0.45), side = head * std::sin(0.45);
  return {to - u * back + n * side, to, to - u * back - n * side};
}

cv::Point2d centreOf(const std::vector<cv::Point2d>& points) {
  cv::Point2d c;
  for (const auto& p : points) c += p;
  return points.empty() ? c : c / static_cast<double>(points.size());
}

}  // namespace

float pulseFactor(double t_s, double period_s) {
  if (!(period_s > 0)) return 1.0f;
  return static_cast<float>(0.625 + 0.375 * std::cos(2 * M_PI * t_s / period_s));
}

void appendOutline(const OutlineOverlay& o, const ItemStyle& style, DrawList& out) {
  std::vector<cv::Point2d> points = o.points;
  bool closed = o.shape == OutlineShape::kPolygon;
  if (o.shape == OutlineShape::kCircle) {
    points = circlePoints(o.center, o.radius_px);
    closed = true;
  }
  const double scale = style.mapping.scaleAt(centreOf(points));
  const float alpha = style.opacity * (o.animation == Animation::kPulse
                                           ? pulseFactor(style.time_s, o.period_s) : 1.0f);
  PolylineItem line;
  line.points = style.mapping.map(points);
  if (line.points.size() < 2) return;
  line.closed = closed;
  line.color = faded(o.color, alpha);
  line.width_px = static_cast<float>(o.width_px * scale);
  line.dash_px = static_cast<float>(o.dash_px * scale);
  line.gap_px = static_cast<float>(o.gap_px * scale);
  if (o.animation == Animation::kMarchingDashes && o.period_s > 0) {
    const double phase = std::fmod(style.time_s / o.period_s, 1.0);
    line.dash_offset_px = static_cast<float>(-phase * (o.dash_px + o.gap_px) * scale);
  }
  out.items.push_back(line);
  if (o.shape != OutlineShape::kArrow || o.points.size() < 2) return;
  PolylineItem head = line;
  head.points = style.mapping.map(arrowHead(o.points[0], o.points[1], o.head_px));
  head.closed = false;
  head.dash_px = head.gap_px = head.dash_offset_px = 0;
  if (head.points.size() == 3) out.items.push_back(std::move(head));
}

void appendText(const TextOverlay& t, const ItemStyle& style, DrawList& out) {
  const auto at = style.mapping.map(t.at);
  if (!at) return;
  const double scale = style.mapping.scaleAt(t.at);
  TextItem item;
  item.utf8 = t.text;
  item.position = *at;
  item.size_px = static_cast<float>(t.size_px * scale);
  item.color = faded(t.color, style.opacity);
  item.background = faded(t.background, style.opacity);
  item.padding_px = static_cast<float>(t.padding_px * scale);
  item.align = t.align;
  out.items.push_back(std::move(item));
}

std::optional<QuadItem> pictureQuad(const Placement& placement, const ItemStyle& style) {
  const auto corners = mapQuad(style.mapping.reference_to_frame, placement.corners);
  if (!corners) return std::nullopt;
  QuadItem quad;
  quad.corners = *corners;
  quad.opacity = style.opacity;
  return quad;
}

ImageSource targetFillImage(const TargetOverlay& overlay, const LessonTarget& target,
                            const std::string& key) {
  const cv::Rect2d box = boundingBox(target.region.outline);
  const double s = std::min(1.0, kMaxFillSide / std::max(box.width, box.height));
  const cv::Size size(std::max(2, cvCeil(box.width * s)), std::max(2, cvCeil(box.height * s)));
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> poly;
  constexpr int kShift = 4;  // sub-pixel vertices
  for (const cv::Point2d& p : target.region.outline)
    poly.emplace_back(cvRound((p.x - box.x) * s * (1 << kShift)),
                      cvRound((p.y - box.y) * s * (1 << kShift)));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_AA,
               kShift);
  const Color c = overlay.fill;
  cv::Mat rgba(size, CV_8UC4,
               cv::Scalar(c.r * 255, c.g * 255, c.b * 255, 0));
  std::vector<cv::Mat> channels;
  cv::split(rgba, channels);
  mask.convertTo(channels[3], CV_8U, c.a);
  cv::merge(channels, rgba);
  ImageSource image;
  image.key = key;
  image.revision = 1;
  image.rgba = rgba;
  return image;
}

void appendTarget(const TargetOverlay& overlay, const LessonTarget& target,
                  const ImageSource& fill_image, const ItemStyle& style, DrawList& out) {
  const float alpha = style.opacity * (overlay.animation == Animation::kPulse
                                           ? pulseFactor(style.time_s, overlay.period_s) : 1.0f);
  const cv::Rect2d box = boundingBox(target.region.outline);
  const std::array<cv::Point2d, 4> corners{box.tl(), cv::Point2d(box.x + box.width, box.y),
                                           box.br(), cv::Point2d(box.x, box.y + box.height)};
  if (const auto quad = mapQuad(style.mapping.reference_to_frame, corners)) {
    QuadItem fill;
    fill.image = fill_image;
    fill.corners = *quad;
    fill.opacity = alpha;
    out.items.push_back(std::move(fill));
  }
  if (overlay.width_px <= 0) return;
  PolylineItem border;
  border.points = style.mapping.map(target.region.outline);
  if (border.points.size() < 3) return;
  border.closed = true;
  border.color = faded(overlay.border, alpha);
  border.width_px =
      static_cast<float>(overlay.width_px * style.mapping.scaleAt(target.region.point));
  out.items.push_back(std::move(border));
}

}  // namespace lapar
