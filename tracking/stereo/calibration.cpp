#include "tracking/stereo/calibration.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/message_text.h"
#include "tracking/stereo/stereo.h"
#include "tracking/storage_file.h"

namespace lapar {
namespace {

constexpr int kMonoFlags = cv::CALIB_FIX_ASPECT_RATIO | cv::CALIB_FIX_K3;


cv::Mat grey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat g;
  cv::cvtColor(image, g, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

// Half the refinement window: 11 px as OpenCV's samples, but under half a square so that a
// small board's corners are not pulled towards their neighbours.
cv::Size subPixWindow(const std::vector<cv::Point2f>& corners, cv::Size inner) {
  double spacing = 1e9;
  for (int r = 0; r < inner.height; ++r)
    for (int c = 0; c + 1 < inner.width; ++c) {
      const int i = r * inner.width + c;
      spacing = std::min(spacing, static_cast<double>(cv::norm(corners[i + 1] - corners[i])));
    }
  const int half = std::clamp(static_cast<int>(spacing * 0.4), 2, 11);
  return {half, half};
}

std::optional<std::vector<cv::Point2f>> findAtScale(const cv::Mat& g, cv::Size inner, int scale) {
  cv::Mat img = g;
  if (scale > 1) cv::resize(g, img, cv::Size(), scale, scale, cv::INTER_LINEAR_EXACT);
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(img, inner, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return std::nullopt;
  for (auto& p : corners) p *= 1.0f / static_cast<float>(scale);
  return corners;
}

std::vector<std::vector<cv::Point3f>> objectPoints(const ChessboardSpec& board, size_t views) {
  return std::vector<std::vector<cv::Point3f>>(views, chessboardPoints(board));
}

void checkViews(const BoardDetection& found, const ChessboardSpec& board) {
  if (board.inner_corners.width < 2 || board.inner_corners.height < 2 || !(board.square_mm > 0))
    throw UsageError("the board needs at least 2x2 inner corners and a square size above 0 mm");
  if (found.left.size() < 3)
    throw Error("calibration needs the board in at least 3 images, found it in " +
                std::to_string(found.left.size()));
}

CameraIntrinsics intrinsics(const cv::Mat& k, const cv::Mat& d, cv::Size size) {
  CameraIntrinsics c;
  c.camera_matrix = cv::Matx33d(k);
  c.distortion.assign(d.begin<double>(), d.end<double>());
  c.width = size.width;
  c.height = size.height;
  return c;
}

std::vector<double> viewErrors(const std::vector<std::vector<cv::Point3f>>& object,
                               const std::vector<std::vector<cv::Point2f>>& image,
                               const CameraIntrinsics& cam, const std::vector<cv::Mat>& rvecs,
                               const std::vector<cv::Mat>& tvecs) {
  std::vector<double> out;
  for (size_t i = 0; i < object.size(); ++i) {
    std::vector<cv::Point2f> projected;
    cv::projectPoints(object[i], rvecs[i], tvecs[i], cv::Mat(cam.camera_matrix), cam.distortion,
                      projected);
    const double err = cv::norm(image[i], projected, cv::NORM_L2);
    out.push_back(std::sqrt(err * err / static_cast<double>(projected.size())));
  }
  return out;
}

MonoCalibration calibrateOne(const std::vector<std::vector<cv::Point2f>>& corners, cv::Size size,
                             const ChessboardSpec& board) {
  const auto object = objectPoints(board, corners.size());
  cv::Mat k = cv::initCameraMatrix2D(object, corners, size, 1.0), d;
  std::vector<cv::Mat> rvecs, tvecs;
  MonoCalibration out;
  out.rms_px = cv::calibrateCamera(object, corners, size, k, d, rvecs, tvecs,
                                   kMonoFlags | cv::CALIB_USE_INTRINSIC_GUESS);
  out.camera = intrinsics(k, d, size);
  out.view_rms_px = viewErrors(object, corners, out.camera, rvecs, tvecs);
  out.views = static_cast<int>(corners.size());
  return out;
}

// ---- loading ----

void checkCameraMatrix(const StorageReader& in, const std::string& key, const cv::Matx33d& k) {
  if (!(k(0, 0) > 0) || !(k(1, 1) > 0) || k(1, 0) != 0 || k(2, 0) != 0 || k(2, 1) != 0 ||
      std::abs(k(2, 2) - 1) > 1e-9)
    in.fail(key, "expected a camera matrix [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
}

std::vector<double> distortion(const StorageReader& in, const std::string& key) {
  if (!in.has(key)) return {};  // an ideal lens; OpenCV treats an empty vector so
  std::vector<double> d = in.vector(key, 4, 14);
  const size_t n = d.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    in.fail(key, "expected 4, 5, 8, 12 or 14 distortion coefficients (OpenCV's models), got " +
                     std::to_string(n));
  return d;
}

CameraIntrinsics camera(const StorageReader& in, const std::string& k_key, const std::string& d_key) {
  CameraIntrinsics c;
  c.camera_matrix = in.matx33(k_key);
  checkCameraMatrix(in, k_key, c.camera_matrix);
  c.distortion = distortion(in, d_key);
  if (in.has("image_width") || in.has("image_height")) {
    c.width = in.integer("image_width", 1, 100000);
    c.height = in.integer("image_height", 1, 100000);
  }
  return c;
}

void readExtrinsics(const StorageReader& in, StereoRig& rig) {
  rig.R = in.matx33("R");
  const cv::Matx33d should_be_eye = rig.R * rig.R.t();
  if (cv::norm(should_be_eye - cv::Matx33d::eye()) > 1e-3 || cv::determinant(rig.R) < 0)
    in.fail("R", "expected a rotation matrix (orthonormal, determinant 1)");
  const std::vector<double> t = in.vector("T", 3, 3);
  rig.T = {t[0], t[1], t[2]};
  if (rig.baselineMm() <= 0) in.fail("T", "expected a non-zero translation between the cameras");
}

}  // namespace

std::optional<std::vector<cv::Point2f>> findChessboard(const cv::Mat& image, cv::Size inner) {
  const cv::Mat g = grey(image);
  // As OpenCV's stereo_calib.cpp: a small board in a small image is sometimes found only 2x up.
  auto corners = findAtScale(g, inner, 1);
  if (!corners) corners = findAtScale(g, inner, 2);
  if (!corners) return std::nullopt;
  cv::cornerSubPix(g, *corners, subPixWindow(*corners, inner), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
  return corners;
}

std::vector<cv::Point3f> chessboardPoints(const ChessboardSpec& board) {
  std::vector<cv::Point3f> points;
  for (int r = 0; r < board.inner_corners.height; ++r)
    for (int c = 0; c < board.inner_corners.width; ++c)
      points.emplace_back(static_cast<float>(c * board.square_mm),
                          static_cast<float>(r * board.square_mm), 0.0f);
  return points;
}

namespace {

// Reads one image, checking its size against the first one's.
cv::Mat readBoardImage(const std::filesystem::path& path, cv::Size& size) {
  cv::Mat image = grey(readImage(path));
  if (size.empty()) size = image.size();
  if (image.size() != size)
    throw Error(path.string() + ": image is " + sizeText(image.size()) +
                ", the first calibration image is " + sizeText(size) +
                "; every image must come from the same camera at the same resolution");
  return image;
}

std::string notFound(const std::filesystem::path& path, cv::Size inner) {
  return path.string() + ": no " + sizeText(inner) + " chessboard (inner corners) found";
}

}  // namespace

BoardDetection detectChessboards(const std::vector<std::filesystem::path>& images, cv::Size inner) {
  BoardDetection out;
  for (const auto& path : images) {
    const cv::Mat image = readBoardImage(path, out.image_size);
    if (auto corners = findChessboard(image, inner)) {
      out.names.push_back(path.string());
      out.left.push_back(std::move(*corners));
    } else {
      out.skipped.push_back(notFound(path, inner));
    }
  }
  return out;
}

BoardDetection detectChessboardPairs(const std::vector<std::filesystem::path>& left,
                                     const std::vector<std::filesystem::path>& right,
                                     cv::Size inner) {
  if (left.size() != right.size())
    throw UsageError("stereo calibration pairs images by order: " + std::to_string(left.size()) +
                     " left images but " + std::to_string(right.size()) + " right images");
  BoardDetection out;
  for (size_t i = 0; i < left.size(); ++i) {
    auto l = findChessboard(readBoardImage(left[i], out.image_size), inner);
    auto r = findChessboard(readBoardImage(right[i], out.image_size), inner);
    if (l && r) {
      out.names.push_back(left[i].string());
      out.left.push_back(std::move(*l));
      out.right.push_back(std::move(*r));
      continue;
    }
    if (!l) out.skipped.push_back(notFound(left[i], inner) + " (pair skipped)");
    if (!r) out.skipped.push_back(notFound(right[i], inner) + " (pair skipped)");
  }
  return out;
}

MonoCalibration calibrateMono(const BoardDetection& found, const ChessboardSpec& board) {
  checkViews(found, board);
  return calibrateOne(found.left, found.image_size, board);
}

StereoCalibration calibrateStereo(const BoardDetection& found, const ChessboardSpec& board) {
  checkViews(found, board);
  if (found.right.size() != found.left.size())
    throw Error("stereo calibration needs the board in both views of each pair");
  StereoCalibration out;
  out.left = calibrateOne(found.left, found.image_size, board);
  out.right = calibrateOne(found.right, found.image_size, board);
  cv::Mat k1(out.left.camera.camera_matrix), d1(out.left.camera.distortion, true);
  cv::Mat k2(out.right.camera.camera_matrix), d2(out.right.camera.distortion, true);
  cv::Mat r, t, e, f;
  out.rms_px = cv::stereoCalibrate(
      objectPoints(board, found.left.size()), found.left, found.right, k1, d1, k2, d2,
      found.image_size, r, t, e, f, kMonoFlags | cv::CALIB_USE_INTRINSIC_GUESS,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-6));
  out.rig.left = intrinsics(k1, d1, found.image_size);
  out.rig.right = intrinsics(k2, d2, found.image_size);
  out.rig.R = cv::Matx33d(r);
  out.rig.T = cv::Vec3d(t);
  out.E = cv::Matx33d(e);
  out.F = cv::Matx33d(f);
  return out;
}

namespace {

void writeBoard(cv::FileStorage& fs, const ChessboardSpec& board, cv::Size size) {
  fs << "image_width" << size.width << "image_height" << size.height;
  fs << "board_width" << board.inner_corners.width << "board_height" << board.inner_corners.height;
  fs << "square_size_mm" << board.square_mm;
}

}  // namespace

void writeMonoCalibration(const std::filesystem::path& path, const MonoCalibration& calib,
                          const ChessboardSpec& board) {
  cv::FileStorage fs = openStorageForWriting(path);
  writeBoard(fs, board, {calib.camera.width, calib.camera.height});
  fs << "views" << calib.views;
  fs << "camera_matrix" << cv::Mat(calib.camera.camera_matrix);
  fs << "distortion_coefficients" << cv::Mat(calib.camera.distortion).reshape(1, 1);
  fs << "rms" << calib.rms_px;
  fs << "per_view_reprojection_errors" << cv::Mat(calib.view_rms_px);
}

void writeStereoCalibration(const std::filesystem::path& path, const StereoCalibration& calib,
                            const ChessboardSpec& board) {
  const StereoRig& rig = calib.rig;
  const Rectification rect =
      computeRectification(rig, {rig.left.width, rig.left.height}, 0.0);
  cv::FileStorage fs = openStorageForWriting(path);
  writeBoard(fs, board, rect.image_size);
  fs << "views" << calib.left.views;
  fs << "M1" << cv::Mat(rig.left.camera_matrix) << "D1"
     << cv::Mat(rig.left.distortion).reshape(1, 1);
  fs << "M2" << cv::Mat(rig.right.camera_matrix) << "D2"
     << cv::Mat(rig.right.distortion).reshape(1, 1);
  fs << "R" << cv::Mat(rig.R) << "T" << cv::Mat(rig.T) << "E" << cv::Mat(calib.E) << "F"
     << cv::Mat(calib.F);
  fs << "R1" << cv::Mat(rect.R1) << "R2" << cv::Mat(rect.R2) << "P1" << cv::Mat(rect.P1) << "P2"
     << cv::Mat(rect.P2) << "Q" << cv::Mat(rect.Q);
  fs << "rms" << calib.rms_px << "left_rms" << calib.left.rms_px << "right_rms"
     << calib.right.rms_px << "baseline_mm" << rig.baselineMm();
}

CameraIntrinsics loadCameraCalibration(const std::filesystem::path& path) {
  StorageReader in(path, "a camera calibration (camera_matrix, or a stereo file's M1)");
  if (!in.has("camera_matrix") && in.has("M1")) return camera(in, "M1", "D1");
  return camera(in, "camera_matrix", "distortion_coefficients");
}

StereoRig loadStereoCalibration(const std::filesystem::path& path,
                                const std::optional<std::filesystem::path>& extrinsics) {
  StorageReader in(path, "a stereo calibration (M1 D1 M2 D2 R T)");
  StereoRig rig;
  rig.left = camera(in, "M1", "D1");
  rig.right = camera(in, "M2", "D2");
  if (extrinsics && !in.has("R")) {
    StorageReader ex(*extrinsics, "stereo extrinsics (R T)");
    readExtrinsics(ex, rig);
  } else {
    if (!in.has("R") && !extrinsics)
      in.fail("R", "missing; expected a 3x3 rotation between the cameras (for OpenCV's "
                   "intrinsics.yml, give its extrinsics.yml too)");
    readExtrinsics(in, rig);
  }
  return rig;
}

CameraIntrinsics scaledIntrinsics(const CameraIntrinsics& camera, cv::Size size) {
  if (camera.width <= 0 || camera.height <= 0)
    throw Error("scaledIntrinsics: the camera's image size is not known");
  const double sx = static_cast<double>(size.width) / camera.width;
  const double sy = static_cast<double>(size.height) / camera.height;
  const cv::Matx33d to_view(sx, 0, 0.5 * (sx - 1), 0, sy, 0.5 * (sy - 1), 0, 0, 1);
  CameraIntrinsics out = camera;
  out.camera_matrix = to_view * camera.camera_matrix;
  out.width = size.width;
  out.height = size.height;
  return out;
}

bool isStereoCalibration(const std::filesystem::path& path) {
  StorageReader in(path, "a camera or stereo calibration");
  return in.has("M1") && in.has("M2") && in.has("R");
}

}  // namespace lapar
