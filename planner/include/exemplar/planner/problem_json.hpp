// JSON faces of the region planner: PROBLEM.json and POINTS.json in, the
// regions/beta/sweep documents out (shapes in planner/README.md),
// and the region problem of a demonstration and a target.
#pragma once

#include "exemplar/common/demonstration.hpp"
#include "exemplar/common/json_fields.hpp"
#include "exemplar/planner/regions.hpp"

#include <string>
#include <utility>
#include <vector>

namespace exemplar {

// Parses and validates a PROBLEM.json document. Throws InputError whose field is
// the JSON path of the offending value. Unknown keys are reported in `warnings`.
Problem parse_problem(const Json& doc, std::vector<std::string>* warnings = nullptr);

// POINTS.json: a list of {"edge": i, "u": u} on the target.
std::vector<EdgePoint> parse_points(const Json& doc, const Object& target);

// beta as JSON: a number, or "+inf" / "-inf".
Json beta_json(double beta);
Json beta_json(const std::optional<double>& beta);

Json regions_json(const Problem& problem, const RegionResult& result, Select select);
Json object_json(const Object& obj);

// The region problem of a demonstration adapted to a target (frictions: the
// target's when it gives them, else the demonstration's).
Problem region_problem(const Demonstration& demo, const Target& target, double beta);

}  // namespace exemplar
