// Helpers shared by the exemplar-plan subcommands: atomic output, the venv's
// Python for plots, one-line errors.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace exemplar::cli {

// Writes `doc` to `path` (or stdout when empty) via a temporary file and rename,
// so a failure never leaves a half-written or clobbered file.
void write_json(const nlohmann::json& doc, const std::string& path);

// Runs `python -m module args...` with the project venv's interpreter
// ($EXEMPLAR_PYTHON overrides it). Throws std::runtime_error with the reason.
void run_python_module(const std::string& module, const std::vector<std::string>& args);

// A temporary file path for intermediate JSON (removed by the caller).
std::string temp_path(const std::string& suffix);

}  // namespace exemplar::cli
