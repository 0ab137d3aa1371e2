// stereo_check: does a stereo calibration rectify its video? Reads one frame pair of a
// side-by-side stereo video (or two streams), rectifies it, writes the raw and rectified pairs
// with horizontal lines (to look at), and measures the vertical disparity of ORB matches
// (RANSAC-filtered) before and after rectification. Prints one JSON object.
//
//   stereo_check CALIBRATION VIDEO [--right VIDEO2] [--frame N] [--out DIR]
#include <cstdio>
#include <cstring>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "media/error.h"
#include "media/ffmpeg/image_io.h"
#include "media/stereo_source.h"
#include "tracking/stereo/calibration.h"
#include "tracking/stereo/stereo.h"

namespace {

using lapar::Rectification;

struct Matches {
  std::vector<cv::Point2d> left, right;
};

// Sub-pixel: each right match refined by pyramidal Lucas-Kanade from its left point (ORB's
// keypoints sit on pyramid-level grids, too coarse for sub-pixel row errors); kept when the
// flow converged within 2 px of the ORB match.
Matches refine(const cv::Mat& gl, const cv::Mat& gr, const Matches& m) {
  std::vector<cv::Point2f> l(m.left.begin(), m.left.end()), r(m.right.begin(), m.right.end());
  if (l.empty()) return m;
  std::vector<uchar> ok;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(gl, gr, l, r, ok, err, {21, 21}, 2,
                           {cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 0.001},
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  Matches out;
  for (size_t i = 0; i < l.size(); ++i)
    if (ok[i] && cv::norm(cv::Point2d(r[i]) - m.right[i]) < 2.0) {
      out.left.push_back(m.left[i]);
      out.right.emplace_back(r[i]);
    }
  return out;
}

// ORB matches (cross-checked), kept when they fit one fundamental matrix (RANSAC, 1.5 px).
Matches orbMatches(const cv::Mat& left, const cv::Mat& right) {
  auto orb = cv::ORB::create(3000);
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr, gl, gr;
  cv::cvtColor(left, gl, cv::COLOR_BGR2GRAY);
  cv::cvtColor(right, gr, cv::COLOR_BGR2GRAY);
  orb->detectAndCompute(gl, cv::noArray(), kl, dl);
  orb->detectAndCompute(gr, cv::noArray(), kr, dr);
  std::vector<cv::DMatch> m;
  cv::BFMatcher(cv::NORM_HAMMING, true).match(dl, dr, m);
  Matches all;
  for (const auto& d : m) {
    all.left.emplace_back(kl[d.queryIdx].pt);
    all.right.emplace_back(kr[d.trainIdx].pt);
  }
  if (all.left.size() < 8) return all;
  std::vector<uchar> inlier;
  cv::findFundamentalMat(all.left, all.right, cv::FM_RANSAC, 1.5, 0.999, inlier);
  Matches out;
  for (size_t i = 0; i < inlier.size(); ++i)
    if (inlier[i]) {
      out.left.push_back(all.left[i]);
      out.right.push_back(all.right[i]);
    }
  return refine(gl, gr, out);
}

struct Stats {
  size_t n = 0;
  double median = 0, mean = 0, p90 = 0, max = 0, signed_median = 0;  // |dy| and dy = yl - yr
};

Stats verticalDisparity(const std::vector<cv::Point2d>& l, const std::vector<cv::Point2d>& r) {
  std::vector<double> dy, signed_dy;
  for (size_t i = 0; i < l.size(); ++i) {
    dy.push_back(std::abs(l[i].y - r[i].y));
    signed_dy.push_back(l[i].y - r[i].y);
  }
  Stats s;
  s.n = dy.size();
  if (dy.empty()) return s;
  std::sort(signed_dy.begin(), signed_dy.end());
  s.signed_median = signed_dy[dy.size() / 2];
  std::sort(dy.begin(), dy.end());
  for (double v : dy) s.mean += v / dy.size();
  s.median = dy[dy.size() / 2];
  s.p90 = dy[dy.size() * 9 / 10];
  s.max = dy.back();
  return s;
}

std::string json(const char* name, const Stats& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "\"%s\": {\"matches\": %zu, \"median_px\": %.3f, \"mean_px\": %.3f, "
                "\"p90_px\": %.3f, \"max_px\": %.3f, \"signed_median_px\": %.3f}",
                name, s.n, s.median, s.mean, s.p90, s.max, s.signed_median);
  return buf;
}

// matchAlongRow (the tip matcher) against the ORB+LK matches: how often it finds one, how far
// from the LK position.
std::string rowMatchJson(const Rectification& rect, const cv::Mat& left, const cv::Mat& right,
                         const Matches& m) {
  std::vector<double> err;
  const size_t tried = std::min<size_t>(m.left.size(), 300);
  for (size_t i = 0; i < tried; ++i)
    if (auto r = lapar::matchAlongRow(rect, left, right, m.left[i]))
      err.push_back(cv::norm(*r - m.right[i]));
  std::sort(err.begin(), err.end());
  size_t within1 = 0;
  for (double e : err) within1 += e <= 1.0;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "\"row_match\": {\"tried\": %zu, \"found\": %zu, \"within_1px\": %zu, "
                "\"median_err_px\": %.3f}",
                tried, err.size(), within1, err.empty() ? -1.0 : err[err.size() / 2]);
  return buf;
}

cv::Mat withLines(const cv::Mat& left, const cv::Mat& right) {
  cv::Mat both;
  cv::hconcat(left, right, both);
  for (int y = 32; y < both.rows; y += 64)
    cv::line(both, {0, y}, {both.cols - 1, y}, cv::Scalar(0, 255, 0), 1);
  return both;
}

int run(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s CALIBRATION VIDEO [--right VIDEO2] [--frame N] [--out DIR]\n",
                 argv[0]);
    return 2;
  }
  std::string right_spec, out_dir = ".";
  int frame = 0;
  for (int i = 3; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--right")) right_spec = argv[i + 1];
    if (!std::strcmp(argv[i], "--frame")) frame = std::stoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--out")) out_dir = argv[i + 1];
  }
  auto source = right_spec.empty() ? lapar::StereoSource::openSideBySide(argv[2])
                                   : lapar::StereoSource::openPair(argv[2], right_spec);
  std::optional<lapar::StereoFrame> pair;
  for (int i = 0; i <= frame; ++i) pair = source->read();
  if (!pair) throw lapar::Error(std::string(argv[2]) + ": no frame " + std::to_string(frame));
  const lapar::StereoRig rig = lapar::loadStereoCalibration(argv[1]);
  const Rectification rect =
      lapar::computeRectification(rig, {source->width(), source->height()}, 0.0);
  cv::Mat left = pair->left.image.clone(), right = pair->right.image.clone(), lr, rr;
  rect.remap(left, right, lr, rr);
  lapar::writePng(out_dir + "/raw_pair.png", withLines(left, right));
  lapar::writePng(out_dir + "/rectified_pair.png", withLines(lr, rr));
  lapar::writePng(out_dir + "/rectified_left.png", withLines(lr, lr).colRange(0, lr.cols));
  lapar::writePng(out_dir + "/rectified_right.png", withLines(rr, rr).colRange(0, rr.cols));
  const Matches raw = orbMatches(left, right);
  const Matches after = orbMatches(lr, rr);
  std::printf("{\"calibration\": \"%s\", \"video\": \"%s\", \"frame\": %d, \"view\": \"%dx%d\", "
              "\"baseline_mm\": %.3f, \"focal_px\": %.2f, %s, %s, %s, %s}\n",
              argv[1], argv[2], frame, source->width(), source->height(), rig.baselineMm(),
              rect.focalPx(), json("raw", verticalDisparity(raw.left, raw.right)).c_str(),
              json("raw_matches_mapped", verticalDisparity(rect.rectifyLeft(raw.left),
                                                           rect.rectifyRight(raw.right)))
                  .c_str(),
              json("rectified", verticalDisparity(after.left, after.right)).c_str(),
              rowMatchJson(rect, left, right, raw).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereo_check: %s\n", e.what());
    return 1;
  }
}
