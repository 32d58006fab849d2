#pragma once
// Support polygons: the sole rectangles of the feet on the ground (yawed with their
// steps), their convex hull in double support, and the saturation of a commanded ZMP to
// the polygon (closest point).
#include <Eigen/Core>
#include <vector>

namespace gaitkit::sim {

/// An affine map of the plane, q = A p + b.
struct Affine2 {
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
};

/// A convex polygon, vertices counter-clockwise.
class Polygon {
 public:
  Polygon() = default;
  /// Convex hull of the points (Andrew's monotone chain).
  static Polygon hull(std::vector<Eigen::Vector2d> points);
  /// Rectangle [bx0, bx1] x [by0, by1] in a frame at `origin` rotated by `yaw`.
  static Polygon rectangle(const Eigen::Vector2d& origin, double yaw, double bx0, double bx1, double by0, double by1);
  const std::vector<Eigen::Vector2d>& vertices() const { return v_; }
  /// p inside or on the boundary (a proper polygon only: false with fewer than 3 vertices).
  bool inside(const Eigen::Vector2d& p) const;
  bool contains(const Eigen::Vector2d& p, double margin = 0) const;
  /// Signed distance: negative inside (distance to the boundary), positive outside.
  double signed_distance(const Eigen::Vector2d& p) const;
  /// The closest point of the polygon (p itself when inside).
  Eigen::Vector2d project(const Eigen::Vector2d& p) const;
  /// The projection about p as an affine map, project(q) = A q + b for q near p (to
  /// rounding): the identity inside, the orthogonal projection on the line of the edge
  /// p projects onto, or the constant vertex. A is the derivative of project at p (where
  /// it has one): what a model differentiated by autodiff needs (fit/residuals.h).
  Affine2 projection_at(const Eigen::Vector2d& p) const;
  /// How deep two polygons interpenetrate (separating-axis test: the smallest overlap of
  /// their projections on the edge normals of both); <= 0 when they do not intersect.
  double overlap_depth(const Polygon& other) const;

 private:
  std::vector<Eigen::Vector2d> v_;
};

}  // namespace gaitkit::sim
