// Calibration on Debian opencv-doc's chessboards (left01..14, right01..14; 10 is missing there)
// against OpenCV's own results shipped beside them, and clear errors for bad calibration files.
//
// References (/usr/share/doc/opencv-doc/examples/data): left_intrinsics.yml is calibration.cpp's
// mono result on the 13 left images (fixed aspect ratio, k3 fixed, RMS 0.39 px);
// intrinsics.yml is stereo_calib.cpp's M1 D1 M2 D2 (stereo_calib.xml there is only its image
// list, and no extrinsics.yml ships: the baseline is checked against stereo_calib.cpp's own
// procedure on the same corners).
#include "tracking/stereo/calibration.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "media/error.h"
#include "tests/support/suite_fixture.h"
#include "tests/support/test_support.h"
#include "tracking/storage_file.h"

namespace lapar {
namespace {

const ChessboardSpec kBoard{{9, 6}, 25.0};

std::vector<std::filesystem::path> sampleImages(const std::string& side) {
  std::vector<std::filesystem::path> out;
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%s%02d.jpg", side.c_str(), i);
    const auto path = test::opencvSampleDir() / name;
    if (std::filesystem::exists(path)) out.push_back(path);
  }
  return out;
}

// OpenCV's reference values, read with FileStorage directly (not through the code under test).
cv::Matx33d referenceMatrix(const std::string& file, const std::string& key) {
  cv::FileStorage fs((test::opencvSampleDir() / file).string(), cv::FileStorage::READ);
  cv::Mat m;
  fs[key] >> m;
  return cv::Matx33d(m);
}

class OpencvChessboards : public test::SuiteFixture<OpencvChessboards> {
 public:
  static void SetUpSuite() {
    dir_ = test::suiteScratchDir("calibration");
    // A picture of the same size with no board in it, to be listed and skipped.
    cv::Mat other = cv::imread((test::opencvSampleDir() / "baboon.jpg").string());
    test::require(!other.empty(), "no baboon.jpg in " + test::opencvSampleDir().string());
    cv::resize(other, other, {640, 480});
    cv::imwrite((dir_ / "no_board.jpg").string(), other);
    auto left = sampleImages("left"), right = sampleImages("right");
    test::require(
        left.size() == 13 && right.size() == 13,
        "expected opencv-doc's 13 + 13 chessboards in " + test::opencvSampleDir().string());
    mono_found_ = new BoardDetection(detectChessboards(
        [&] { auto l = left; l.push_back(dir_ / "no_board.jpg"); return l; }(),
        kBoard.inner_corners));
    left.push_back(dir_ / "no_board.jpg");
    right.push_back(right.front());
    stereo_found_ = new BoardDetection(detectChessboardPairs(left, right, kBoard.inner_corners));
    mono_ = new MonoCalibration(calibrateMono(*mono_found_, kBoard));
    stereo_ = new StereoCalibration(calibrateStereo(*stereo_found_, kBoard));
  }
  static void TearDownTestSuite() {
    delete mono_found_;
    delete stereo_found_;
    delete mono_;
    delete stereo_;
  }
  static std::filesystem::path dir_;
  static BoardDetection* mono_found_;
  static BoardDetection* stereo_found_;
  static MonoCalibration* mono_;
  static StereoCalibration* stereo_;
};
std::filesystem::path OpencvChessboards::dir_;
BoardDetection* OpencvChessboards::mono_found_ = nullptr;
BoardDetection* OpencvChessboards::stereo_found_ = nullptr;
MonoCalibration* OpencvChessboards::mono_ = nullptr;
StereoCalibration* OpencvChessboards::stereo_ = nullptr;

TEST_F(OpencvChessboards, FindsTheBoardInEverySampleAndSkipsThePictureWithout) {
  EXPECT_EQ(mono_found_->left.size(), 13u);
  ASSERT_EQ(mono_found_->skipped.size(), 1u);
  EXPECT_NE(mono_found_->skipped[0].find("no_board.jpg: no 9x6 chessboard"), std::string::npos)
      << mono_found_->skipped[0];
  EXPECT_EQ(stereo_found_->left.size(), 13u);
  ASSERT_EQ(stereo_found_->skipped.size(), 1u);
  EXPECT_NE(stereo_found_->skipped[0].find("(pair skipped)"), std::string::npos);
  EXPECT_EQ(mono_found_->image_size, cv::Size(640, 480));
  for (const auto& corners : mono_found_->left) EXPECT_EQ(corners.size(), 54u);
}

// Tolerances. Focal length 1 %: 13 views of a 9x6 board pin it to ~0.1 %, and OpenCV's own two
// results here (mono vs stereo) differ by 0.2 %. Principal point against the same method
// (calibration.cpp, fixed aspect): 3 px, about 4.5 standard deviations (calibrateCamera's
// stdDeviationsIntrinsics: 0.65 px for cx, cy here).
TEST_F(OpencvChessboards, MonoAgreesWithOpencvCalibrationSample) {
  const cv::Matx33d ref = referenceMatrix("left_intrinsics.yml", "camera_matrix");
  const cv::Matx33d& k = mono_->camera.camera_matrix;
  EXPECT_NEAR(k(0, 0) / ref(0, 0), 1.0, 0.01) << k;
  EXPECT_NEAR(k(1, 1) / ref(1, 1), 1.0, 0.01) << k;
  EXPECT_NEAR(k(0, 2), ref(0, 2), 3.0) << k;
  EXPECT_NEAR(k(1, 2), ref(1, 2), 3.0) << k;
  // calibration.cpp reached 0.39 px on the same corners.
  EXPECT_LT(mono_->rms_px, 0.5);
  EXPECT_EQ(mono_->view_rms_px.size(), 13u);
}

// Principal point against intrinsics.yml: 10 px. Its model (no tangential distortion, one focal
// length forced on both cameras) fits these corners at 1.8 px RMS against lapar's 0.25 px, and
// differs from OpenCV's own mono result for the left camera by 6.6 px in cx; rerunning
// stereo_calib.cpp's procedure on the same corners moves the right cx by 20 px. The principal
// point is the poorly determined parameter of this data set.
TEST_F(OpencvChessboards, StereoIntrinsicsAgreeWithOpencvStereoCalibSample) {
  for (const auto& [key, cam] : {std::pair{"M1", stereo_->rig.left}, {"M2", stereo_->rig.right}}) {
    const cv::Matx33d ref = referenceMatrix("intrinsics.yml", key);
    const cv::Matx33d& k = cam.camera_matrix;
    EXPECT_NEAR(k(0, 0) / ref(0, 0), 1.0, 0.01) << key << k;
    EXPECT_NEAR(k(1, 1) / ref(1, 1), 1.0, 0.01) << key << k;
    EXPECT_NEAR(k(0, 2), ref(0, 2), 10.0) << key << k;
    EXPECT_NEAR(k(1, 2), ref(1, 2), 10.0) << key << k;
  }
  EXPECT_LT(stereo_->rms_px, 0.6);
}

// No extrinsics ship with the samples, so the reference baseline is OpenCV's stereo_calib.cpp
// procedure itself (Debian 4.6's flags, initCameraMatrix2D start) run on the same corners. Its
// baseline hardly depends on the lens model (83.35..83.49 mm over the sample's flag variants),
// so within 1 %.
TEST_F(OpencvChessboards, BaselineAgreesWithOpencvStereoCalibProcedure) {
  const std::vector<std::vector<cv::Point3f>> object(stereo_found_->left.size(),
                                                     chessboardPoints(kBoard));
  const cv::Size size(640, 480);
  cv::Mat k1 = cv::initCameraMatrix2D(object, stereo_found_->left, size, 0);
  cv::Mat k2 = cv::initCameraMatrix2D(object, stereo_found_->right, size, 0);
  cv::Mat d1, d2, r, t, e, f;
  cv::stereoCalibrate(object, stereo_found_->left, stereo_found_->right, k1, d1, k2, d2, size, r,
                      t, e, f,
                      cv::CALIB_FIX_ASPECT_RATIO + cv::CALIB_ZERO_TANGENT_DIST +
                          cv::CALIB_USE_INTRINSIC_GUESS + cv::CALIB_SAME_FOCAL_LENGTH +
                          cv::CALIB_RATIONAL_MODEL + cv::CALIB_FIX_K3 + cv::CALIB_FIX_K4 +
                          cv::CALIB_FIX_K5,
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  EXPECT_NEAR(stereo_->rig.baselineMm() / cv::norm(t), 1.0, 0.01)
      << stereo_->rig.baselineMm() << " mm vs " << cv::norm(t) << " mm";
  // The cameras sit side by side, right camera at +x: T = -baseline along x.
  EXPECT_LT(stereo_->rig.T[0], -0.99 * stereo_->rig.baselineMm());
}

TEST_F(OpencvChessboards, WrittenFilesLoadBack) {
  const auto mono_path = dir_ / "mono.yml", stereo_path = dir_ / "stereo.yml";
  writeMonoCalibration(mono_path, *mono_, kBoard);
  writeStereoCalibration(stereo_path, *stereo_, kBoard);
  const CameraIntrinsics mono = loadCameraCalibration(mono_path);
  EXPECT_LT(cv::norm(mono.camera_matrix - mono_->camera.camera_matrix), 1e-6);
  EXPECT_EQ(mono.distortion.size(), mono_->camera.distortion.size());
  EXPECT_EQ(mono.width, 640);
  EXPECT_EQ(mono.height, 480);
  EXPECT_FALSE(isStereoCalibration(mono_path));
  ASSERT_TRUE(isStereoCalibration(stereo_path));
  const StereoRig rig = loadStereoCalibration(stereo_path);
  EXPECT_LT(cv::norm(rig.R - stereo_->rig.R), 1e-9);
  EXPECT_LT(cv::norm(rig.T - stereo_->rig.T), 1e-9);
  EXPECT_EQ(rig.right.width, 640);
  // Every key of the stereo calibration file's format is in the file.
  cv::FileStorage fs(stereo_path.string(), cv::FileStorage::READ);
  for (const char* key : {"M1", "D1", "M2", "D2", "R", "T", "E", "F", "R1", "R2", "P1", "P2", "Q",
                          "rms", "image_width", "image_height"})
    EXPECT_FALSE(fs[key].isNone()) << key;
  // XML, as OpenCV's stereo_calib.cpp can also write.
  writeStereoCalibration(dir_ / "stereo.xml", *stereo_, kBoard);
  EXPECT_LT(cv::norm(loadStereoCalibration(dir_ / "stereo.xml").T - stereo_->rig.T), 1e-9);
  cv::FileStorage mono_fs(mono_path.string(), cv::FileStorage::READ);
  for (const char* key : {"camera_matrix", "distortion_coefficients", "rms", "image_width"})
    EXPECT_FALSE(mono_fs[key].isNone()) << key;
}

TEST(CalibrationFiles, LoadsOpencvSampleFiles) {
  const CameraIntrinsics mono = loadCameraCalibration(test::opencvSampleDir() / "left_intrinsics.yml");
  EXPECT_NEAR(mono.camera_matrix(0, 0), 535.9157, 1e-3);
  EXPECT_EQ(mono.distortion.size(), 5u);
  EXPECT_EQ(mono.width, 640);
  // intrinsics.yml alone has no R and T: the message says to give extrinsics.yml.
  try {
    loadStereoCalibration(test::opencvSampleDir() / "intrinsics.yml");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("intrinsics.yml: R: missing"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("extrinsics.yml"), std::string::npos) << e.what();
  }
  // With an extrinsics.yml written as stereo_calib.cpp writes it (R T R1 R2 P1 P2 Q).
  const auto ex = test::scratchDir("calibration_extrinsics") / "extrinsics.yml";
  {
    cv::FileStorage fs(ex.string(), cv::FileStorage::WRITE);
    fs << "R" << cv::Mat(cv::Matx33d::eye()) << "T" << cv::Mat(cv::Vec3d(-83.3, 1.0, 0.0));
    fs << "R1" << cv::Mat(cv::Matx33d::eye()) << "P1" << cv::Mat(cv::Matx34d::eye());
  }
  const StereoRig rig = loadStereoCalibration(test::opencvSampleDir() / "intrinsics.yml", ex);
  EXPECT_NEAR(rig.right.camera_matrix(0, 2), 334.557, 1e-3);
  EXPECT_NEAR(rig.baselineMm(), std::hypot(83.3, 1.0), 1e-9);
  // Its left camera is still a camera calibration.
  EXPECT_NEAR(loadCameraCalibration(test::opencvSampleDir() / "intrinsics.yml").camera_matrix(0, 0),
              534.803, 1e-3);
}

std::filesystem::path writeFile(const std::string& name, const std::string& text) {
  const auto dir = test::scratchDir("calibration_files_" + name);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

// Shaped like SurgT's calibration.yaml: float matrices, T as 1x3, no image size, alpha keys.
const char* kSurgtStyle = R"(%YAML:1.0
---
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: f
   data: [ 1., 1.9e-05, -1.5e-04, -1.9e-05, 1., -1.3e-04, 1.5e-04, 1.3e-04, 1. ]
T: !!opencv-matrix
   rows: 1
   cols: 3
   dt: f
   data: [ -4.14, -2.4e-02, -1.9e-03 ]
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: f
   data: [ 1035.3, 0., 597.0, 0., 1035.1, 520.4, 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: f
   data: [ -5.9e-04, -5.5e-04, 0., 0., 1.8e-03 ]
alpha1: 0.
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: f
   data: [ 1035.2, 0., 688.4, 0., 1035.0, 521.1, 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: f
   data: [ -2.3e-04, -7.7e-04, 0., 0., 7.8e-04 ]
alpha2: 0.
)";

TEST(CalibrationFiles, LoadsSurgtStyleStereoFile) {
  const auto path = writeFile("surgt.yaml", kSurgtStyle);
  ASSERT_TRUE(isStereoCalibration(path));
  const StereoRig rig = loadStereoCalibration(path);
  EXPECT_NEAR(rig.baselineMm(), 4.14, 1e-3);
  EXPECT_NEAR(rig.right.camera_matrix(0, 2), 688.4, 1e-3);
  EXPECT_EQ(rig.left.width, 0);  // not in the file: the video gives it
}

std::string errorOf(const std::string& name, const std::string& text) {
  const auto path = writeFile(name, text);
  try {
    loadStereoCalibration(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

TEST(CalibrationFiles, MissingKeyNamesFileAndKey) {
  const std::string text = replaced(kSurgtStyle, "M2:", "M7:");
  const std::string e = errorOf("missing.yml", text);
  EXPECT_NE(e.find("missing.yml"), std::string::npos) << e;
  EXPECT_NE(e.find("M2: missing; expected a 3x3 matrix"), std::string::npos) << e;
}

TEST(CalibrationFiles, WrongShapeNamesLineAndShape) {
  const std::string text =
      replaced(kSurgtStyle, "cols: 3\n   dt: f\n   data: [ 1035.3, 0., 597.0, 0., 1035.1, 520.4, 0., 0., 1. ]",
               "cols: 1\n   dt: f\n   data: [ 1035.3, 0., 597.0 ]");
  const std::string e = errorOf("shape.yml", text);
  EXPECT_NE(e.find("shape.yml:13: M1: expected a 3x3 matrix, got 3x1"), std::string::npos) << e;
}

TEST(CalibrationFiles, NotACameraMatrixOrRotation) {
  std::string e = errorOf("camera.yml", replaced(kSurgtStyle, "0., 1035.1, 520.4, 0., 0., 1.",
                                                 "0., 1035.1, 520.4, 0., 0., 0."));
  EXPECT_NE(e.find("camera.yml:13: M1: expected a camera matrix"), std::string::npos) << e;
  e = errorOf("rotation.yml", replaced(kSurgtStyle, "data: [ 1., 1.9e-05", "data: [ 2., 1.9e-05"));
  EXPECT_NE(e.find("rotation.yml:3: R: expected a rotation matrix"), std::string::npos) << e;
  e = errorOf("distortion.yml", replaced(kSurgtStyle, "cols: 5\n   dt: f\n   data: [ -5.9e-04, -5.5e-04, 0., 0., 1.8e-03 ]",
                                         "cols: 6\n   dt: f\n   data: [ -5.9e-04, -5.5e-04, 0., 0., 1.8e-03, 0. ]"));
  EXPECT_NE(e.find("D1: expected 4, 5, 8, 12 or 14 distortion coefficients"), std::string::npos)
      << e;
}

TEST(CalibrationFiles, NotYamlOrEmptyOrAbsent) {
  std::string e = errorOf("garbage.yml", "this is { not: [ YAML\n");
  EXPECT_NE(e.find("garbage.yml"), std::string::npos) << e;
  EXPECT_NE(e.find("stereo calibration"), std::string::npos) << e;
  e = errorOf("empty.yml", "");
  EXPECT_NE(e.find("empty.yml: the file is empty"), std::string::npos) << e;
  try {
    loadCameraCalibration("/nonexistent/camera.yml");
    FAIL();
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("/nonexistent/camera.yml: cannot open"),
              std::string::npos)
        << err.what();
  }
}

TEST(Calibration, FewerThanThreeViewsIsAnError) {
  BoardDetection found;
  found.image_size = {640, 480};
  found.left.resize(2, std::vector<cv::Point2f>(54));
  try {
    calibrateMono(found, kBoard);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at least 3 images, found it in 2"), std::string::npos);
  }
}

TEST(Calibration, PairListsOfDifferentLengthsAreAUsageError) {
  EXPECT_THROW(detectChessboardPairs({"a.jpg", "b.jpg"}, {"c.jpg"}, {9, 6}), UsageError);
}

// A camera for a picture resized by half: a point lands where resizing puts its pixel,
// (u + 0.5) / 2 - 0.5, and the distortion (of normalised coordinates) is the same.
TEST(ScaledIntrinsics, APointLandsWhereResizingPutsItsPixel) {
  CameraIntrinsics full;
  full.camera_matrix = {1100, 0, 962.5, 0, 1098, 541.2, 0, 0, 1};
  full.distortion = {-0.08, 0.02, 0.001, -0.0005, 0};
  full.width = 1920, full.height = 1080;
  const CameraIntrinsics half = scaledIntrinsics(full, {960, 540});
  EXPECT_EQ(half.width, 960);
  EXPECT_EQ(half.distortion, full.distortion);
  const std::vector<cv::Point3d> points = {{-40, 25, 120}, {0, 0, 80}, {55, -30, 150}};
  std::vector<cv::Point2d> a, b;
  const cv::Vec3d zero(0, 0, 0);
  cv::projectPoints(points, zero, zero, cv::Mat(full.camera_matrix), full.distortion, a);
  cv::projectPoints(points, zero, zero, cv::Mat(half.camera_matrix), half.distortion, b);
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_NEAR(b[i].x, (a[i].x + 0.5) / 2 - 0.5, 1e-9);
    EXPECT_NEAR(b[i].y, (a[i].y + 0.5) / 2 - 0.5, 1e-9);
  }
  EXPECT_THROW(scaledIntrinsics(CameraIntrinsics{}, {960, 540}), Error);  // its size unknown
}

}  // namespace
}  // namespace lapar
