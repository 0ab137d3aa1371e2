#pragma once
// The working volume of a trajectory: the volume of the convex hull of its points (Quickhull
// in 3D), or in 2D the area of the convex hull. Degenerate point sets (all on a plane, a line
// or one point) have volume 0.
// Does NOT decide which points belong to a scope (the analyser passes them).

#include <vector>

#include <opencv2/core/types.hpp>

namespace lapar {

double convexHullVolume(const std::vector<cv::Point3d>& points);
double convexHullArea(const std::vector<cv::Point2d>& points);

}  // namespace lapar
