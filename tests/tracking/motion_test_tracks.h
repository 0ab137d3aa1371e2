#pragma once
// Trajectories with known answers for the motion-metric tests: a tool sampled from a function
// of time at a given rate, optionally with seeded noise, dropped or jittered samples.

#include <cmath>
#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "tracking/motion/motion_tracks.h"

namespace lapar::test {

using Trajectory = std::function<cv::Point3d(double t_s)>;

struct Sampling {
  double rate_hz = 60;
  double t0_s = 0, t1_s = 10;
  double noise = 0;          // Gaussian, per axis (z only when 3D)
  double drop_fraction = 0;  // samples removed at random
  double jitter = 0;         // timestamp jitter as a fraction of the interval
  uint64_t seed = 1;
};

inline ToolTrack sampleTrack(const std::string& tool, const Trajectory& f, const Sampling& s,
                             bool depth = true) {
  cv::RNG rng(s.seed);
  ToolTrack track{tool, {}};
  const double dt = 1.0 / s.rate_hz;
  const int n = static_cast<int>(std::lround((s.t1_s - s.t0_s) * s.rate_hz));
  for (int i = 0; i <= n; ++i) {
    double t = s.t0_s + i * dt;
    if (s.jitter > 0 && i > 0 && i < n) t += rng.uniform(-s.jitter, s.jitter) * dt;
    const bool drop = s.drop_fraction > 0 && i > 0 && i < n && rng.uniform(0.0, 1.0) < s.drop_fraction;
    if (drop) continue;
    cv::Point3d p = f(t);
    if (s.noise > 0) p += cv::Point3d(rng.gaussian(s.noise), rng.gaussian(s.noise),
                                      depth ? rng.gaussian(s.noise) : 0.0);
    if (!depth) p.z = 0;
    track.samples.push_back({t, p, true});
  }
  return track;
}

inline TrackSet trackSet(std::vector<ToolTrack> tools, bool depth = true,
                         LengthUnit unit = LengthUnit::kMillimetre) {
  TrackSet set;
  set.source = "test";
  set.unit = unit;
  set.has_depth = depth;
  set.tools = std::move(tools);
  return set;
}

// A circle of radius r (mm) in the x-y plane at angular speed w (rad/s).
inline Trajectory circle(double r, double w, double z = 50) {
  return [=](double t) { return cv::Point3d(r * std::cos(w * t), r * std::sin(w * t), z); };
}

}  // namespace lapar::test
