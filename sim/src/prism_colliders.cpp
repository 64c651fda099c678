// Sphere-prism and prism-table contacts (see prism_colliders.hpp).
#include "prism_colliders.hpp"

#include <algorithm>
#include <cmath>

namespace exemplar::sim {
namespace {

Eigen::Vector2d closest_on_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return a + t * ab;
}

}  // namespace

std::optional<ContactPoint> sphere_prism_contact(const Eigen::Vector3d& center, double radius, const BoxPrism& prism,
                                                 const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d c = pose.inverse() * center;
  const Eigen::Vector2d c2(c.x(), c.y());
  const double h = 0.5 * prism.depth;
  const size_t n = prism.polygon.size();

  // Signed distances to the side faces and the two caps (faces n and n + 1).
  double best = -INFINITY;
  size_t face = 0;
  bool inside_2d = true;
  for (size_t i = 0; i < n; ++i) {
    const double s = prism.normals[i].dot(c2) - prism.offsets[i];
    if (s > 0) inside_2d = false;
    if (s > best) { best = s; face = i; }
  }
  const double s_bottom = -c.z() - h, s_top = c.z() - h;
  if (s_bottom > best) { best = s_bottom; face = n; }
  if (s_top > best) { best = s_top; face = n + 1; }

  Eigen::Vector3d q, normal;
  double depth;
  if (best <= 0) {  // centre inside: push out through the nearest face
    normal = face < n ? Eigen::Vector3d(prism.normals[face].x(), prism.normals[face].y(), 0)
                      : Eigen::Vector3d(0, 0, face == n ? -1 : 1);
    q = c - best * normal;
    depth = radius - best;
  } else {
    Eigen::Vector2d q2 = c2;
    if (!inside_2d) {
      double d2 = INFINITY;
      for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d p = closest_on_segment(c2, prism.polygon[i], prism.polygon[(i + 1) % n]);
        const double d = (p - c2).squaredNorm();
        if (d < d2) { d2 = d; q2 = p; }
      }
    }
    q = Eigen::Vector3d(q2.x(), q2.y(), std::clamp(c.z(), -h, h));
    const double dist = (c - q).norm();
    if (dist >= radius) return std::nullopt;
    normal = (c - q) / dist;
    depth = radius - dist;
  }
  ContactPoint cp;
  cp.position = pose * q;
  cp.normal = pose.linear() * normal;
  cp.depth = depth;
  return cp;
}

double prism_signed_distance(const Eigen::Vector3d& point, const BoxPrism& prism, const Eigen::Isometry3d& pose) {
  constexpr double kFar = 1e3;  // a sphere this large around the point always overlaps: depth = kFar - distance
  return kFar - sphere_prism_contact(point, kFar, prism, pose)->depth;
}

std::vector<ContactPoint> prism_table_contacts(const BoxPrism& prism, const Eigen::Isometry3d& pose,
                                               const TableTop& table) {
  std::vector<ContactPoint> out;
  const std::vector<Eigen::Vector3d> corners = prism.corners();
  std::vector<Eigen::Vector3d> world(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) world[i] = pose * corners[i];
  auto below = [&](const Eigen::Vector3d& p) { return table.height - p.z(); };
  for (const Eigen::Vector3d& p : world)
    if (below(p) > 0 && table.contains(p.x(), p.y())) out.push_back({p, Eigen::Vector3d::UnitZ(), below(p)});
  // Where a prism edge below the top runs off the table, the table's edge holds
  // it there: a contact where it crosses the boundary. Without these a box
  // resting with one bottom corner a centimetre past the table's edge kept three
  // corner contacts and tipped about their diagonal (-5.6 deg within 0.4 s, the
  // 200-object campaign's seed 1218: 4 runs failed so).
  const size_t n = prism.polygon.size();
  auto edge = [&](size_t a, size_t b) {
    const Eigen::Vector3d &pa = world[a], &pb = world[b];
    if (!(below(pa) > 0 && below(pb) > 0) || table.contains(pa.x(), pa.y()) == table.contains(pb.x(), pb.y())) return;
    const Eigen::Vector3d& in = table.contains(pa.x(), pa.y()) ? pa : pb;
    const Eigen::Vector3d& off = table.contains(pa.x(), pa.y()) ? pb : pa;
    double s = 1.0;  // the first boundary the segment from `in` to `off` crosses, as a fraction of it
    for (int axis = 0; axis < 2; ++axis) {
      const double d = off(axis) - in(axis);
      if (d > 0 && off(axis) > table.hi(axis)) s = std::min(s, (table.hi(axis) - in(axis)) / d);
      if (d < 0 && off(axis) < table.lo(axis)) s = std::min(s, (table.lo(axis) - in(axis)) / d);
    }
    const Eigen::Vector3d p = in + s * (off - in);
    out.push_back({p, Eigen::Vector3d::UnitZ(), below(p)});
  };
  for (size_t i = 0; i < n; ++i) {
    edge(i, (i + 1) % n);          // the end faces' outlines
    edge(n + i, n + (i + 1) % n);
    edge(i, n + i);                // along the depth
  }
  return out;
}

}  // namespace exemplar::sim
