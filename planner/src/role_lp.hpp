// The small linear programs of Eqs 9-11, solved exactly.
//
// A candidate contact's wrenches form the segment a + sigma s, sigma in [lo, hi]
// (the convex combinations of its two pyramid edges; lo == hi == 0 without
// friction), so Eqs 9-11 are an LP in (sigma, b) and, on one edge where the
// wrench is affine in (u, sigma), the region is the projection onto u of a
// polygon in (u, sigma). Both are solved in closed form here instead of by a
// general LP solver: the LP has one free variable, the results are exact to
// rounding (the spec compares to 1e-6, the issue asks endpoints to 1e-9), and a
// whole `regions` call stays in microseconds. NLopt has no LP method, and its
// local optimisers would only meet a tolerance.
#pragma once

#include "exemplar/planner/regions.hpp"
#include "wrench.hpp"

#include <optional>
#include <utility>
#include <vector>

namespace exemplar {

// d' below this is zero: its facet is a hard constraint (g'.n >= 0), not a bound on b.
constexpr double kDprimeZero = 1e-12;

// beta_{i,l} = max b s.t. (a + sigma s).n_j >= b d'_j / fmax for j in rho, sigma in
// [lo, hi]. +inf when rho is empty or every d'_j is zero and the system is
// feasible, -inf when infeasible.
double role_beta(const Vec3& a, const Vec3& s, double lo, double hi, const std::vector<Facet>& facets,
                 const std::vector<int>& rho, double fmax);

// {u in [umin, umax] : exists sigma in [lo, hi] with w(u, sigma).n_j >= quality d'_j / fmax
// for all j in rho}: an interval, or nothing.
std::optional<std::pair<double, double>> role_interval(const EdgeWrench& w, double lo, double hi,
                                                       const std::vector<Facet>& facets,
                                                       const std::vector<int>& rho, double fmax,
                                                       double quality, double umin, double umax);

}  // namespace exemplar
