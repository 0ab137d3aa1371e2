#pragma once
// Plane geometry of frame coordinates, shared by the trackers, the player, the compositor and
// the synthetic scene: homographies applied to points, and the homography that maps one
// quadrilateral onto another.

#include <array>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

namespace lapar {

cv::Point2d applyHomography(const cv::Matx33d& h, const cv::Point2d& p);

// The homography taking src[i] to dst[i] (exact for four points in general position).
cv::Matx33d homographyFromQuads(const std::array<cv::Point2d, 4>& src,
                                const std::array<cv::Point2d, 4>& dst);

// H scaled so that H(2,2) == 1 (when it is not ~0), for comparing and printing.
cv::Matx33d normalizeHomography(const cv::Matx33d& h);

}  // namespace lapar
