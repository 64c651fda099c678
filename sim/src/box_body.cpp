// BoxBody: placement, ODE body and convex geom of the prism, pose read-out.
#include "box_body.hpp"

#include <algorithm>
#include <cmath>

namespace exemplar::sim {

Eigen::Isometry3d box_rest_pose(const Scene& scene, const BoxPrism& prism, const BoxPlacement& pl) {
  Eigen::Matrix3d rest;
  rest.col(0) = scene.plane_x;
  rest.col(1) = scene.up;
  rest.col(2) = scene.axis;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(pl.yaw, scene.up).toRotationMatrix() * rest *
                            Eigen::AngleAxisd(pl.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d pivot = scene.pivot + pl.along * scene.plane_x + pl.across * scene.axis;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = pivot - r * Eigen::Vector3d(prism.pivot.x(), prism.pivot.y(), 0);
  double lowest = INFINITY;
  for (const Eigen::Vector3d& c : prism.corners()) lowest = std::min(lowest, (t * c).dot(scene.up));
  t.translation() += (scene.table_height - lowest) * scene.up;
  return t;
}

double box_theta(const Scene& scene, const Eigen::Matrix3d& orientation) {
  // The tumble plane's horizontal direction for this box: up x (its own tumble
  // axis), which is the scene's plane_x for an unyawed box and turns with a yaw.
  const Eigen::Vector3d x = orientation.col(0), z = orientation.col(2);
  Eigen::Vector3d h = scene.up.cross(z);
  h = h.norm() > 1e-6 ? h.normalized() : scene.plane_x;
  return std::atan2(x.dot(scene.up), x.dot(h));
}

BoxBody::BoxBody(dWorldID world, const BoxPrism& prism, const Scene& scene, const Eigen::Isometry3d& pose)
    : prism_(prism), scene_(scene) {
  body_ = dBodyCreate(world);
  dMass m;
  const Eigen::Matrix3d& I = prism_.inertia;
  dMassSetParameters(&m, prism_.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  dBodySetMass(body_, &m);
  dBodySetGyroscopicMode(body_, 1);
  const Eigen::Vector3d& p = pose.translation();
  dBodySetPosition(body_, p.x(), p.y(), p.z());
  const Eigen::Matrix3d& r = pose.linear();
  dMatrix3 rm = {r(0, 0), r(0, 1), r(0, 2), 0, r(1, 0), r(1, 1), r(1, 2), 0, r(2, 0), r(2, 1), r(2, 2), 0};
  dBodySetRotation(body_, rm);

  // Convex geom: n side faces, then the caps at z = -depth/2 and +depth/2.
  const size_t n = prism_.polygon.size();
  const double h = 0.5 * prism_.depth;
  for (const Eigen::Vector3d& c : prism_.corners()) points_.insert(points_.end(), {c.x(), c.y(), c.z()});
  for (size_t i = 0; i < n; ++i) {
    planes_.insert(planes_.end(), {prism_.normals[i].x(), prism_.normals[i].y(), 0, prism_.offsets[i]});
    const unsigned a = static_cast<unsigned>(i), b = static_cast<unsigned>((i + 1) % n), u = static_cast<unsigned>(n);
    polygons_.insert(polygons_.end(), {4u, a, b, u + b, u + a});  // CCW seen from outside
  }
  planes_.insert(planes_.end(), {0, 0, -1, h, 0, 0, 1, h});
  polygons_.push_back(static_cast<unsigned>(n));
  for (size_t i = n; i-- > 0;) polygons_.push_back(static_cast<unsigned>(i));
  polygons_.push_back(static_cast<unsigned>(n));
  for (size_t i = 0; i < n; ++i) polygons_.push_back(static_cast<unsigned>(n + i));
  geom_ = dCreateConvex(nullptr, planes_.data(), static_cast<unsigned>(n + 2), points_.data(),
                        static_cast<unsigned>(2 * n), polygons_.data());
  dGeomSetBody(geom_, body_);
}

BoxBody::~BoxBody() {
  dGeomDestroy(geom_);
  dBodyDestroy(body_);
}

Eigen::Isometry3d BoxBody::pose() const {
  const dReal* p = dBodyGetPosition(body_);
  const dReal* r = dBodyGetRotation(body_);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  t.linear() << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
  return t;
}

Eigen::Vector3d BoxBody::linear_velocity() const {
  const dReal* v = dBodyGetLinearVel(body_);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Vector3d BoxBody::angular_velocity() const {
  const dReal* w = dBodyGetAngularVel(body_);
  return Eigen::Vector3d(w[0], w[1], w[2]);
}

Eigen::Vector3d BoxBody::pivot_world() const {
  return pose() * Eigen::Vector3d(prism_.pivot.x(), prism_.pivot.y(), 0);
}

}  // namespace exemplar::sim
