#pragma once
// An anchor's definition: a region on a reference frame (a point with a radius, a rectangle or
// a polygon, always kept as an outline polygon) and the motion model its content follows.
// Coordinates are the reference frame's pixels, OpenCV convention (pixel centres at integers).
//
// This is plain data plus its geometry; it does not track, parse files or draw.

#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace lapar {

// Homography for planar plates (default), similarity (rotation, scale, shift) or translation.
enum class MotionModel { kHomography, kSimilarity, kTranslation };

// "homography" | "similarity" | "translation"; throws UsageError naming the choices otherwise.
MotionModel parseMotionModel(const std::string& name);
std::string toString(MotionModel model);
// Points a fit of `model` needs at the very least.
int minimalSampleSize(MotionModel model);

enum class RegionShape { kPoint, kRect, kPolygon };

struct AnchorRegion {
  RegionShape shape = RegionShape::kPoint;
  std::vector<cv::Point2d> outline;  // closed polygon, >= 3 points, as drawn (either winding)
  cv::Point2d point;                 // the anchor's point: the clicked point, or the centroid
};

// Circle of `radius_px` about `centre` (outline: a 32-gon). Throws UsageError when radius <= 0.
AnchorRegion pointRegion(const cv::Point2d& centre, double radius_px);
// The pixels x..x+w-1, y..y+h-1. Throws UsageError when w or h <= 0.
AnchorRegion rectRegion(const cv::Rect2d& rect);
// Throws UsageError with fewer than 3 points or (almost) no area.
AnchorRegion polygonRegion(const std::vector<cv::Point2d>& points);

struct AnchorSpec {
  std::string id;
  AnchorRegion region;
  MotionModel model = MotionModel::kHomography;
};

// Signed area (shoelace; positive for clockwise outlines in image coordinates, y down).
double signedArea(const std::vector<cv::Point2d>& polygon);
cv::Point2d polygonCentroid(const std::vector<cv::Point2d>& polygon);
cv::Rect2d boundingBox(const std::vector<cv::Point2d>& points);
// `polygon` scaled about `centre` by `factor`.
std::vector<cv::Point2d> scaledAbout(const std::vector<cv::Point2d>& polygon,
                                     const cv::Point2d& centre, double factor);
// The polygon grown about its point until its bounding box's smaller side is >= min_extent_px.
std::vector<cv::Point2d> grownToAtLeast(const AnchorRegion& region, double min_extent_px);
// Fraction (0..1) of the polygon's area that lies inside a frame of `size` (rasterised at a
// coarse resolution: good to about a percent).
double fractionInside(const std::vector<cv::Point2d>& polygon, cv::Size size);

}  // namespace lapar
