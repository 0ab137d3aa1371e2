#include "tracking/tools/shaft_detector.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "tracking/tools/tool_geometry.h"

namespace lapar {

struct ShaftDetector::Shaft {
  cv::Point2d distal_px;   // full-resolution end of the dark blob
  cv::Vec2d out;           // unit, proximal -> distal
  double width_px = 0;     // full resolution
  double length_px = 0;
  double score = 0;
  bool stub = false;       // short and wide: a tool only with its jaws seen
};

namespace {

constexpr int kVeryDark = 30;  // below this, saturation means nothing: count as dark
constexpr double kTruncatedBlade = 0.8;  // a blade this much shorter than its partner was cut
constexpr double kMaxRefineWidthPx = 48;  // wider shafts are refined on a halved frame
// A metal blob narrower than this fraction of its length is one blade: drawn blades taper from
// 0.4 to 0.15 shaft widths over 2.5 (0.11 to 0.16 of their length), closed jaws seen as one
// blob are about twice as wide (0.28).
constexpr double kOneBladeMaxWidth = 0.22;

struct PixelClass {
  bool dark = false, grey = false;
};

inline PixelClass classify(const uchar* bgr, const ShaftDetectorParams& p) {
  const int mx = std::max({bgr[0], bgr[1], bgr[2]});
  const int mn = std::min({bgr[0], bgr[1], bgr[2]});
  PixelClass c;
  c.grey = mx < kVeryDark || ((mx - mn) < p.sat_max * mx && mx - mn <= p.grey_chroma_max);
  c.dark = mx < p.dark_max && (mx < kVeryDark || mx - mn <= p.dark_chroma_max);
  return c;
}

// The component's pixels that lie in `frame` (the image border band and the outside of the
// picture), split by the side of the blob's centre they lie on.
BorderContact frameContact(const cv::Mat& labels, int label, const cv::Rect& box,
                           const BlobAxis& axis, const cv::Mat& frame) {
  BorderContact contact;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const int* row = labels.ptr<int>(y);
    const uchar* f = frame.ptr<uchar>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (row[x] != label || !f[x]) continue;
      ++contact.total;
      const double t = (x - axis.centre.x) * axis.dir[0] + (y - axis.centre.y) * axis.dir[1];
      (t < 0 ? contact.at_a : contact.at_b)++;
    }
  }
  return contact;
}

// Pixels around the distal end in the shaft's own coordinates: along (towards the tip, 0 at
// the coarse end) and across.
struct AxisFrame {
  cv::Point2d origin;
  cv::Vec2d out, perp;
  double along(double x, double y) const {
    return (x - origin.x) * out[0] + (y - origin.y) * out[1];
  }
  double across(double x, double y) const {
    return (x - origin.x) * perp[0] + (y - origin.y) * perp[1];
  }
  cv::Point2d at(double a, double c) const {
    return origin + cv::Point2d(out[0] * a + perp[0] * c, out[1] * a + perp[1] * c);
  }
};

// The jaw pixels inside the opening cone of `f` from the pivot at (neck, c0): those of
// `labels` marked in `keep`, each visited as fn(x, y, a, c) in frame pixels, with a its
// distance from the neck along the axis and c across it.
struct JawCone {
  const cv::Mat& labels;
  const std::vector<char>& keep;
  cv::Rect roi;
  AxisFrame f;
  double neck, c0, width, jaw_px, tan_open;
  template <typename Fn>
  void forEach(Fn&& fn) const {
    for (int y = 0; y < roi.height; ++y)
      for (int x = 0; x < roi.width; ++x) {
        const int l = labels.at<int>(y, x);
        if (l == 0 || !keep[l]) continue;
        const double px = x + roi.x, py = y + roi.y;
        const double a = f.along(px, py) - neck, c = f.across(px, py);
        if (a < -0.5 || a > 1.3 * jaw_px || std::abs(c - c0) > 0.6 * width + a * tan_open) continue;
        fn(px, py, a, c);
      }
  }
};

// The principal direction of the jaw pixels in `cone`, if they form an elongated blob within
// kMaxJawTurnDeg of its axis: closed or slightly open jaws lie along the instrument's axis,
// and so does a V opened symmetrically about it.
std::optional<cv::Vec2d> jawAxis(const JawCone& cone) {
  constexpr double kMaxJawTurnDeg = 20, kMinElongation = 2.5;
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  cone.forEach([&](double px, double py, double, double) {
    n += 1, sx += px, sy += py, sxx += px * px, syy += py * py, sxy += px * py;
  });
  if (n < 10) return std::nullopt;
  const double mx = sx / n, my = sy / n;
  const double cxx = sxx / n - mx * mx, cyy = syy / n - my * my, cxy = sxy / n - mx * my;
  const double half_trace = (cxx + cyy) / 2;
  const double root = std::sqrt(std::max(0.0, half_trace * half_trace - (cxx * cyy - cxy * cxy)));
  const double major = half_trace + root, minor = half_trace - root;
  if (minor <= 0 || major < kMinElongation * kMinElongation * minor) return std::nullopt;
  cv::Vec2d dir =
      std::abs(cxy) > 1e-12 ? cv::Vec2d(major - cyy, cxy) : cv::Vec2d(cxx >= cyy, cxx < cyy);
  dir /= cv::norm(dir);
  if (dir.dot(cone.f.out) < 0) dir = -dir;
  if (dir.dot(cone.f.out) < std::cos(kMaxJawTurnDeg * std::numbers::pi / 180)) return std::nullopt;
  return dir;
}

// Where the dark shaft ends along the axis: the first 1-px bin past which fewer than half the
// pixels near the axis are dark, interpolated between bins.
double findNeck(const std::vector<int>& dark, const std::vector<int>& total, double a0) {
  bool in_shaft = false;
  double previous = 1;
  for (size_t i = 0; i < dark.size(); ++i) {
    if (total[i] == 0) continue;
    const double f = static_cast<double>(dark[i]) / total[i];
    if (f >= 0.5) in_shaft = true;
    if (in_shaft && f < 0.5) {
      const double t = (previous - 0.5) / std::max(previous - f, 1e-6);
      return a0 + static_cast<double>(i) - 1 + std::clamp(t, 0.0, 1.0) + 0.5;
    }
    previous = f;
  }
  return a0 + static_cast<double>(dark.size());
}

// A dark run across the shaft: its edges across the axis, and whether the frame cut it there.
struct DarkRun {
  double lo = 0, hi = 0;
  bool lo_cut = false, hi_cut = false;
};

// max(B, G, R) at a sub-pixel point, bilinear (the point at least a pixel inside the frame).
double brightnessAt(const cv::Mat& bgr, cv::Point2d p) {
  const int x = static_cast<int>(std::floor(p.x)), y = static_cast<int>(std::floor(p.y));
  const double fx = p.x - x, fy = p.y - y;
  const auto at = [&](int xx, int yy) {
    const uchar* q = bgr.ptr<uchar>(yy) + 3 * xx;
    return static_cast<double>(std::max({q[0], q[1], q[2]}));
  };
  return (1 - fy) * ((1 - fx) * at(x, y) + fx * at(x + 1, y)) +
         fy * ((1 - fx) * at(x, y + 1) + fx * at(x + 1, y + 1));
}

// The dark run across the shaft at `a` along `f`: from the axis outwards, on either side, to
// the last dark sample before a gap wider than a specular stripe. Dark things beside the shaft
// (printed rings, vessels) do not pull its centre as a mean over the cross-section would. A side
// is cut where the frame ends before the run does (a shaft entering along the border).
// nullopt where the run reaches 1.5 `w` from the axis (something dark joins it) or both sides
// are cut.
std::optional<DarkRun> darkRun(const cv::Mat& bgr, const AxisFrame& f, double a, double w,
                               double step, const ShaftDetectorParams& params) {
  const double max_gap = 0.2 * w, reach = 1.5 * w;
  const cv::Rect2d inner(0, 0, bgr.cols - 1, bgr.rows - 1);
  DarkRun run;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1 : 1;
    double last = 0, gap = 0;
    bool ended = false, cut = false;
    for (double c = 0; c <= reach; c += step) {
      const cv::Point2d p = f.at(a, sign * c);
      const int x = cvRound(p.x), y = cvRound(p.y);
      if (x < 0 || y < 0 || x >= bgr.cols || y >= bgr.rows) {
        cut = true;
        break;
      }
      if (classify(bgr.ptr<uchar>(y) + 3 * x, params).dark) {
        last = c, gap = 0;
      } else if ((gap += step) > max_gap) {
        ended = true;
        break;
      }
    }
    if (!ended && !cut) return std::nullopt;
    // The edge between the last dark sample and the next, where the brightness crosses the
    // dark threshold: nearest-pixel samples alone put it on whole pixels, and a centre line
    // fitted to them over a short stretch of shaft tilts by a degree or two.
    double edge = last;
    const cv::Point2d in = f.at(a, sign * last), out = f.at(a, sign * (last + step));
    if (!cut && inner.contains(in) && inner.contains(out)) {
      const double v0 = brightnessAt(bgr, in), v1 = brightnessAt(bgr, out);
      const double t = params.dark_max;
      edge += v1 > v0 ? step * std::clamp((t - v0) / (v1 - v0), 0.0, 1.0) : 0.5 * step;
    }
    (side == 0 ? run.lo : run.hi) = sign * edge;
    (side == 0 ? run.lo_cut : run.hi_cut) = cut;
  }
  if (run.lo_cut && run.hi_cut) return std::nullopt;
  return run;
}

// The shaft's centre line behind the neck, c = p + q (a - neck) in `f`, fitted to the centres of
// the dark runs across it (twice, the second time without those off by more than 1.5 px): from
// the neck back to `a_lo` a pixel apart, then on to `back` on a sparser grid (far enough to see
// the tilt the coarse axis may have where something dark crossed the blob at the working
// resolution; it is only a line). A mean over the cross-section would be pulled by dark rings
// crossing beside the shaft and, along a border that cuts the shaft, towards the frame's
// inside (several degrees each). Runs cut by the frame on one side
// are centred half the shaft's typical width inside their other edge: the 20th percentile of
// the runs seen whole, or with none, `width`.
struct CentreLine {
  double p = 0, q = 0;
};
std::optional<CentreLine> fitCentreLine(const cv::Mat& bgr, const AxisFrame& f, double neck,
                                        double w, double width, double a_lo, double back,
                                        const ShaftDetectorParams& params) {
  std::vector<std::pair<double, DarkRun>> runs;
  const auto sampleRun = [&](double a, double step) {
    if (auto r = darkRun(bgr, f, a, w, step, params)) runs.emplace_back(a, *r);
  };
  for (double a = neck - 0.5 * w - 0.5; a >= a_lo; a -= 1) sampleRun(a, 1.0);
  const double step = std::max(1.0, w / 10);
  for (double a = a_lo - step / 2; a > -back; a -= step) sampleRun(a, step);
  const auto seenWhole = [&](const DarkRun& r) {
    return !r.lo_cut && !r.hi_cut && r.hi - r.lo >= 0.5 * w;
  };
  // Something dark that touches the shaft only widens its runs: the typical width is one of
  // the narrower.
  std::vector<double> whole;
  for (const auto& [a, r] : runs)
    if (seenWhole(r)) whole.push_back(r.hi - r.lo);
  double typical = width;
  if (!whole.empty()) {
    std::nth_element(whole.begin(), whole.begin() + whole.size() / 5, whole.end());
    typical = whole[whole.size() / 5];
  }
  std::vector<cv::Point2d> centres;
  for (const auto& [a, r] : runs) {
    if (seenWhole(r) && r.hi - r.lo <= typical + std::max(2.0, 0.1 * typical))
      centres.emplace_back(a - neck, (r.lo + r.hi) / 2);
    else if (r.lo_cut != r.hi_cut)
      centres.emplace_back(a - neck, r.lo_cut ? r.hi - typical / 2 : r.lo + typical / 2);
  }
  std::optional<CentreLine> line;
  for (int pass = 0; pass < 2; ++pass) {
    double sa = 0, sc = 0, saa = 0, sac = 0;
    int n = 0;
    for (const cv::Point2d& m : centres) {
      if (line && std::abs(m.y - (line->p + line->q * m.x)) > 1.5) continue;
      sa += m.x, sc += m.y, saa += m.x * m.x, sac += m.x * m.y, ++n;
    }
    const double det = n * saa - sa * sa;
    if (n < 5 || det <= 1e-9) break;
    const double q = (n * sac - sa * sc) / det;
    line = CentreLine{(sc - q * sa) / n, q};
  }
  return line;
}

// A tip the detector sees lies in the picture.
bool inView(const cv::Point2d& p, cv::Size size) { return distanceToBorder(p, size) > -1.0; }

struct Blade {
  cv::Point2d proximal, distal;  // full resolution
  double length = 0, width = 0;
};

struct BladePair {
  cv::Point2d pivot, tip;
  cv::Vec2d back;  // unit, tip -> pivot
};

// A lone jaw's pixel: bright and neutral.
inline bool isMetalPixel(const uchar* bgr, const ShaftDetectorParams& params) {
  const int mx = std::max({bgr[0], bgr[1], bgr[2]}), mn = std::min({bgr[0], bgr[1], bgr[2]});
  return mx >= params.metal_min && mx - mn <= params.metal_chroma_max;
}

bool isMetal(const cv::Mat& bgr, cv::Point2d p, const ShaftDetectorParams& params) {
  const int x = cvRound(p.x), y = cvRound(p.y);
  if (x < 0 || y < 0 || x >= bgr.cols || y >= bgr.rows) return false;
  return isMetalPixel(bgr.ptr<uchar>(y) + 3 * x, params);
}

// The part t in [t0, t1] of the ray pivot + t dir that lies in the picture (empty: t0 > t1).
std::pair<double, double> clipToView(cv::Point2d pivot, cv::Point2d dir, double t1, cv::Size size) {
  double t0 = 0;
  const double lo[2] = {0, 0}, hi[2] = {size.width - 1.0, size.height - 1.0};
  const double p[2] = {pivot.x, pivot.y}, d[2] = {dir.x, dir.y};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (p[k] < lo[k] || p[k] > hi[k]) return {1, 0};
      continue;
    }
    double a = (lo[k] - p[k]) / d[k], b = (hi[k] - p[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return {t0, t1};
}

// How much of the blade from `pivot` along `dir` (unit), `length` long, is metal where it lies
// in the picture (a pixel either side counts: the line is not pixel-aligned), 0 unless it ends
// there (no metal just past its far end), negative when too little of it is in view. Gives up
// (0) once it cannot beat `to_beat`.
double bladeCoverage(const cv::Mat& bgr, cv::Point2d pivot, cv::Point2d dir, double length,
                     double min_visible, double to_beat, const ShaftDetectorParams& params) {
  const auto [t0, t1] = clipToView(pivot, dir, length, bgr.size());
  const int seen = t1 >= t0 ? static_cast<int>(std::floor(t1 - t0)) + 1 : 0;
  if (seen < min_visible || t1 < length) return -1;
  const cv::Point2d across(-dir.y, dir.x);
  const int allowed_misses = static_cast<int>((1 - to_beat) * seen);
  int misses = 0;
  for (int i = 0; i < seen; ++i) {
    const cv::Point2d q = pivot + dir * (length - i);
    if (!isMetal(bgr, q, params) && !isMetal(bgr, q + across, params) &&
        !isMetal(bgr, q - across, params) && ++misses > allowed_misses)
      return 0;
  }
  int past = 0;
  for (double t = length + 2; t <= length + 4; t += 1) past += isMetal(bgr, pivot + dir * t, params);
  return past > 1 ? 0 : 1.0 - static_cast<double>(misses) / seen;
}

cv::Point2d rotated(cv::Point2d u, double angle_deg) {
  const double r = angle_deg * std::numbers::pi / 180, c = std::cos(r), s = std::sin(r);
  return {c * u.x - s * u.y, s * u.x + c * u.y};
}

// A lone blade's partner that segmentation lost (thin, seen edge-on, or broken by shading):
// the line through a pivot behind `a`, one blade length from both far ends, that is metal
// along its visible length and ends there. Searched coarse then fine over the pivot's
// distance and the opening angle.
std::optional<BladePair> findPartnerBlade(const cv::Mat& bgr, const Blade& a,
                                          const ShaftDetectorParams& params) {
  constexpr double kMinCoverage = 0.85, kMinOpeningDeg = 6;
  const cv::Point2d u = (a.distal - a.proximal) * (1 / std::max(a.length, 1e-9));
  const double min_visible = std::max(6.0, 0.4 * a.length);
  const double max_opening = 2 * params.max_opening_deg;
  struct Best {
    double coverage = kMinCoverage, length = 0, angle = 0;
  } best;
  const auto tryOne = [&](double length, double angle_deg) {
    const double cover = bladeCoverage(bgr, a.distal - u * length, rotated(u, angle_deg), length,
                                       min_visible, best.coverage, params);
    if (cover > best.coverage) best = {cover, length, angle_deg};
  };
  const auto search = [&](double l0, double l1, double dl, double a0, double a1, double da) {
    for (double l = l0; l <= l1; l += dl)
      for (double g = a0; g <= a1; g += da) {
        if (std::abs(g) < kMinOpeningDeg || std::abs(g) > max_opening) continue;
        // A line whose far end lies within a thin blade's own width runs through its pixels:
        // no second blade. (A wider blob is nearly closed jaws seen as one, whose bisector
        // that line is.)
        if (a.width < kOneBladeMaxWidth * a.length &&
            l * std::sin(std::abs(g) * std::numbers::pi / 180) < a.width)
          continue;
        tryOne(l, g);
      }
  };
  search(a.length + 2, 3 * a.length + 10, 3, -max_opening, max_opening, 2);
  if (best.length == 0) return std::nullopt;
  const Best coarse = best;
  search(coarse.length - 3, coarse.length + 3, 0.5, coarse.angle - 2, coarse.angle + 2, 0.5);
  const cv::Point2d pivot = a.distal - u * best.length;
  cv::Point2d bis = u + rotated(u, best.angle);
  bis *= 1 / cv::norm(bis);
  return BladePair{pivot, pivot + bis * best.length, cv::Vec2d(-bis.x, -bis.y)};
}

// Letterbox bars (thinner than the shaft-wide regions above) are outside too.
void markLetterbox(const cv::Mat& work, int limit, cv::Mat& outside) {
  const LetterboxBars bars = letterboxBars(work, limit);
  const cv::Rect inside = bars.inside(work.size());
  outside.colRange(0, bars.left).setTo(255);
  outside.colRange(inside.x + inside.width, work.cols).setTo(255);
  outside.rowRange(0, bars.top).setTo(255);
  outside.rowRange(inside.y + inside.height, work.rows).setTo(255);
}

// Keeps the regions of `mask` that run along the image border: a letterbox bar, an endoscope's
// ring or a black corner touches the border over more than the square root of its area, a
// shaft (whose dark values the border's darkest level can come from, close up) only across its
// width, running inwards for several widths.
void keepAlongTheBorder(cv::Mat& mask) {
  constexpr double kMaxAreaPerContactSquared = 1.0;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 4, CV_32S);
  std::vector<int> contact(n, 0);
  for (int x = 0; x < mask.cols; ++x)
    ++contact[labels.at<int>(0, x)], ++contact[labels.at<int>(mask.rows - 1, x)];
  for (int y = 1; y + 1 < mask.rows; ++y)
    ++contact[labels.at<int>(y, 0)], ++contact[labels.at<int>(y, mask.cols - 1)];
  std::vector<uchar> keep(n, 0);
  for (int i = 1; i < n; ++i) {
    const double c = contact[i];
    keep[i] = c > 0 && stats.at<int>(i, cv::CC_STAT_AREA) <= kMaxAreaPerContactSquared * c * c;
  }
  for (int y = 0; y < mask.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uchar* out = mask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x) out[x] = keep[l[x]] ? 255 : 0;
  }
}

// The window around a shaft's distal end that its neck and jaws are looked for in: along the
// axis in [a_lo, a_hi), across it within c_max; roi is its bounding box, clipped to the image.
struct RefineWindow {
  double a_lo = 0, a_hi = 0, c_max = 0;
  cv::Rect roi;
};

RefineWindow refineWindow(const AxisFrame& f, double w, double jaw, double tan_open,
                          cv::Size image) {
  RefineWindow win;
  win.a_lo = -2.5 * w, win.a_hi = 1.5 * jaw + w;
  win.c_max = 0.6 * w + win.a_hi * tan_open;
  cv::Rect2d bounds;
  {
    std::vector<cv::Point2f> corners;
    for (double a : {win.a_lo, win.a_hi})
      for (double c : {-win.c_max, win.c_max}) corners.emplace_back(f.at(a, c));
    bounds = cv::boundingRect(corners);
  }
  win.roi = cv::Rect(bounds) & cv::Rect(0, 0, image.width, image.height);
  return win;
}

// The first and last column of image row y inside the window.
std::pair<double, double> windowSpan(const AxisFrame& f, const RefineWindow& win, int y) {
  double x0 = win.roi.x, x1 = win.roi.x + win.roi.width - 1;
  const auto clip = [&](double k, double v0, double lo, double hi) {  // lo <= v0 + k (x - ox) <= hi
    if (std::abs(k) < 1e-12) {
      if (v0 < lo || v0 > hi) x1 = x0 - 1;
      return;
    }
    double xa = f.origin.x + (lo - v0) / k, xb = f.origin.x + (hi - v0) / k;
    if (xa > xb) std::swap(xa, xb);
    x0 = std::max(x0, std::floor(xa)), x1 = std::min(x1, std::ceil(xb));
  };
  clip(f.out[0], (y - f.origin.y) * f.out[1], win.a_lo, win.a_hi);
  clip(f.perp[0], (y - f.origin.y) * f.perp[1], -win.c_max, win.c_max);
  return {x0, x1};
}

// Per 1-px bin along the window: the pixels near the axis and the dark ones among them, the
// dark pixels within the widest shaft, and the count and summed across offset of the dark
// pixels near the centre line; grey_mask (over the window's roi) marks grey pixels that are
// not dark, the jaw candidates.
struct AxisProfile {
  std::vector<int> dark, total, width_count, centre_count;
  std::vector<double> centre_sum;
  cv::Mat grey_mask;
};

AxisProfile profileAlongAxis(const cv::Mat& bgr, const AxisFrame& f, const RefineWindow& win,
                             double w, const ShaftDetectorParams& params) {
  const int bins = static_cast<int>(std::ceil(win.a_hi - win.a_lo));
  AxisProfile p;
  p.dark.assign(bins, 0), p.total.assign(bins, 0);
  p.width_count.assign(bins, 0);
  p.centre_count.assign(bins, 0);
  p.centre_sum.assign(bins, 0.0);
  const cv::Rect& roi = win.roi;
  p.grey_mask = cv::Mat::zeros(roi.size(), CV_8UC1);
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const uchar* row = bgr.ptr<uchar>(y);
    const auto [x0, x1] = windowSpan(f, win, y);
    for (int x = static_cast<int>(x0); x <= static_cast<int>(x1); ++x) {
      const double a = f.along(x, y), c = f.across(x, y);
      if (a < win.a_lo || a >= win.a_hi) continue;
      const PixelClass pc = classify(row + 3 * x, params);
      const int bin = static_cast<int>(a - win.a_lo);
      if (std::abs(c) <= 0.4 * w) {
        ++p.total[bin];
        p.dark[bin] += pc.dark;
      }
      if (pc.dark && std::abs(c) <= 1.3 * w) ++p.width_count[bin];
      if (pc.dark && std::abs(c) <= 1.0 * w) ++p.centre_count[bin], p.centre_sum[bin] += c;
      if (pc.grey && !pc.dark) p.grey_mask.at<uchar>(y - roi.y, x - roi.x) = 255;
    }
  }
  return p;
}

// The shaft just behind the neck: its width sets the scale of the jaw model, and its centre
// line's offset c0 across the axis is where the blades pivot.
struct NeckScale {
  double width = 0, c0 = 0;
};

NeckScale shaftBehindNeck(const AxisProfile& p, double neck, double a_lo, double w) {
  std::vector<double> behind;
  double c_sum = 0;
  int c_count = 0;
  const int bins = static_cast<int>(p.width_count.size());
  for (int i = 0; i < bins; ++i) {
    const double a = a_lo + i + 0.5;
    if (a > neck - 2.0 * w && a < neck - 0.5 * w) {
      behind.push_back(p.width_count[i]);
      c_sum += p.centre_sum[i];
      c_count += p.centre_count[i];
    }
  }
  NeckScale s;
  s.width = behind.size() >= 3 ? median(behind) : w;
  s.c0 = c_count > 0 ? std::clamp(c_sum / c_count, -0.5 * w, 0.5 * w) : 0.0;
  return s;
}

// Per label of `jaw_labels` (over `roi`), whether one of its pixels lies at the neck, near the
// axis: the jaws are connected to the shaft there.
std::vector<char> labelsAtNeck(const cv::Mat& jaw_labels, int n, const cv::Rect& roi,
                               const AxisFrame& f, double neck, double width) {
  std::vector<char> touches_neck(n, 0);
  for (int y = 0; y < roi.height; ++y)
    for (int x = 0; x < roi.width; ++x) {
      const int l = jaw_labels.at<int>(y, x);
      if (l == 0) continue;
      const double a = f.along(x + roi.x, y + roi.y), c = f.across(x + roi.x, y + roi.y);
      if (std::abs(a - neck) < 0.3 * width && std::abs(c) < 0.6 * width) touches_neck[l] = 1;
    }
  return touches_neck;
}

// The far end of the jaw pixels on each side of the pivot's line (side 1: c >= c0), and the
// box of all of them (from the neck on the axis).
struct JawEnds {
  struct Extreme {
    double a = -1e9, c = 0;
    bool found = false;
  } side[2];
  cv::Rect2d box;
};

JawEnds farJawEnds(const JawCone& jaws) {
  JawEnds ends;
  auto& side = ends.side;
  const double c0 = jaws.c0;
  ends.box = cv::Rect2d(jaws.f.at(jaws.neck, 0), cv::Size2d(0, 0));
  std::vector<cv::Point2d> cone;  // (a, c) of each jaw pixel in the cone
  jaws.forEach([&](double px, double py, double a, double c) {
    JawEnds::Extreme& e = side[c >= c0 ? 1 : 0];
    if (a > e.a) e = {a, c, true};
    ends.box |= cv::Rect2d(px - 0.5, py - 0.5, 1, 1);
    cone.emplace_back(a, c);
  });
  // Across, each far end is the mean of the pixels within a pixel of it: the one farthest
  // pixel moves across by whole pixels as the jaws move, and the tip with it.
  double sum[2] = {0, 0};
  int count[2] = {0, 0};
  for (const cv::Point2d& p : cone) {
    const int s = p.y >= c0 ? 1 : 0;
    if (p.x >= side[s].a - 1.0) sum[s] += p.y, ++count[s];
  }
  for (int s = 0; s < 2; ++s)
    if (count[s] > 0) side[s].c = sum[s] / count[s];
  return ends;
}

// The closed-jaw tip, its jaw length and box, from the blades' far ends about the pivot at
// (neck, c0) of `f`.
void placeTipAtJaws(const JawEnds& ends, const AxisFrame& f, double neck, double c0,
                    ToolCandidate& cand) {
  const auto& side = ends.side;
  // Each blade's far end lies one blade length from the pivot (pixel centres sit half a pixel
  // inside the blade's true extent); the closed-jaw tip is that far along the axis.
  // Both blades are as long: one much shorter than the other was cut short (hidden, or lost
  // to the segmentation where the closed blades overlap), and only the longer one counts.
  double lengths[2] = {0, 0};
  for (int s = 0; s < 2; ++s)
    if (side[s].found) lengths[s] = std::hypot(side[s].a + 0.5, side[s].c - c0);
  const double longer = std::max(lengths[0], lengths[1]), shorter = std::min(lengths[0], lengths[1]);
  const double length = shorter >= kTruncatedBlade * longer ? (longer + shorter) / 2 : longer;
  cand.tip_px = f.at(neck + length, c0);
  cand.jaw_length_px = length;
  // Its direction from the pivot: the bisector of the directions to the two blades' far ends,
  // which open symmetrically about the instrument's axis. Measured at the jaws, it does not
  // share the tilt that the shaft's centre line, fitted behind the neck, can have when little
  // of the shaft is in view. With one blade cut short the centre line stays: the farthest
  // pixels on either side of closed jaws lie off the axis by half their width, and only as
  // far along as each other do they point along it together.
  if (side[0].found && side[1].found && shorter >= kTruncatedBlade * longer) {
    cv::Point2d bisector(0, 0);
    for (int s = 0; s < 2; ++s)
      bisector += cv::Point2d(side[s].a + 0.5, side[s].c - c0) * (1 / lengths[s]);
    bisector *= 1 / std::max(cv::norm(bisector), 1e-9);
    cand.tip_px = f.at(neck + length * bisector.x, c0 + length * bisector.y);
  }
  cand.box_px = ends.box;
}

// Metal pixels of the working frame that are not next to a dark shaft.
cv::Mat metalOutsideShafts(const cv::Mat& work, const cv::Mat& shaft_mask,
                           const ShaftDetectorParams& params) {
  cv::Mat shafts;
  cv::dilate(shaft_mask, shafts, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::Mat metal(work.size(), CV_8UC1);
  for (int y = 0; y < work.rows; ++y) {
    const uchar* in = work.ptr<uchar>(y);
    const uchar* sh = shafts.ptr<uchar>(y);
    uchar* out = metal.ptr<uchar>(y);
    for (int x = 0; x < work.cols; ++x)
      out[x] = !sh[x] && isMetalPixel(in + 3 * x, params) ? 255 : 0;
  }
  return metal;
}

// Where blades enter: through the frame, or from a stub of dark shaft that does (too short to
// be taken for a shaft itself). `labels` are the dark components (`n_labels` of them).
cv::Mat bladeEntry(const cv::Mat& labels, int n_labels, const cv::Mat& frame) {
  std::vector<uchar> at_frame(n_labels, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const uchar* f = frame.ptr<uchar>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (f[x] && l[x] > 0) at_frame[l[x]] = 1;
  }
  cv::Mat entry = cv::Mat::zeros(labels.size(), CV_8UC1);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uchar* e = entry.ptr<uchar>(y);
    for (int x = 0; x < labels.cols; ++x) e[x] = l[x] > 0 && at_frame[l[x]] ? 255 : 0;
  }
  cv::dilate(entry, entry, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  entry |= frame;
  return entry;
}

// The blades among the metal blobs: elongated, cut by `entry` at one end, not the jaws of an
// instrument already `found`; longest first, in full-resolution pixels.
std::vector<Blade> bladesEntering(const cv::Mat& metal, const cv::Mat& entry, double scale,
                                  const std::vector<ToolCandidate>& found,
                                  const ShaftDetectorParams& params) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(metal, labels, stats, centroids, 8, CV_32S);
  const double diagonal = std::hypot(metal.cols, metal.rows);
  std::vector<Blade> blades;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < 6) continue;
    const cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    const BlobAxis axis = blobAxis(labels, i, box);
    // Blades are a few working pixels wide: thinner neutral lines are vessels, creases, glints.
    if (axis.elongation < 3.0 || axis.length < params.min_length_frac * diagonal ||
        axis.width < 1.8 || axis.width > 6.0 * params.min_width_frac * metal.cols)
      continue;
    const BorderContact contact = frameContact(labels, i, box, axis, entry);
    const bool at_a = contact.at_a > 0.1 * contact.total, at_b = contact.at_b > 0.1 * contact.total;
    if (contact.total == 0 || at_a == at_b) continue;
    Blade b;
    b.proximal = toFull(at_a ? axis.end_a : axis.end_b, scale);
    // The far end's pixel centre lies half a (working) pixel inside the blade's extent.
    const cv::Vec2d out = at_a ? axis.dir : -axis.dir;
    b.distal = toFull((at_a ? axis.end_b : axis.end_a) + cv::Point2d(out[0], out[1]) * 0.5, scale);
    b.length = cv::norm(b.distal - b.proximal);
    b.width = axis.width / scale;
    // The jaws of an instrument already found are not another one.
    const bool known = std::any_of(found.begin(), found.end(), [&](const ToolCandidate& c) {
      return cv::norm(c.tip_px - b.distal) < 2.0 * params.jaw_length_diameters * c.width_px;
    });
    if (!known) blades.push_back(b);
  }
  std::sort(blades.begin(), blades.end(),
            [](const Blade& a, const Blade& b) { return a.length > b.length; });
  return blades;
}

// Whether blade `b` is `a`'s partner: entering nearby, its line meets a's outside the view at
// about the same distance from both far ends. If so, `c` gets the closed-jaw tip one blade
// length from that pivot along their bisector.
bool pairBlades(const Blade& a, const Blade& b, const ShaftDetectorParams& params,
                ToolCandidate& c) {
  const cv::Point2d da = a.distal - a.proximal, db = b.distal - b.proximal;
  const double na = cv::norm(da), nb = cv::norm(db);
  const double cross = da.x * db.y - da.y * db.x;
  // At most twice the widest opening between them, and not parallel.
  if (std::abs(cross) < std::sin(2 * std::numbers::pi / 180) * na * nb ||
      da.dot(db) < std::cos(2 * params.max_opening_deg * std::numbers::pi / 180) * na * nb)
    return false;
  const cv::Point2d w = b.proximal - a.proximal;
  const double ta = (w.x * db.y - w.y * db.x) / cross;  // pivot = a.proximal + ta da
  const double tb = (w.x * da.y - w.y * da.x) / cross;  // pivot = b.proximal + tb db
  if (ta > 0.2 || tb > 0.2) return false;  // the blades meet behind where they enter
  const cv::Point2d pivot = a.proximal + ta * da;
  const double la = cv::norm(a.distal - pivot), lb = cv::norm(b.distal - pivot);
  if (la > 1.5 * lb || lb > 1.5 * la || la > 3 * na + 3 * nb) return false;
  cv::Point2d bis = (a.distal - pivot) * (1 / la) + (b.distal - pivot) * (1 / lb);
  bis *= 1 / cv::norm(bis);
  c.tip_px = pivot + bis * ((la + lb) / 2);
  c.jaw_length_px = (la + lb) / 2;
  c.shaft_dir = cv::Vec2d(-bis.x, -bis.y);
  return true;
}

}  // namespace

ShaftDetector::ShaftDetector(ShaftDetectorParams params) : params_(params) {}

void ShaftDetector::markOutside(const cv::Mat& work, int margin) {
  // The darkest level on the image border, if enough of the border is that dark.
  const int level = borderBlackLevel(work, params_.outside_ring_frac);
  outside_ = cv::Mat::zeros(work.size(), CV_8UC1);
  if (level <= params_.outside_max) {
    const int limit = level + params_.outside_margin;
    for (int y = 0; y < work.rows; ++y) {
      const uchar* in = work.ptr<uchar>(y);
      uchar* out = outside_.ptr<uchar>(y);
      for (int x = 0; x < work.cols; ++x)
        out[x] = std::max({in[3 * x], in[3 * x + 1], in[3 * x + 2]}) <= limit ? 255 : 0;
    }
    // Only regions wider than a shaft, running along the border.
    const int k = std::max(5, cvRound(2.5 * params_.min_width_frac * work.cols) | 1);
    cv::morphologyEx(outside_, outside_, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
    keepAlongTheBorder(outside_);
    markLetterbox(work, limit, outside_);
    // A shaft's edge pixels next to the outside blend with it: keep a gap.
    cv::dilate(outside_, outside_, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  }
  // What a shaft enters the view through: the border band and the outside next to it.
  cv::dilate(outside_, frame_,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * margin + 1, 2 * margin + 1)));
  frame_.rowRange(0, margin).setTo(255);
  frame_.rowRange(work.rows - margin, work.rows).setTo(255);
  frame_.colRange(0, margin).setTo(255);
  frame_.colRange(work.cols - margin, work.cols).setTo(255);
}

std::vector<ShaftDetector::Shaft> ShaftDetector::findShafts(const cv::Mat& bgr) {
  const double scale = std::min(1.0, static_cast<double>(params_.work_width_px) / bgr.cols);
  if (scale < 1) areaDownscale(bgr, small_, scale);
  const cv::Mat& work = scale < 1 ? small_ : bgr;
  mask_.create(work.size(), CV_8UC1);
  for (int y = 0; y < work.rows; ++y) {
    const uchar* in = work.ptr<uchar>(y);
    uchar* out = mask_.ptr<uchar>(y);
    for (int x = 0; x < work.cols; ++x)
      out[x] = classify(in + 3 * x, params_).dark ? 255 : 0;
  }
  const int margin = 2;
  markOutside(work, margin);
  mask_.setTo(0, outside_);
  // Close first: a shaft's specular stripe would otherwise split it lengthwise.
  const int k = std::max(3, cvRound(params_.morph_px * work.cols / 320.0) | 1);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
  // Thin dark lines (printed rings, vessels, creases) go before they can join a shaft.
  cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, kernel);
  cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, kernel);
  const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);

  const double diagonal = std::hypot(work.cols, work.rows);
  std::vector<Shaft> shafts;
  for (int i = 1; i < n; ++i) {
    const int area = stats_.at<int>(i, cv::CC_STAT_AREA);
    const double min_width = params_.min_width_frac * work.cols;
    if (area < params_.min_length_frac * diagonal * min_width) continue;
    const cv::Rect box(stats_.at<int>(i, cv::CC_STAT_LEFT), stats_.at<int>(i, cv::CC_STAT_TOP),
                       stats_.at<int>(i, cv::CC_STAT_WIDTH), stats_.at<int>(i, cv::CC_STAT_HEIGHT));
    const BlobAxis axis = blobAxis(labels_, i, box);
    if (axis.elongation < params_.min_elongation || axis.width < min_width ||
        axis.length < params_.min_length_frac * diagonal)
      continue;
    // A shaft is cut by the border (or the outside of the picture) at one end, across its
    // width or, entering at a shallow angle, along a stretch of it near that end; a strip of
    // dark floor or letterbox lies along the border on both sides of its middle.
    const BorderContact contact = frameContact(labels_, i, box, axis, frame_);
    const bool at_a = contact.at_a > 0.1 * contact.total;
    const bool at_b = contact.at_b > 0.1 * contact.total;
    if (contact.total == 0 || at_a == at_b) continue;  // inside the view, or along / through it
    Shaft s;
    const cv::Point2d distal = at_a ? axis.end_b : axis.end_a;
    s.out = at_a ? axis.dir : -axis.dir;
    s.distal_px = toFull(distal, scale);
    s.width_px = axis.width / scale;
    s.length_px = axis.length / scale;
    s.stub = axis.elongation < params_.stub_elongation;
    s.score = std::min(1.0, axis.length / (0.3 * diagonal)) *
              std::min(1.0, axis.elongation / (2 * params_.min_elongation));
    shafts.push_back(s);
  }
  std::sort(shafts.begin(), shafts.end(),
            [](const Shaft& a, const Shaft& b) { return a.score > b.score; });
  return shafts;
}

std::optional<ToolCandidate> ShaftDetector::refineTip(const cv::Mat& bgr, const Shaft& shaft) const {
  AxisFrame f{shaft.distal_px, shaft.out, cv::Vec2d(-shaft.out[1], shaft.out[0])};
  const double w = shaft.width_px;
  const double jaw = params_.jaw_length_diameters * w;
  const double tan_open = std::tan(params_.max_opening_deg * std::numbers::pi / 180);
  const RefineWindow win = refineWindow(f, w, jaw, tan_open, bgr.size());
  const cv::Rect& roi = win.roi;

  // Along-axis profile of dark pixels near the axis: the neck is where the dark shaft ends.
  const AxisProfile profile = profileAlongAxis(bgr, f, win, w, params_);
  double neck = findNeck(profile.dark, profile.total, win.a_lo);
  // Dark to the end of the window (it ran off the image, or along a dark edge): no tip seen.
  if (neck >= win.a_hi - 0.5) return std::nullopt;
  const NeckScale behind = shaftBehindNeck(profile, neck, win.a_lo, w);
  const double width = behind.width;
  double c0 = behind.c0;
  // The centre line behind the neck: the frame is re-centred on it, with the neck at its origin.
  const double back = std::clamp(0.8 * shaft.length_px, 2.5 * w, 6.0 * w);
  if (const auto line = fitCentreLine(bgr, f, neck, w, width, win.a_lo, back, params_);
      line && std::abs(line->q) < 0.2 && std::abs(line->p) < 0.8 * w) {
    cv::Vec2d out = f.out + line->q * f.perp;
    out /= cv::norm(out);
    f = AxisFrame{f.at(neck, line->p), out, cv::Vec2d(-out[1], out[0])};
    neck = 0;
    c0 = 0;
  }
  const double jaw_px = params_.jaw_length_diameters * width;

  // Jaw pixels: grey but not dark, past the neck, inside the opening cone, connected to it.
  cv::Mat jaw_labels;
  const int n = cv::connectedComponents(profile.grey_mask, jaw_labels, 8, CV_32S);
  const std::vector<char> touches_neck = labelsAtNeck(jaw_labels, n, roi, f, neck, width);
  const auto jawCone = [&] {
    return JawCone{jaw_labels, touches_neck, roi, f, neck, c0, width, jaw_px, tan_open};
  };
  // A stub's direction, from a short blob cut by the border, can be ten degrees off: its jaws,
  // longer than it, give the axis.
  if (shaft.stub) {
    if (auto dir = jawAxis(jawCone())) {
      f = AxisFrame{f.at(neck, c0), *dir, cv::Vec2d(-(*dir)[1], (*dir)[0])};
      neck = 0;
      c0 = 0;
    }
  }
  const JawEnds ends = farJawEnds(jawCone());

  ToolCandidate cand;
  cand.shaft_dir = -f.out;
  cand.width_px = width;
  cand.score = shaft.score;
  // No jaws: the tip is where the dark shaft ends.
  if (!ends.side[0].found && !ends.side[1].found) {
    if (shaft.stub) return std::nullopt;  // a dark blob at the border, nothing more
    cand.tip_px = f.at(neck, 0);
    cand.box_px = cv::Rect2d(cand.tip_px - cv::Point2d(width, width), cv::Size2d(2 * width, 2 * width));
    cand.score *= 0.6;
    cand.tip_seen = false;
    return inView(cand.tip_px, bgr.size()) ? std::optional(cand) : std::nullopt;
  }
  placeTipAtJaws(ends, f, neck, c0, cand);
  return inView(cand.tip_px, bgr.size()) ? std::optional(cand) : std::nullopt;
}

// The refining window's area grows with the shaft's width squared; past kMaxRefineWidthPx
// more pixels add nothing a tracker can use (a close-up shaft at 720p is 70 px wide and its
// window covered most of the frame; a wide dark band at the border, all of it).
std::optional<ToolCandidate> ShaftDetector::refineTipAtWidth(const cv::Mat& bgr,
                                                             const Shaft& shaft) {
  int halvings = 0;
  while (shaft.width_px / (1 << halvings) > kMaxRefineWidthPx) ++halvings;
  if (halvings == 0) return refineTip(bgr, shaft);
  const double scale = 1.0 / (1 << halvings);
  if (static_cast<int>(halved_.size()) < halvings) halved_.resize(halvings);
  cv::Mat& image = halved_[halvings - 1];
  if (image.empty()) areaDownscale(bgr, image, scale);
  Shaft scaled = shaft;
  scaled.distal_px = (shaft.distal_px + cv::Point2d(0.5, 0.5)) * scale - cv::Point2d(0.5, 0.5);
  scaled.width_px *= scale;
  scaled.length_px *= scale;
  std::optional<ToolCandidate> c = refineTip(image, scaled);
  if (!c) return c;
  c->tip_px = toFull(c->tip_px, scale);
  c->width_px /= scale;
  c->jaw_length_px /= scale;
  const cv::Point2d corner = toFull(c->box_px.tl(), scale);
  c->box_px = cv::Rect2d(corner, c->box_px.size() / scale);
  return inView(c->tip_px, bgr.size()) ? c : std::nullopt;
}

// Instruments whose shaft has left the view: only the metal jaws show, entering through the
// border. Bright neutral elongated blobs cut by the frame at one end are blades (or closed
// jaws); two blades of one instrument meet at the pivot outside the view, and the closed-jaw
// tip lies one blade length from it along their bisector. One blade alone: its far end.
std::vector<ToolCandidate> ShaftDetector::findLoneJaws(const cv::Mat& bgr,
                                                       const std::vector<ToolCandidate>& found) {
  const double scale = std::min(1.0, static_cast<double>(params_.work_width_px) / bgr.cols);
  const cv::Mat& work = scale < 1 ? small_ : bgr;
  const cv::Mat metal = metalOutsideShafts(work, mask_, params_);
  const cv::Mat entry = bladeEntry(labels_, stats_.rows, frame_);
  const std::vector<Blade> blades = bladesEntering(metal, entry, scale, found, params_);
  std::vector<ToolCandidate> out;
  std::vector<char> used(blades.size(), 0);
  for (size_t i = 0; i < blades.size(); ++i) {
    if (used[i]) continue;
    used[i] = 1;
    const Blade& a = blades[i];
    ToolCandidate c;
    c.tip_px = a.distal;
    cv::Point2d back = a.proximal - a.distal;
    c.shaft_dir = cv::Vec2d(back.x, back.y) / std::max(cv::norm(back), 1e-9);
    c.width_px = 0;  // the shaft is not seen
    c.score = 0.3;
    bool paired = false;
    for (size_t j = i + 1; j < blades.size() && !paired; ++j)
      if (!used[j] && pairBlades(a, blades[j], params_, c)) used[j] = 1, paired = true;
    if (!paired) {
      if (auto pair = findPartnerBlade(bgr, a, params_)) {
        c.tip_px = pair->tip;
        c.shaft_dir = pair->back;
        c.jaw_length_px = cv::norm(pair->tip - pair->pivot);
      } else {
        c.one_blade = true;
        c.thin_blade = a.width < kOneBladeMaxWidth * a.length;
      }
    }
    c.box_px = cv::Rect2d(c.tip_px - cv::Point2d(a.length, a.length) * 0.5,
                          cv::Size2d(a.length, a.length));
    // Two blades of one instrument that did not pair up give one candidate, the longer one's.
    const bool near_better = std::any_of(out.begin(), out.end(), [&](const ToolCandidate& o) {
      return cv::norm(o.tip_px - c.tip_px) < a.length;
    });
    if (inView(c.tip_px, bgr.size()) && !near_better) out.push_back(c);
  }
  return out;
}

std::vector<ToolCandidate> ShaftDetector::detect(const cv::Mat& bgr, const cv::Rect&) {
  CV_Assert(bgr.type() == CV_8UC3);
  std::vector<ToolCandidate> out;
  // Every shaft is refined before the best are kept: one whose jaws are seen ranks above a
  // longer dark bar with nothing beyond its end.
  halved_.clear();
  for (const Shaft& s : findShafts(bgr))
    if (auto c = refineTipAtWidth(bgr, s)) out.push_back(*c);
  if (params_.lone_jaws && static_cast<int>(out.size()) < params_.max_tools)
    for (ToolCandidate& c : findLoneJaws(bgr, out)) out.push_back(std::move(c));
  std::stable_sort(out.begin(), out.end(),
                   [](const ToolCandidate& a, const ToolCandidate& b) { return a.score > b.score; });
  if (static_cast<int>(out.size()) > params_.max_tools) out.resize(params_.max_tools);
  return out;
}

}  // namespace lapar
