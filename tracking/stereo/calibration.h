#pragma once
// Camera calibration from chessboard images (ch. IV's stereo colour-marker set-up): mono
// intrinsics and stereo pairs, written as OpenCV FileStorage YAML, and the loaders that read
// calibrations back: lapar's own files, OpenCV's samples (calibration.cpp's camera files,
// stereo_calib.cpp's intrinsics.yml + extrinsics.yml) and SurgT-style stereo files (M1 D1 M2 D2
// R T, no image size).
//
// Expected usage:
//   ChessboardSpec board{{9, 6}, 25.0};
//   BoardDetection found = detectChessboardPairs(left_files, right_files, board.inner_corners);
//   StereoCalibration calib = calibrateStereo(found, board);   // found.skipped lists the misses
//   writeStereoCalibration("calib.yml", calib);
//   StereoRig rig = loadStereoCalibration("calib.yml");
//
// Lengths are millimetres (the square size's unit); pixel coordinates are OpenCV's. It does NOT
// rectify (tracking/stereo/stereo.h does).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "tracking/scene_state.h"

namespace lapar {

struct ChessboardSpec {
  cv::Size inner_corners;  // corners per row x per column, e.g. 9x6
  double square_mm = 0;
};

// Corners of the board, row by row, sub-pixel refined; nullopt when the board is not found.
// image: 8-bit grey or BGR.
std::optional<std::vector<cv::Point2f>> findChessboard(const cv::Mat& image, cv::Size inner_corners);

// The board's corners in its own plane (z = 0), in mm, in findChessboard's order.
std::vector<cv::Point3f> chessboardPoints(const ChessboardSpec& board);

struct BoardDetection {
  std::vector<std::string> names;                      // image file (pair: left file) per view
  std::vector<std::vector<cv::Point2f>> left, right;    // right empty for mono
  std::vector<std::string> skipped;                     // "file: why" for each image not used
  cv::Size image_size;
};

// Reads each image (media/ffmpeg/image_io.h) and finds the board. Images where it is not found are
// listed in skipped. Throws lapar::Error when an image cannot be read or its size differs from
// the first one's.
BoardDetection detectChessboards(const std::vector<std::filesystem::path>& images,
                                 cv::Size inner_corners);
// Pairs left[i] with right[i]; a pair is used only when both views show the board.
// Throws lapar::UsageError when the lists differ in length.
BoardDetection detectChessboardPairs(const std::vector<std::filesystem::path>& left,
                                     const std::vector<std::filesystem::path>& right,
                                     cv::Size inner_corners);

struct MonoCalibration {
  CameraIntrinsics camera;
  double rms_px = 0;                  // reprojection RMS over every corner
  std::vector<double> view_rms_px;    // per view, in BoardDetection order
  int views = 0;
};

struct StereoRig {
  CameraIntrinsics left, right;
  cv::Matx33d R = cv::Matx33d::eye();  // left camera frame -> right: x_r = R x_l + T
  cv::Vec3d T;                         // mm
  double baselineMm() const { return cv::norm(T); }
};

struct StereoCalibration {
  StereoRig rig;
  cv::Matx33d E, F;
  double rms_px = 0;  // stereoCalibrate's RMS over both views
  MonoCalibration left, right;  // each camera alone, before the joint refinement
};

// Square pixels and no k3 (OpenCV's calibration.cpp with -a=1 does the same): a dozen views of
// a small board cannot separate k3 from k1/k2. Throws lapar::Error with fewer than 3 views.
MonoCalibration calibrateMono(const BoardDetection& found, const ChessboardSpec& board);
// Each camera alone first, then stereoCalibrate refines both with R and T.
StereoCalibration calibrateStereo(const BoardDetection& found, const ChessboardSpec& board);

// FileStorage YAML (XML when the name ends in .xml). Mono: camera_matrix,
// distortion_coefficients, image_width, image_height, rms, ...; stereo: M1 D1 M2 D2 R T E F
// R1 R2 P1 P2 Q (rectification with alpha 0), image_width, image_height, rms, baseline_mm.
void writeMonoCalibration(const std::filesystem::path& path, const MonoCalibration& calib,
                          const ChessboardSpec& board);
void writeStereoCalibration(const std::filesystem::path& path, const StereoCalibration& calib,
                            const ChessboardSpec& board);

// One camera: camera_matrix + distortion_coefficients, or a stereo file's left camera (M1, D1).
// width/height are 0 when the file does not say. Throws lapar::Error naming file, line and key.
CameraIntrinsics loadCameraCalibration(const std::filesystem::path& path);
// M1 D1 M2 D2 R T from one file, or intrinsics (M1 D1 M2 D2) from the first and R T from
// extrinsics (OpenCV's stereo_calib.cpp writes two files). Throws lapar::Error.
StereoRig loadStereoCalibration(const std::filesystem::path& path,
                                const std::optional<std::filesystem::path>& extrinsics = {});
// The same camera for its images resized to `size` (a tracking view): focal lengths and
// principal point scaled about pixel centres, as resizing samples; the distortion is in
// normalised coordinates and stays. Needs the camera's own width and height.
CameraIntrinsics scaledIntrinsics(const CameraIntrinsics& camera, cv::Size size);
// True when the file holds a stereo rig (M1 and M2 and R, or M1 and M2 with an extrinsics file).
bool isStereoCalibration(const std::filesystem::path& path);

}  // namespace lapar
