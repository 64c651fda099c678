// Exact contact geometry for the two contacts that matter most, written here
// rather than taken from ODE's general convex colliders (which, with libccd,
// give one approximate point per pair): hand sphere against the box prism (one
// point, exact normal and depth), and box prism against the table top (every
// corner below it, so a box resting on a face gets all its corners, and where
// such a face overhangs the table, the points where its edges cross the table's edge).
#pragma once

#include "box_prism.hpp"
#include "table.hpp"

#include <Eigen/Geometry>

#include <optional>
#include <vector>

namespace exemplar::sim {

struct ContactPoint {
  Eigen::Vector3d position;  // world, on the box's surface
  Eigen::Vector3d normal;    // world, unit, pointing out of the box (hand) / out of the table (table)
  double depth = 0;          // m, > 0: penetration
};

// The sphere's contact with the prism at `pose` (object frame -> world), if
// they overlap; the normal points from the box towards the sphere's centre.
std::optional<ContactPoint> sphere_prism_contact(const Eigen::Vector3d& center, double radius, const BoxPrism& prism,
                                                 const Eigen::Isometry3d& pose);

// Signed distance from a point to the prism's surface (negative inside).
double prism_signed_distance(const Eigen::Vector3d& point, const BoxPrism& prism, const Eigen::Isometry3d& pose);

// One contact per prism corner below the table top and above its extent, and
// one where a prism edge below the top crosses the table's boundary (the
// table's edge holding a box that overhangs it); the normal is world +z (out
// of the table, into the box).
std::vector<ContactPoint> prism_table_contacts(const BoxPrism& prism, const Eigen::Isometry3d& pose,
                                               const TableTop& table);

}  // namespace exemplar::sim
