// Typed access to JSON input with errors that name the offending field's path;
// shared by every reader of Exemplar's input files (demonstration, target,
// region problem), and reading a file as JSON.
#pragma once

#include "exemplar/common/input_error.hpp"
#include "exemplar/common/object.hpp"

#include <nlohmann/json.hpp>

#include <initializer_list>
#include <string>
#include <vector>

namespace exemplar {

using Json = nlohmann::json;

// Reads a file as JSON; a missing file or bad syntax throws InputError(path, ...).
Json read_json_file(const std::string& path);
// The same for text already read (`where` names it in the error).
Json parse_json_text(const std::string& text, const std::string& where);

const char* type_name(const Json& j);
double number(const Json& j, const std::string& path);
const Json& member(const Json& obj, const char* key, const std::string& path);
std::string join(const std::string& path, const char* key);
void require_object(const Json& j, const std::string& path);
void warn_unknown(const Json& obj, const std::string& path, const std::vector<std::string>& known,
                  std::vector<std::string>* warnings);
Vec2 point2(const Json& j, const std::string& path);
// A polygon object {"vertices", "com"}; `extra` keys are allowed beside them.
Object parse_object(const Json& j, const std::string& path, std::vector<std::string>* warnings,
                    std::initializer_list<const char*> extra = {"name", "mass", "depth"});
EdgePoint project_point(const Object& obj, const Vec2& p, const std::string& path);
int edge_index(const Json& j, const Object& obj, const std::string& path);
double edge_u(const Json& j, const std::string& path);
// {"edge", "u"} or {"point"} on `obj`.
EdgePoint parse_edge_point(const Json& c, const Object& obj, const std::string& path);

}  // namespace exemplar
