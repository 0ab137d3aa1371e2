#include "tracking/stereo/stereo.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "media/message_text.h"

namespace lapar {
namespace {


cv::Mat points(const std::vector<cv::Point2d>& p) { return cv::Mat(p, true).reshape(2, 1); }

std::vector<cv::Point2d> undistort(const std::vector<cv::Point2d>& raw, const CameraIntrinsics& cam,
                                   const cv::Matx33d& r = cv::Matx33d::eye(),
                                   const cv::Mat& p = cv::Mat()) {
  if (raw.empty()) return {};
  std::vector<cv::Point2d> out;
  cv::undistortPoints(points(raw), out, cv::Mat(cam.camera_matrix), cam.distortion, cv::Mat(r), p);
  return out;
}

std::vector<cv::Point3d> triangulateWith(const cv::Matx34d& p1, const cv::Matx34d& p2,
                                         const std::vector<cv::Point2d>& a,
                                         const std::vector<cv::Point2d>& b) {
  if (a.empty()) return {};
  cv::Mat h;
  cv::triangulatePoints(p1, p2, points(a), points(b), h);
  h.convertTo(h, CV_64F);
  std::vector<cv::Point3d> out;
  for (int i = 0; i < h.cols; ++i) {
    const double w = h.at<double>(3, i);
    out.emplace_back(h.at<double>(0, i) / w, h.at<double>(1, i) / w, h.at<double>(2, i) / w);
  }
  return out;
}

void checkSameLength(size_t a, size_t b) {
  if (a != b)
    throw Error("triangulation needs one right-view point per left-view point: got " +
                std::to_string(a) + " left and " + std::to_string(b) + " right");
}

cv::Size checkedSize(const CameraIntrinsics& cam, cv::Size image_size) {
  if (image_size.empty()) image_size = {cam.width, cam.height};
  if (image_size.empty())
    throw Error("rectification needs the image size: the calibration does not give it");
  if (cam.width > 0 && (cam.width != image_size.width || cam.height != image_size.height))
    throw Error("the calibration is for " + sizeText({cam.width, cam.height}) +
                " images but the frames are " + sizeText(image_size) +
                "; calibrate at the video's resolution");
  return image_size;
}

}  // namespace

Rectification computeRectification(const StereoRig& rig, cv::Size image_size, double alpha) {
  Rectification r;
  r.rig = rig;
  r.image_size = checkedSize(rig.left, image_size);
  const cv::Mat k1(rig.left.camera_matrix), k2(rig.right.camera_matrix);
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(k1, rig.left.distortion, k2, rig.right.distortion, r.image_size,
                    cv::Mat(rig.R), cv::Mat(rig.T), r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY,
                    alpha, r.image_size, &r.valid_left, &r.valid_right);
  r.R1 = cv::Matx33d(r1);
  r.R2 = cv::Matx33d(r2);
  r.P1 = cv::Matx34d(p1);
  r.P2 = cv::Matx34d(p2);
  r.Q = cv::Matx44d(q);
  cv::initUndistortRectifyMap(k1, rig.left.distortion, r1, p1, r.image_size, CV_16SC2,
                              r.left_map1, r.left_map2);
  cv::initUndistortRectifyMap(k2, rig.right.distortion, r2, p2, r.image_size, CV_16SC2,
                              r.right_map1, r.right_map2);
  return r;
}

void Rectification::remap(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
                          cv::Mat& right_out) const {
  if (left.size() != image_size || right.size() != image_size)
    throw Error("rectification is for " + sizeText(image_size) + " views, got " +
                sizeText(left.size()) + " and " + sizeText(right.size()));
  cv::remap(left, left_out, left_map1, left_map2, cv::INTER_LINEAR);
  cv::remap(right, right_out, right_map1, right_map2, cv::INTER_LINEAR);
}

std::vector<cv::Point2d> Rectification::rectifyLeft(const std::vector<cv::Point2d>& raw) const {
  return undistort(raw, rig.left, R1, cv::Mat(P1));
}

std::vector<cv::Point2d> Rectification::rectifyRight(const std::vector<cv::Point2d>& raw) const {
  return undistort(raw, rig.right, R2, cv::Mat(P2));
}

cv::Point2d Rectification::unrectifyRight(cv::Point2d r) const {
  // The ray in the rectified right camera, rotated back into the right camera, projected.
  const cv::Vec3d ray = R2.t() * cv::Vec3d((r.x - P2(0, 2)) / P2(0, 0), (r.y - P2(1, 2)) / P2(1, 1), 1);
  std::vector<cv::Point2d> out;
  cv::projectPoints(std::vector<cv::Point3d>{cv::Point3d(ray)}, cv::Vec3d(), cv::Vec3d(),
                    cv::Mat(rig.right.camera_matrix), rig.right.distortion, out);
  return out.front();
}

namespace {

// Rows y0..y0+rows of one rectified view, grey, remapped from the raw image.
cv::Mat rectifiedBand(const cv::Mat& raw, const cv::Mat& map1, const cv::Mat& map2, int y0,
                      int rows) {
  cv::Mat band, grey;
  cv::remap(raw, band, map1.rowRange(y0, y0 + rows), map2.rowRange(y0, y0 + rows),
            cv::INTER_LINEAR);
  if (band.channels() == 1) return band;
  cv::cvtColor(band, grey, band.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

// Vertex of the parabola through the peak and its neighbours (-0.5..0.5).
double parabolaOffset(const cv::Mat& scores, int i) {
  if (i <= 0 || i + 1 >= scores.cols) return 0;
  const float a = scores.at<float>(0, i - 1), b = scores.at<float>(0, i), c = scores.at<float>(0, i + 1);
  const double denom = a - 2 * b + c;
  return denom < 0 ? std::clamp(0.5 * (a - c) / denom, -0.5, 0.5) : 0.0;
}

}  // namespace

std::optional<cv::Point2d> matchAlongRow(const Rectification& rect, const cv::Mat& left_raw,
                                         const cv::Mat& right_raw, cv::Point2d left_px,
                                         const RowMatchSettings& s) {
  const cv::Point2d l = rect.rectifyLeft({left_px}).front();
  const int patch = s.patch_px | 1, half = patch / 2;
  const int lx = cvRound(l.x), y0 = cvRound(l.y) - half;
  const cv::Size size = rect.image_size;
  if (y0 < 0 || y0 + patch > size.height || lx - half < 0 || lx + half >= size.width)
    return std::nullopt;
  const cv::Mat lb = rectifiedBand(left_raw, rect.left_map1, rect.left_map2, y0, patch);
  const cv::Mat rb = rectifiedBand(right_raw, rect.right_map1, rect.right_map2, y0, patch);
  const cv::Mat templ = lb.colRange(lx - half, lx + half + 1);
  cv::Scalar mean, sd;
  cv::meanStdDev(templ, mean, sd);
  if (sd[0] < 2.0) return std::nullopt;  // flat: any position matches
  // Patch centres from lx - max_d to lx - min_d, clipped to the image.
  const int c0 = std::max(half, static_cast<int>(std::floor(lx - s.max_disparity_px)));
  const int c1 = std::min(size.width - 1 - half, static_cast<int>(std::ceil(lx - s.min_disparity_px)));
  if (c1 <= c0) return std::nullopt;
  cv::Mat scores;
  cv::matchTemplate(rb.colRange(c0 - half, c1 + half + 1), templ, scores, cv::TM_CCOEFF_NORMED);
  double best = 0;
  cv::Point at;
  cv::minMaxLoc(scores, nullptr, &best, nullptr, &at);
  if (best < s.min_score) return std::nullopt;
  const double xr = c0 + at.x + parabolaOffset(scores, at.x) + (l.x - lx);
  return rect.unrectifyRight({xr, l.y});
}

std::vector<cv::Point3d> triangulate(const StereoRig& rig, const std::vector<cv::Point2d>& left_px,
                                     const std::vector<cv::Point2d>& right_px) {
  checkSameLength(left_px.size(), right_px.size());
  // Normalised coordinates: the projections are then [I|0] and [R|T].
  const cv::Matx34d p1 = cv::Matx34d::eye();
  cv::Matx34d p2;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p2(r, c) = rig.R(r, c);
    p2(r, 3) = rig.T[r];
  }
  return triangulateWith(p1, p2, undistort(left_px, rig.left), undistort(right_px, rig.right));
}

std::vector<cv::Point3d> triangulateRectified(const Rectification& rect,
                                              const std::vector<cv::Point2d>& left_px,
                                              const std::vector<cv::Point2d>& right_px) {
  checkSameLength(left_px.size(), right_px.size());
  std::vector<cv::Point3d> out = triangulateWith(rect.P1, rect.P2, left_px, right_px);
  // The rectified left frame is the camera's rotated by R1: undo it.
  const cv::Matx33d back = rect.R1.t();
  for (auto& p : out) p = cv::Point3d(back * cv::Vec3d(p));
  return out;
}

std::optional<double> depthFromWidthMm(double focal_px, double width_mm, double width_px) {
  if (!(width_px > 0) || !(width_mm > 0) || !(focal_px > 0)) return std::nullopt;
  return focal_px * width_mm / width_px;
}

cv::Point3d backProject(const CameraIntrinsics& camera, cv::Point2d raw_px, double depth_mm) {
  const cv::Point2d n = undistort({raw_px}, camera).front();
  return {n.x * depth_mm, n.y * depth_mm, depth_mm};
}

TipLocator::TipLocator(const StereoRig& rig, cv::Size image_size, Settings settings)
    : left_(rig.left), rect_(computeRectification(rig, image_size)), settings_(settings) {}

TipLocator::TipLocator(const CameraIntrinsics& camera, Settings settings)
    : left_(camera), settings_(settings) {}

TipLocator TipLocator::load(const std::filesystem::path& calibration, cv::Size image_size,
                            Settings settings) {
  if (isStereoCalibration(calibration))
    return TipLocator(loadStereoCalibration(calibration), image_size, settings);
  return TipLocator(loadCameraCalibration(calibration), settings);
}

std::optional<cv::Point2d> TipLocator::matchRight(const cv::Mat& left_raw, const cv::Mat& right_raw,
                                                  cv::Point2d left_px,
                                                  const RowMatchSettings& settings) const {
  if (!rect_) return std::nullopt;
  return matchAlongRow(*rect_, left_raw, right_raw, left_px, settings);
}

bool TipLocator::plausible(const cv::Point3d& p) const {
  return std::isfinite(p.x) && std::isfinite(p.y) && p.z >= settings_.min_depth_mm &&
         p.z <= settings_.max_depth_mm;
}

std::optional<cv::Point3d> TipLocator::locate(const TipObservation& tip) const {
  if (rect_ && tip.right_px) {
    const cv::Point2d l = rect_->rectifyLeft({tip.left_px}).front();
    const cv::Point2d r = rect_->rectifyRight({*tip.right_px}).front();
    if (std::abs(l.y - r.y) <= settings_.max_row_error_px) {
      const cv::Point3d p = triangulateRectified(*rect_, {l}, {r}).front();
      if (plausible(p)) return p;
    }
  }
  if (!tip.marker_width_px) return std::nullopt;
  const auto own = settings_.marker_width_mm_by_tool.find(tip.tool);
  const double width_mm =
      own != settings_.marker_width_mm_by_tool.end() ? own->second : settings_.marker_width_mm;
  const auto z = depthFromWidthMm(left_.camera_matrix(0, 0), width_mm, *tip.marker_width_px);
  if (!z) return std::nullopt;
  const cv::Point3d p = backProject(left_, tip.left_px, *z);
  return plausible(p) ? std::optional(p) : std::nullopt;
}

}  // namespace lapar
