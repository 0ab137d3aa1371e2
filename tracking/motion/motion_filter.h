#pragma once
// The smoothing of a tip trajectory (thesis ch. V): a constant-velocity Kalman filter run
// forward (live values) and, for the report, a Rauch-Tung-Striebel backward pass over a whole
// gap-free segment. Each axis has the state (position, velocity); since Q and R are the same on
// every axis, so are the covariances, which are computed once per sample for all three.
// Irregular sampling: the prediction uses each sample's own interval.
// Does NOT split segments, estimate derivatives beyond velocity, or handle missing samples
// (motion_analyzer.h does).

#include <vector>

#include <opencv2/core/types.hpp>

namespace lapar {

// The process noise is given per this interval (the thesis's 25 Hz) and scaled by dt.
constexpr double kProcessNoiseIntervalS = 0.04;

class KalmanCv {
 public:
  KalmanCv(double q, double r) : q_(q), r_(r) {}

  // Starts a segment at a first measurement (velocity unknown).
  void reset(const cv::Point3d& z);
  // Predicts over dt > 0, then corrects with z. Returns the filtered position.
  cv::Point3d update(double dt, const cv::Point3d& z);

  cv::Point3d position() const { return {x_[0][0], x_[1][0], x_[2][0]}; }
  cv::Point3d velocity() const { return {x_[0][1], x_[1][1], x_[2][1]}; }

  // What the RTS pass needs of each step, recorded by update() when recording.
  struct Step {
    double dt = 0;          // interval from the previous sample (0 for the first)
    double x[3][2]{};       // filtered state per axis
    double p[3]{};          // filtered covariance (p00, p01, p11)
    double p_pred[3]{};     // predicted covariance before this step's correction
  };
  void record(std::vector<Step>* steps) { steps_ = steps; }

 private:
  double q_, r_;
  double x_[3][2]{};
  double p_[3]{};  // p00, p01, p11
  std::vector<Step>* steps_ = nullptr;
  void push(double dt, const double p_pred[3]);
};

// Forward-filters then RTS-smooths one gap-free segment (t strictly increasing). Returns the
// smoothed positions.
std::vector<cv::Point3d> smoothSegment(const std::vector<double>& t_s,
                                       const std::vector<cv::Point3d>& z, double q, double r);

}  // namespace lapar
