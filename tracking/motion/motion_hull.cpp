#include "tracking/motion/motion_hull.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace lapar {
namespace {

using Vec = cv::Point3d;

struct Face {
  std::array<int, 3> v;
  Vec n;
  double d = 0;
  std::vector<int> outside;
  bool alive = true;
};

uint64_t edgeKey(int a, int b) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

class QuickHull {
 public:
  QuickHull(const std::vector<Vec>& points, double eps) : p_(points), eps_(eps) {}

  double volume() {
    if (!initialSimplex()) return 0;
    expand();
    double v = 0;
    for (const Face& f : faces_)
      if (f.alive)
        v += (p_[f.v[0]] - centre_).dot((p_[f.v[1]] - centre_).cross(p_[f.v[2]] - centre_));
    return std::abs(v) / 6.0;
  }

 private:
  const std::vector<Vec>& p_;
  double eps_;
  Vec centre_;
  std::vector<Face> faces_;
  std::unordered_map<uint64_t, int> edges_;  // directed edge -> the face it belongs to
  std::vector<int> mark_;
  int stamp_ = 0;

  double distance(const Face& f, int i) const { return f.n.dot(p_[i]) - f.d; }

  void addFace(int a, int b, int c) {
    Face f;
    f.v = {a, b, c};
    const Vec n = (p_[b] - p_[a]).cross(p_[c] - p_[a]);
    f.n = n / std::sqrt(n.dot(n));
    f.d = f.n.dot(p_[a]);
    const int id = static_cast<int>(faces_.size());
    for (int k = 0; k < 3; ++k) edges_[edgeKey(f.v[k], f.v[(k + 1) % 3])] = id;
    faces_.push_back(std::move(f));
    mark_.push_back(0);
  }

  int farthestFrom(const auto& distance_of) const {
    int best = 0;
    double best_d = -1;
    for (int i = 0; i < static_cast<int>(p_.size()); ++i) {
      const double d = distance_of(p_[i]);
      if (d > best_d) best_d = d, best = i;
    }
    return best;
  }

  bool initialSimplex() {
    const int a = farthestFrom([&](const Vec& q) { return q.x + q.y + q.z; });
    const int b = farthestFrom([&](const Vec& q) { return (q - p_[a]).dot(q - p_[a]); });
    const Vec ab = p_[b] - p_[a];
    if (std::sqrt(ab.dot(ab)) <= eps_) return false;
    const int c = farthestFrom([&](const Vec& q) {
      const Vec x = (q - p_[a]).cross(ab);
      return x.dot(x);
    });
    Vec n = ab.cross(p_[c] - p_[a]);
    if (std::sqrt(n.dot(n)) <= eps_ * std::sqrt(ab.dot(ab))) return false;
    n = n / std::sqrt(n.dot(n));
    const int d = farthestFrom([&](const Vec& q) { return std::abs(n.dot(q - p_[a])); });
    const double height = n.dot(p_[d] - p_[a]);
    if (std::abs(height) <= eps_) return false;
    centre_ = (p_[a] + p_[b] + p_[c] + p_[d]) * 0.25;
    // Outward orientation: with d above abc, abc must face away from d.
    if (height > 0) {
      addFace(a, c, b), addFace(a, b, d), addFace(b, c, d), addFace(c, a, d);
    } else {
      addFace(a, b, c), addFace(a, d, b), addFace(b, d, c), addFace(c, d, a);
    }
    std::vector<int> all;
    all.reserve(p_.size());
    for (int i = 0; i < static_cast<int>(p_.size()); ++i)
      if (i != a && i != b && i != c && i != d) all.push_back(i);
    assign(all, 0);
    return true;
  }

  // Gives each point to the first face (from index `first`) it lies outside of.
  void assign(const std::vector<int>& points, size_t first) {
    for (const int i : points)
      for (size_t f = first; f < faces_.size(); ++f)
        if (faces_[f].alive && distance(faces_[f], i) > eps_) {
          faces_[f].outside.push_back(i);
          break;
        }
  }

  void expand() {
    for (size_t fi = 0; fi < faces_.size(); ++fi) {
      if (!faces_[fi].alive || faces_[fi].outside.empty()) continue;
      const Face& f = faces_[fi];
      const int apex = *std::max_element(f.outside.begin(), f.outside.end(), [&](int x, int y) {
        return distance(f, x) < distance(f, y);
      });
      addApex(static_cast<int>(fi), apex);
    }
  }

  void addApex(int start, int apex) {
    ++stamp_;
    std::vector<int> visible = {start};
    std::vector<std::pair<int, int>> horizon;
    mark_[start] = stamp_;
    for (size_t k = 0; k < visible.size(); ++k) {
      const Face& f = faces_[visible[k]];
      for (int e = 0; e < 3; ++e) {
        const int u = f.v[e], v = f.v[(e + 1) % 3];
        const int g = edges_.at(edgeKey(v, u));
        if (mark_[g] == stamp_) continue;
        if (distance(faces_[g], apex) > eps_) {
          mark_[g] = stamp_;
          visible.push_back(g);
        } else {
          horizon.emplace_back(u, v);
        }
      }
    }
    std::vector<int> orphans;
    for (const int id : visible) {
      Face& f = faces_[id];
      f.alive = false;
      for (const int i : f.outside)
        if (i != apex) orphans.push_back(i);
      f.outside.clear();
      for (int e = 0; e < 3; ++e) edges_.erase(edgeKey(f.v[e], f.v[(e + 1) % 3]));
    }
    const size_t first_new = faces_.size();
    for (const auto& [u, v] : horizon) addFace(u, v, apex);
    assign(orphans, first_new);
  }
};

double cross(const cv::Point2d& o, const cv::Point2d& a, const cv::Point2d& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

}  // namespace

double convexHullVolume(const std::vector<cv::Point3d>& points) {
  if (points.size() < 4) return 0;
  cv::Point3d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const cv::Point3d extent = hi - lo;
  const double eps = 1e-9 * (std::abs(extent.x) + std::abs(extent.y) + std::abs(extent.z) +
                             std::abs(hi.x) + std::abs(hi.y) + std::abs(hi.z));
  return QuickHull(points, eps).volume();
}

double convexHullArea(const std::vector<cv::Point2d>& points) {
  if (points.size() < 3) return 0;
  std::vector<cv::Point2d> p = points;
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  // Andrew's monotone chain.
  std::vector<cv::Point2d> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  double area = 0;
  for (size_t i = 0; i + 1 < k; ++i) area += hull[i].x * hull[i + 1].y - hull[i + 1].x * hull[i].y;
  return std::abs(area) / 2;
}

}  // namespace lapar
