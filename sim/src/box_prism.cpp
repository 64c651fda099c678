// make_box_prism: area moments of the polygon about the COM (the standard
// shoelace sums), extruded to a 3-D inertia tensor.
#include "box_prism.hpp"

#include <stdexcept>

namespace exemplar::sim {

std::vector<Eigen::Vector3d> BoxPrism::corners() const {
  std::vector<Eigen::Vector3d> c;
  for (int side = 0; side < 2; ++side)
    for (const Eigen::Vector2d& p : polygon) c.emplace_back(p.x(), p.y(), side == 0 ? -0.5 * depth : 0.5 * depth);
  return c;
}

BoxPrism make_box_prism(const Body& body, double mass) {
  const Object& o = body.shape;
  BoxPrism b;
  b.depth = body.depth;
  b.mass = mass > 0 ? mass : body.mass;
  if (!(b.mass > 0) || !(b.depth > 0)) throw std::invalid_argument("box: mass and depth must be positive");
  const size_t n = o.vertices.size();
  for (const Eigen::Vector2d& v : o.vertices) b.polygon.push_back(v - o.com);
  b.com = o.com;
  b.pivot_index = o.pivot_index;
  b.pivot = b.polygon[static_cast<size_t>(o.pivot_index)];

  double area = 0, sxx = 0, syy = 0, sxy = 0;  // integrals of 1, x^2, y^2, xy over the polygon
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = b.polygon[i];
    const Eigen::Vector2d& q = b.polygon[(i + 1) % n];
    const double c = p.x() * q.y() - q.x() * p.y();
    area += 0.5 * c;
    sxx += c * (p.x() * p.x() + p.x() * q.x() + q.x() * q.x()) / 12.0;
    syy += c * (p.y() * p.y() + p.y() * q.y() + q.y() * q.y()) / 12.0;
    sxy += c * (p.x() * q.y() + 2 * p.x() * p.y() + 2 * q.x() * q.y() + q.x() * p.y()) / 24.0;
    const Eigen::Vector2d e = (q - p).normalized();
    b.normals.emplace_back(e.y(), -e.x());  // CCW: the outside is on the right
    b.offsets.push_back(b.normals.back().dot(p));
  }
  const double d = b.depth, rho = b.mass / (area * d);  // density
  const double zz = area * d * d * d / 12.0;            // integral of z^2 over the prism
  b.inertia << rho * (d * syy + zz), -rho * d * sxy, 0,  //
      -rho * d * sxy, rho * (d * sxx + zz), 0,           //
      0, 0, rho * d * (sxx + syy);
  return b;
}

}  // namespace exemplar::sim
