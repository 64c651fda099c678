// Public API of the planar contact-region planner (Pollard & Hodgins, Secs 3.1-3.3,
// Eqs 1-12; conventions in docs/planar-regions.md). From the contacts of one
// demonstration, compute on a new object the independent contact regions in which
// one contact each is guaranteed to do the task with at most 1/beta times the
// example's contact force.
#pragma once

#include "exemplar/common/object.hpp"

#include <optional>
#include <string>
#include <vector>

namespace exemplar {

struct ContactSpec {
  std::string name;
  int edge = 0;   // edge of the example object
  double u = 0;   // parameter on that edge, 0..1
};

struct Problem {
  Object example;
  std::vector<ContactSpec> contacts;  // the demonstration's hand contacts
  Object target;
  double mu_hand = 0.5;
  double mu_ground = 6.0;
  double beta = 0.5;    // quality parameter, (0, 1]
  bool ground = true;   // false: a pure grasp of the hands alone (spec's Fig 7 case)
};

enum class Select { Nearest, Center };

struct Interval {
  int edge;
  double u0, u1;
};

// Length (m) of intervals on `obj`'s edges.
double interval_length(const Object& obj, const Interval& iv);
double region_length(const Object& obj, const std::vector<Interval>& intervals);

struct Chosen {
  int edge;
  double u;
  Vec2 point;
};

struct ContactRegion {
  std::string name;
  std::vector<Interval> intervals;  // at most one per target edge, in edge order
  std::optional<Chosen> chosen;     // empty when the region is empty
  Vec2 mapped_example;              // the example contact scaled onto the target
};

// One facet of an example grasp's wrench hull (Eq 7), adjusted to the task (Eq 3).
struct Facet {
  Vec3 n;         // outward unit normal
  double d;       // distance from the origin, >= 0
  double dprime;  // Eq 3
};

// An example grasp: hands (+ the ground cone at one extreme of the motion).
struct ExampleGrasp {
  std::string name;           // "start", "end" or "grasp"
  double theta = 0.0;         // orientation of the example's ground cone (rad)
  std::vector<Facet> facets;
  double fmax = 0.0;          // Eq 4
  // rho[i][l]: facets touching pyramid edge l of contact i (Eq 8); contact index
  // i == contacts.size() is the ground.
  std::vector<std::vector<std::vector<int>>> rho;
};

struct RegionResult {
  bool feasible = false;
  std::vector<ExampleGrasp> grasps;
  std::optional<double> ground_beta;  // empty for a pure grasp
  std::vector<ContactRegion> contacts;
};

// The role-preserving planner of one problem. Construction builds the example
// grasps (hulls, rho, d', F_max) and throws InputError("example", ...) when an
// example grasp cannot resist the task.
class RegionPlanner {
 public:
  explicit RegionPlanner(Problem problem);

  const Problem& problem() const { return problem_; }
  const std::vector<ExampleGrasp>& grasps() const { return grasps_; }

  // beta_i of hand contact `contact` placed on target edge `edge` at `u` (min over
  // pyramid edges and example grasps). +/-infinity per the spec.
  double hand_beta(size_t contact, int edge, double u) const;
  // beta of the target's ground cones against the example's (empty if no ground).
  std::optional<double> ground_beta() const;
  // Exact set {u in [1e-6, 1-1e-6] : hand_beta >= quality} on one edge.
  std::optional<Interval> hand_interval(size_t contact, int edge) const;

  RegionResult regions(Select select = Select::Nearest) const;

 private:
  Problem problem_;
  std::vector<ExampleGrasp> grasps_;
};

// Candidates closer than this (in u) to a vertex are not candidates.
constexpr double kVertexMargin = 1e-6;

}  // namespace exemplar
