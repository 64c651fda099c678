// The planar object of a tumble (docs/planar-regions.md): a validated convex
// polygon in its resting pose with its centre of mass, pivot, tumble angle and
// torque scale, and a point on one of its edges.
#pragma once

#include "exemplar/common/geometry.hpp"
#include "exemplar/common/input_error.hpp"

#include <optional>
#include <vector>

namespace exemplar {

// A validated planar object: convex polygon, counter-clockwise, in its resting pose.
struct Object {
  std::vector<Vec2> vertices;  // vertex i and i+1 bound edge i
  Vec2 com;                    // centre of mass
  int pivot_index = 0;         // left end of the bottom face
  double tumble_angle = 0.0;   // Theta: pi minus the interior angle at the pivot (rad)
  double ell = 0.0;            // |com - pivot|, the torque scale

  const Vec2& pivot() const { return vertices[static_cast<size_t>(pivot_index)]; }
  size_t edge_count() const { return vertices.size(); }
  Vec2 edge_start(int edge) const;
  Vec2 edge_vector(int edge) const;         // vertex i+1 - vertex i
  Vec2 inward_normal(int edge) const;       // unit
  Vec2 point_on_edge(int edge, double u) const;
  double area() const;
};

// Validates and completes an object. `com` empty means the area centroid.
// Throws InputError with `field` set to "vertices" or "com".
Object make_object(std::vector<Vec2> vertices, std::optional<Vec2> com);

// A point on an object's edge: edge index and parameter u in [0, 1].
struct EdgePoint {
  int edge;
  double u;
};

}  // namespace exemplar
