// Convex hull of a point set containing the origin, as hyperplanes n.x <= d
// (Eqs 1 and 7), computed by Qhull's reentrant C API (libqhull_r).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace exemplar {

struct Hyperplane {
  Eigen::VectorXd n;  // outward unit normal
  double d;           // offset, >= 0 because the origin is in the hull
};

// `points` holds one point per column (2 or 3 rows); the origin is added. When
// the points span fewer dimensions than the space, the hull is computed in their
// span and the orthogonal complement contributes the facet pairs +/-e with d = 0
// (the hull is flat: it resists nothing out of its span).
std::vector<Hyperplane> convex_hull_facets(const Eigen::MatrixXd& points);

}  // namespace exemplar
