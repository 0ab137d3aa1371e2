// DirtyRegion: disjoint, even-aligned rectangles that cover everything added (CPU only).
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "render/compositor/dirty_region.h"

namespace lapar {
namespace {

// Coverage count per pixel: every added pixel at least once, none twice.
cv::Mat coverage(const DirtyRegion& region, cv::Size size) {
  cv::Mat count = cv::Mat::zeros(size, CV_8U);
  for (const cv::Rect& r : region.rects()) {
    EXPECT_EQ(r.x % 2, 0);
    EXPECT_EQ(r.y % 2, 0);
    EXPECT_EQ(r.width % 2, 0);
    EXPECT_EQ(r.height % 2, 0);
    count(r) += 1;
  }
  return count;
}

TEST(DirtyRegion, OverlappingRectanglesStayDisjointAndCovered) {
  const cv::Size size(200, 100);
  DirtyRegion region(size);
  region.add({10.2f, 10.7f, 50, 30});
  region.add({40, 20, 50, 50});
  region.add({45, 25, 5, 5});  // inside what is there: adds nothing
  const cv::Mat count = coverage(region, size);
  double max_count = 0;
  cv::minMaxLoc(count, nullptr, &max_count);
  EXPECT_EQ(max_count, 1.0);
  EXPECT_EQ(count.at<uchar>(11, 11), 1);
  EXPECT_EQ(count.at<uchar>(69, 89), 1);
  EXPECT_EQ(count.at<uchar>(60, 20), 0) << "outside both";
}

TEST(DirtyRegion, AnOutlineDoesNotMarkItsInterior) {
  const cv::Size size(400, 400);
  DirtyRegion region(size);
  region.add({100, 100, 200, 4});  // the four sides of a square outline
  region.add({100, 296, 200, 4});
  region.add({100, 100, 4, 200});
  region.add({296, 100, 4, 200});
  EXPECT_LT(region.area(), 4 * 210 * 8);
  EXPECT_FALSE(region.intersects({180, 180, 40, 40}));
  EXPECT_TRUE(region.intersects({98, 150, 4, 4}));
}

TEST(DirtyRegion, ManySmallPiecesBecomeTilesThatKeepClustersApart) {
  const cv::Size size(1920, 1080);
  DirtyRegion region(size);
  // Two sparklines' worth of segments at opposite corners of the frame.
  std::vector<cv::Rect2f> added;
  for (int i = 0; i < 100; ++i) {
    added.emplace_back(40 + 3 * i, 60 + 20 * std::sin(i * 0.3), 4, 5);
    added.emplace_back(1500 + 3 * i, 1000 + 20 * std::cos(i * 0.2), 4, 5);
  }
  for (const cv::Rect2f& r : added) region.add(r);
  EXPECT_LE(region.rects().size(), 64u);
  const cv::Mat count = coverage(region, size);
  double max_count = 0;
  cv::minMaxLoc(count, nullptr, &max_count);
  EXPECT_EQ(max_count, 1.0) << "still disjoint";
  for (const cv::Rect2f& r : added)
    EXPECT_EQ(count.at<uchar>(cvRound(r.y + 2), cvRound(r.x + 2)), 1) << "still covered";
  EXPECT_LT(region.area(), 2 * 352 * 96) << "two clusters, not their bounding box";
  EXPECT_FALSE(region.intersects({900, 500, 40, 40}));
}

TEST(DirtyRegion, ClipsToTheTargetAndFallsBackToAll) {
  const cv::Size size(100, 100);
  DirtyRegion region(size);
  region.add({-50, -50, 60, 60});
  ASSERT_EQ(region.rects().size(), 1u);
  EXPECT_EQ(region.rects()[0], cv::Rect(0, 0, 12, 12));
  region.add({0, 0, 90, 90});
  ASSERT_EQ(region.rects().size(), 1u);
  EXPECT_EQ(region.rects()[0], cv::Rect(0, 0, 100, 100)) << "over 60 %: the whole target";
  region.clear();
  EXPECT_TRUE(region.empty());
  region.add({200, 200, 10, 10});
  EXPECT_TRUE(region.empty()) << "outside the target";
}

}  // namespace
}  // namespace lapar
