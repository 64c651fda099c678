// Reading a strategy library (library.hpp, docs/strategy-library.md): every
// error names the file, then the field in it.
#include "exemplar/planner/library.hpp"

#include "exemplar/common/json_fields.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <set>

namespace exemplar {

namespace fs = std::filesystem;

namespace {

constexpr const char* kLibraryFormat = "exemplar-library";
constexpr const char* kDemoFormat = "exemplar-demonstration";

std::string normal(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

// Errors inside `path` name it before the field.
[[noreturn]] void rethrow_in(const std::string& path, const InputError& e) {
  if (e.field().rfind(path, 0) == 0) throw e;
  throw InputError(path + (e.field().empty() ? "" : ": " + e.field()), e.message());
}

std::string format_of(const Json& doc) {
  if (!doc.is_object() || !doc.contains("format") || !doc["format"].is_string()) return "";
  return doc["format"].get<std::string>();
}

Demonstration read_demonstration(const std::string& path, const Json& doc) {
  try {
    return parse_demonstration(doc);
  } catch (const InputError& e) {
    rethrow_in(path, e);
  }
}

Strategy demonstration_strategy(const std::string& path) {
  const Json doc = read_json_file(path);
  if (format_of(doc) == kLibraryFormat)
    throw InputError(path, "a library among several files: give several demonstration files, or one library");
  Strategy s;
  s.name = fs::path(path).stem().string();
  s.demonstration = normal(path);
  s.demo = read_demonstration(path, doc);
  if (doc.contains("description") && doc["description"].is_string()) s.description = doc["description"].get<std::string>();
  return s;
}

std::string string_field(const Json& obj, const char* key, const std::string& path, bool required) {
  if (!obj.contains(key)) {
    if (required) throw InputError(join(path, key), "missing");
    return "";
  }
  if (!obj[key].is_string()) throw InputError(join(path, key), std::string("expected a string, got ") + type_name(obj[key]));
  return obj[key].get<std::string>();
}

Library parse_library_file(const std::string& path, const Json& doc) {
  Library lib;
  lib.source = normal(path);
  try {
    require_object(doc, "");
    if (format_of(doc) != kLibraryFormat) throw InputError("format", std::string("expected \"") + kLibraryFormat + "\"");
    const Json& v = member(doc, "version", "");
    if (!v.is_number_integer() || v.get<int>() != 1)
      throw InputError("version", "unsupported version (this planner reads version 1)");
    lib.description = string_field(doc, "description", "", false);
    if (doc.contains("reference_half_diagonal_m")) {
      lib.reference_half_diagonal_m = number(doc["reference_half_diagonal_m"], "reference_half_diagonal_m");
      if (!(lib.reference_half_diagonal_m > 0)) throw InputError("reference_half_diagonal_m", "must be > 0");
    }
    std::optional<double> target_mu;
    if (doc.contains("target_mu_hand")) {
      target_mu = number(doc["target_mu_hand"], "target_mu_hand");
      if (!(*target_mu >= 0)) throw InputError("target_mu_hand", "friction coefficient must be >= 0");
    }
    const Json& list = member(doc, "strategies", "");
    if (!list.is_array()) throw InputError("strategies", std::string("expected a list, got ") + type_name(list));
    if (list.empty()) throw InputError("strategies", "a library needs at least one strategy");
    std::set<std::string> names;
    const fs::path dir = fs::path(path).parent_path();
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string at = "strategies[" + std::to_string(i) + "]";
      require_object(list[i], at);
      Strategy s;
      s.name = string_field(list[i], "name", at, true);
      if (s.name.empty()) throw InputError(at + ".name", "must not be empty");
      if (!names.insert(s.name).second) throw InputError(at + ".name", "duplicate strategy name '" + s.name + "'");
      const std::string rel = string_field(list[i], "demonstration", at, true);
      s.description = string_field(list[i], "description", at, false);
      const fs::path demo_path = fs::path(rel).is_absolute() ? fs::path(rel) : dir / rel;
      s.demonstration = normal(demo_path);
      Json demo_doc;
      try {
        demo_doc = read_json_file(s.demonstration);
      } catch (const InputError& e) {
        throw InputError(at + ".demonstration", rel + ": " + e.message());
      }
      if (format_of(demo_doc) != kDemoFormat)
        throw InputError(at + ".demonstration", rel + ": format: expected \"" + kDemoFormat + "\"");
      try {
        s.demo = parse_demonstration(demo_doc);
      } catch (const InputError& e) {
        throw InputError(at + ".demonstration", rel + ": " + e.what());
      }
      lib.strategies.push_back(std::move(s));
    }
    lib.target_mu_hand = target_mu.value_or(lib.strategies.front().demo.mu_hand);
  } catch (const InputError& e) {
    rethrow_in(path, e);
  }
  return lib;
}

Library read_folder(const std::string& path) {
  const fs::path lib_json = fs::path(path) / "library.json";
  if (fs::exists(lib_json)) return parse_library_file(lib_json.string(), read_json_file(lib_json.string()));
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(path))
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  Library lib;
  lib.source = normal(path);
  for (const std::string& f : files) {
    const Json doc = read_json_file(f);
    if (format_of(doc) != kDemoFormat) continue;
    Strategy s;
    s.name = fs::path(f).stem().string();
    s.demonstration = normal(f);
    s.demo = read_demonstration(f, doc);
    if (doc.contains("description") && doc["description"].is_string()) s.description = doc["description"].get<std::string>();
    lib.strategies.push_back(std::move(s));
  }
  if (lib.strategies.empty())
    throw InputError(path, "no library.json and no \"exemplar-demonstration\" *.json in this folder");
  lib.target_mu_hand = lib.strategies.front().demo.mu_hand;
  return lib;
}

}  // namespace

Library read_library(const std::vector<std::string>& paths) {
  if (paths.empty()) throw InputError("DEMO", "no demonstration or library given");
  if (paths.size() == 1) {
    const std::string& p = paths[0];
    if (fs::is_directory(p)) return read_folder(p);
    const Json doc = read_json_file(p);
    if (format_of(doc) == kLibraryFormat) return parse_library_file(p, doc);
    Library lib;
    lib.source = normal(p);
    lib.single_demonstration = true;
    Strategy s = demonstration_strategy(p);
    lib.strategies.push_back(std::move(s));
    lib.target_mu_hand = lib.strategies.front().demo.mu_hand;
    return lib;
  }
  Library lib;
  std::set<std::string> names;
  for (const std::string& p : paths) {
    if (fs::is_directory(p)) throw InputError(p, "a folder among several files: give one library, or demonstration files");
    Strategy s = demonstration_strategy(p);
    if (!names.insert(s.name).second) throw InputError(p, "duplicate strategy name '" + s.name + "' (the file's name)");
    lib.source += (lib.source.empty() ? "" : " ") + normal(p);
    lib.strategies.push_back(std::move(s));
  }
  lib.target_mu_hand = lib.strategies.front().demo.mu_hand;
  return lib;
}

}  // namespace exemplar
