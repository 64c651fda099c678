// Planar objects: validation (convex, counter-clockwise, horizontal bottom face,
// COM inside) and the derived quantities of the spec: pivot, tumble angle, ell.
#include "exemplar/common/object.hpp"
#include "exemplar/common/geometry.hpp"

#include <cmath>
#include <sstream>

namespace exemplar {

Vec2 Object::edge_start(int edge) const { return vertices[static_cast<size_t>(edge)]; }

Vec2 Object::edge_vector(int edge) const {
  const size_t n = vertices.size();
  const size_t i = static_cast<size_t>(edge);
  return vertices[(i + 1) % n] - vertices[i];
}

Vec2 Object::inward_normal(int edge) const {
  const Vec2 e = edge_vector(edge).normalized();
  return Vec2(-e.y(), e.x());  // CCW polygon: the interior is on the left
}

Vec2 Object::point_on_edge(int edge, double u) const {
  return edge_start(edge) + u * edge_vector(edge);
}

double Object::area() const { return polygon_area(vertices); }

namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

Object make_object(std::vector<Vec2> vertices, std::optional<Vec2> com) {
  const size_t n = vertices.size();
  if (n < 3) throw InputError("vertices", "a polygon needs at least 3 vertices, got " + std::to_string(n));
  for (size_t i = 0; i < n; ++i)
    if (!vertices[i].allFinite())
      throw InputError("vertices", "vertex " + std::to_string(i) + " is not finite");

  // Scale for tolerances: the bounding-box diagonal.
  Vec2 lo = vertices[0], hi = vertices[0];
  for (const Vec2& v : vertices) { lo = lo.cwiseMin(v); hi = hi.cwiseMax(v); }
  const double size = (hi - lo).norm();
  const double tol = 1e-9 * std::max(size, 1e-300);

  const double area = polygon_area(vertices);
  if (!(std::abs(area) > 1e-12 * size * size) || size == 0.0)
    throw InputError("vertices", "polygon has zero area");
  if (area < 0) throw InputError("vertices", "vertices are clockwise; give them counter-clockwise");

  for (size_t i = 0; i < n; ++i) {
    const Vec2 a = vertices[i], b = vertices[(i + 1) % n], c = vertices[(i + 2) % n];
    if ((b - a).norm() <= tol)
      throw InputError("vertices", "vertices " + std::to_string(i) + " and " +
                                       std::to_string((i + 1) % n) + " coincide");
    const double turn = cross2(b - a, c - b);
    if (turn < -tol * size)
      throw InputError("vertices", "polygon is not convex at vertex " + std::to_string((i + 1) % n));
  }
  // Convex turns everywhere but the polygon could still wind twice (a star): the
  // total turning of a simple convex polygon is exactly one revolution.
  double turning = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec2 e0 = vertices[(i + 1) % n] - vertices[i];
    const Vec2 e1 = vertices[(i + 2) % n] - vertices[(i + 1) % n];
    turning += std::atan2(cross2(e0, e1), e0.dot(e1));
  }
  if (std::abs(turning - 2 * M_PI) > 1e-6)
    throw InputError("vertices", "polygon is not simple (it winds more than once)");

  // Bottom face: an edge lying on y = min y. The pivot is its left end.
  int pivot = -1;
  for (size_t i = 0; i < n; ++i) {
    const Vec2 a = vertices[i], b = vertices[(i + 1) % n];
    if (std::abs(a.y() - lo.y()) <= tol && std::abs(b.y() - lo.y()) <= tol && b.x() > a.x()) {
      // CCW: the bottom edge runs left to right; its start is the left end. With
      // collinear vertices on the bottom, the leftmost start wins.
      if (pivot < 0 || a.x() < vertices[static_cast<size_t>(pivot)].x()) pivot = static_cast<int>(i);
    }
  }
  if (pivot < 0)
    throw InputError("vertices", "no horizontal bottom face: two consecutive vertices must lie on y = min y (" +
                                     fmt(lo.y()) + ")");

  Object obj;
  obj.vertices = std::move(vertices);
  obj.pivot_index = pivot;

  if (com) {
    if (!com->allFinite()) throw InputError("com", "not finite");
    for (size_t i = 0; i < n; ++i) {
      const Vec2 a = obj.vertices[i], b = obj.vertices[(i + 1) % n];
      if (cross2(b - a, *com - a) <= tol * (b - a).norm())
        throw InputError("com", "centre of mass (" + fmt(com->x()) + ", " + fmt(com->y()) +
                                    ") is not inside the polygon");
    }
    obj.com = *com;
  } else {
    obj.com = polygon_centroid(obj.vertices);
  }

  // Tumble angle: exterior angle at the pivot, between the incoming edge (the face
  // that lands) and the outgoing bottom edge.
  const size_t p = static_cast<size_t>(pivot);
  const Vec2 e_in = obj.vertices[p] - obj.vertices[(p + n - 1) % n];
  const Vec2 e_out = obj.vertices[(p + 1) % n] - obj.vertices[p];
  obj.tumble_angle = std::atan2(cross2(e_in, e_out), e_in.dot(e_out));
  if (!(obj.tumble_angle > 1e-9))
    throw InputError("vertices", "the face before the pivot is collinear with the bottom face (tumble angle 0)");
  obj.ell = (obj.com - obj.pivot()).norm();
  return obj;
}

}  // namespace exemplar
