#include "gaitkit/sim/support.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace gaitkit::sim {

namespace {
double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}
// The closest point of the segment [a, b] to p: a + t (b - a), t in [0, 1].
double closest_on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  if (l2 == 0) return 0;
  return std::clamp((p - a).dot(d) / l2, 0.0, 1.0);
}
struct BoundaryPoint {
  std::size_t edge = 0;  ///< from v[edge] to v[edge + 1]
  double t = 0;
  Eigen::Vector2d point;
};
// The point of the closed polyline through v (at least one vertex) closest to p.
BoundaryPoint closest_on_boundary(const std::vector<Eigen::Vector2d>& v, const Eigen::Vector2d& p) {
  BoundaryPoint best{0, 0, v[0]};
  double dmin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d& a = v[i];
    const Eigen::Vector2d& b = v[(i + 1) % v.size()];
    const double t = closest_on_segment(a, b, p);
    const Eigen::Vector2d c = a + t * (b - a);
    const double d = (c - p).norm();
    if (d < dmin) dmin = d, best = {i, t, c};
  }
  return best;
}
}  // namespace

Polygon Polygon::hull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return (a - b).norm() == 0; }), pts.end());
  Polygon poly;
  if (pts.size() < 3) {
    poly.v_ = pts;
    return poly;
  }
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  poly.v_ = h;
  return poly;
}

Polygon Polygon::rectangle(const Eigen::Vector2d& origin, double yaw, double bx0, double bx1, double by0, double by1) {
  const Eigen::Rotation2Dd R(yaw);
  return hull({origin + R * Eigen::Vector2d(bx0, by0), origin + R * Eigen::Vector2d(bx1, by0),
               origin + R * Eigen::Vector2d(bx1, by1), origin + R * Eigen::Vector2d(bx0, by1)});
}

bool Polygon::inside(const Eigen::Vector2d& p) const {
  const std::size_t n = v_.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (cross(v_[i], v_[(i + 1) % n], p) < 0) return false;
  return true;
}

bool Polygon::contains(const Eigen::Vector2d& p, double margin) const {
  return inside(p) || signed_distance(p) <= margin;  // (inside: no distance needed)
}

double Polygon::signed_distance(const Eigen::Vector2d& p) const {
  if (v_.empty()) return std::numeric_limits<double>::infinity();
  const double d = (closest_on_boundary(v_, p).point - p).norm();
  return inside(p) ? -d : d;
}

Eigen::Vector2d Polygon::project(const Eigen::Vector2d& p) const {
  if (v_.empty() || inside(p)) return p;
  return closest_on_boundary(v_, p).point;
}

Affine2 Polygon::projection_at(const Eigen::Vector2d& p) const {
  Affine2 m;
  if (v_.empty() || inside(p)) return m;
  const BoundaryPoint c = closest_on_boundary(v_, p);
  const Eigen::Vector2d a = v_[c.edge], d = v_[(c.edge + 1) % v_.size()] - a;
  if (c.t > 0 && c.t < 1) {  // on the edge: q -> a + (q - a).d / |d|^2 d
    m.A = d * d.transpose() / d.squaredNorm();
    m.b = a - m.A * a;
  } else {  // at a vertex
    m.A.setZero();
    m.b = c.point;
  }
  return m;
}

double Polygon::overlap_depth(const Polygon& other) const {
  if (v_.size() < 3 || other.v_.size() < 3) return -std::numeric_limits<double>::infinity();
  double depth = std::numeric_limits<double>::infinity();
  for (const Polygon* poly : {this, &other})
    for (std::size_t i = 0; i < poly->v_.size(); ++i) {
      const Eigen::Vector2d e = poly->v_[(i + 1) % poly->v_.size()] - poly->v_[i];
      const Eigen::Vector2d n = Eigen::Vector2d(-e.y(), e.x()).normalized();
      double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
      int k = 0;
      for (const Polygon* q : {this, &other}) {
        for (const auto& v : q->v_) lo[k] = std::min(lo[k], n.dot(v)), hi[k] = std::max(hi[k], n.dot(v));
        ++k;
      }
      depth = std::min(depth, std::min(hi[0], hi[1]) - std::max(lo[0], lo[1]));
    }
  return depth;
}

}  // namespace gaitkit::sim
