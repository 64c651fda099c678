// Qhull wrapper: reentrant API, one qhT per call, so it is thread-safe and leaves
// no global state. Flat (rank-deficient) inputs are handled before Qhull sees
// them, since Qhull refuses a flat initial simplex.
#include "hull.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <Eigen/SVD>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace exemplar {

namespace {

// Qhull writes diagnostics to a FILE*; keep them out of the CLI's one-line errors.
FILE* qhull_sink() {
  static FILE* sink = std::fopen("/dev/null", "w");
  return sink ? sink : stderr;
}

// Full-dimensional hull with Qhull. Coplanar facets are merged (Qhull's default
// for dims 2-4); the spec allows merged or kept facets.
std::vector<Hyperplane> qhull_facets(const Eigen::MatrixXd& pts) {
  const int dim = static_cast<int>(pts.rows());
  const int count = static_cast<int>(pts.cols());
  std::vector<coordT> coords(static_cast<size_t>(dim) * static_cast<size_t>(count));
  for (int j = 0; j < count; ++j)
    for (int k = 0; k < dim; ++k) coords[static_cast<size_t>(j * dim + k)] = pts(k, j);

  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, qhull_sink());
  char options[] = "qhull";
  const int code = qh_new_qhull(qh, dim, count, coords.data(), False, options, nullptr, qhull_sink());
  std::vector<Hyperplane> out;
  if (code == 0) {
    facetT* facet;
    FORALLfacets {
      Hyperplane h;
      h.n.resize(dim);
      for (int k = 0; k < dim; ++k) h.n(k) = facet->normal[k];
      h.d = std::max(0.0, -facet->offset);
      out.push_back(std::move(h));
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (code != 0) throw std::runtime_error("qhull failed with code " + std::to_string(code));
  return out;
}

}  // namespace

std::vector<Hyperplane> convex_hull_facets(const Eigen::MatrixXd& points) {
  const Eigen::Index dim = points.rows();
  Eigen::MatrixXd pts(dim, points.cols() + 1);
  pts << Eigen::VectorXd::Zero(dim), points;

  Eigen::JacobiSVD<Eigen::MatrixXd> svd(pts, Eigen::ComputeFullU);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double scale = sv.size() ? sv(0) : 0.0;
  Eigen::Index rank = 0;
  while (rank < sv.size() && sv(rank) > 1e-10 * std::max(scale, 1e-300)) ++rank;

  if (rank == dim) return qhull_facets(pts);

  // Flat hull: work in the span U_r, lift the facets back, add +/- complement.
  const Eigen::MatrixXd basis = svd.matrixU().leftCols(rank);
  std::vector<Hyperplane> out;
  if (rank >= 2) {
    for (Hyperplane& h : qhull_facets(basis.transpose() * pts)) out.push_back({basis * h.n, h.d});
  } else if (rank == 1) {
    const Eigen::VectorXd proj = basis.transpose() * pts;  // 1 x N
    out.push_back({basis.col(0), std::max(0.0, proj.maxCoeff())});
    out.push_back({-basis.col(0), std::max(0.0, -proj.minCoeff())});
  }
  for (Eigen::Index k = rank; k < dim; ++k) {
    out.push_back({svd.matrixU().col(k), 0.0});
    out.push_back({-svd.matrixU().col(k), 0.0});
  }
  return out;
}

}  // namespace exemplar
