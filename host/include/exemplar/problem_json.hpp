// JSON faces of the region planner: PROBLEM.json and POINTS.json in, the
// regions/beta/sweep documents out (shapes in host/README.md).
#pragma once

#include "exemplar/regions.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace exemplar {

using Json = nlohmann::json;

// Parses and validates a PROBLEM.json document. Throws InputError whose field is
// the JSON path of the offending value. Unknown keys are reported in `warnings`.
Problem parse_problem(const Json& doc, std::vector<std::string>* warnings = nullptr);

// Reads a file as JSON; a missing file or bad syntax throws InputError(path, ...).
Json read_json_file(const std::string& path);

struct EdgePoint {
  int edge;
  double u;
};
// POINTS.json: a list of {"edge": i, "u": u} on the target.
std::vector<EdgePoint> parse_points(const Json& doc, const Object& target);

// beta as JSON: a number, or "+inf" / "-inf".
Json beta_json(double beta);
Json beta_json(const std::optional<double>& beta);

Json regions_json(const Problem& problem, const RegionResult& result, Select select);
Json object_json(const Object& obj);

}  // namespace exemplar
