// TrackingViews: video wider than 1280 px is tracked at the largest integer fraction of its size
// that fits and what the trackers find comes back in frame pixels (pixel centres kept); narrower
// video is tracked as it is, without copies.
#include <gtest/gtest.h>

#include <memory>
#include <opencv2/imgproc.hpp>

#include "app/session/tracking_view.h"

namespace lapar {
namespace {

cv::Mat picture(cv::Size size) {
  cv::Mat bgr(size, CV_8UC3);
  cv::randu(bgr, 0, 255);
  return bgr;
}

Frame yuvFrame(cv::Size size) {
  auto i420 = std::make_shared<cv::Mat>();
  cv::cvtColor(picture(size), *i420, cv::COLOR_BGR2YUV_I420);
  const int w = size.width, h = size.height;
  Frame f;
  f.index = 7;
  f.pts_us = 1000;
  f.yuv.y = (*i420)(cv::Rect(0, 0, w, h));
  f.yuv.u = cv::Mat(h / 2, w / 2, CV_8UC1, i420->data + w * h);
  f.yuv.v = cv::Mat(h / 2, w / 2, CV_8UC1, i420->data + w * h + (w / 2) * (h / 2));
  f.yuv.owner = i420;
  return f;
}

TEST(TrackingViews, WideVideoIsTrackedAtAnIntegerFractionOfItsSize) {
  TrackingViews views({1920, 1080});
  ASSERT_TRUE(views.scaled());
  EXPECT_EQ(views.size(), cv::Size(960, 540));
  const TrackingView& view = views.of(yuvFrame({1920, 1080}), true);
  EXPECT_EQ(view.frame.yuv.y.size(), cv::Size(960, 540));
  EXPECT_EQ(view.frame.pts_us, 1000);
  EXPECT_EQ(view.frame.index, 7);
  ASSERT_EQ(view.bgr.size(), cv::Size(960, 540));
  EXPECT_EQ(view.bgr.type(), CV_8UC3);
  EXPECT_EQ(TrackingViews({3840, 2160}).size(), cv::Size(1280, 720));
  EXPECT_EQ(TrackingViews({2560, 1440}).size(), cv::Size(1280, 720));
  EXPECT_EQ(TrackingViews({1282, 720}).size(), cv::Size(642, 360));
}

TEST(TrackingViews, NarrowVideoIsTrackedAsItIs) {
  TrackingViews views({1280, 720});
  EXPECT_FALSE(views.scaled());
  const Frame frame = yuvFrame({1280, 720});
  const TrackingView& view = views.of(frame, false);
  EXPECT_EQ(view.frame.yuv.y.data, frame.yuv.y.data);
  EXPECT_TRUE(view.bgr.empty());
}

TEST(TrackingViews, TipsAndAnchorsComeBackInFramePixels) {
  TrackingViews views({1920, 1080});
  ToolState tip;
  tip.tip_px = {479.5, 269.5};  // the centre of the 960x540 view
  tip.velocity_px_s = {100, -10};
  const ToolState back = views.toFrame(std::vector<ToolState>{tip})[0];
  EXPECT_NEAR(back.tip_px.x, 959.5, 1e-9);  // the centre of the frame
  EXPECT_NEAR(back.tip_px.y, 539.5, 1e-9);
  EXPECT_NEAR(back.velocity_px_s.x, 200, 1e-9);
  EXPECT_NEAR(back.velocity_px_s.y, -20, 1e-9);

  AnchorState anchor;
  anchor.reference_to_frame = {1, 0, 10, 0, 1, 20, 0, 0, 1};  // reference -> view
  const cv::Matx33d h = views.toFrame(std::vector<AnchorState>{anchor})[0].reference_to_frame;
  const cv::Vec3d p = h * cv::Vec3d(0, 0, 1);
  EXPECT_NEAR(p[0] / p[2], (10 + 0.5) * 2 - 0.5, 1e-9);
  EXPECT_NEAR(p[1] / p[2], (20 + 0.5) * 2 - 0.5, 1e-9);
}

TEST(TrackingViews, AFrameWithoutPlanesIsScaledFromItsImage) {
  TrackingViews views({1920, 1080});
  Frame f;
  f.image = picture({1920, 1080});
  const TrackingView& view = views.of(f, true);
  EXPECT_EQ(view.frame.image.size(), cv::Size(960, 540));
  EXPECT_EQ(view.bgr.size(), cv::Size(960, 540));
  EXPECT_EQ(views.fullBgr(f).data, f.image.data);
}

}  // namespace
}  // namespace lapar
