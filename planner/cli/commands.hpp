// Subcommands of exemplar-plan that live in their own files: each adds itself to
// the app and returns the function that runs it once the app has parsed.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace exemplar::cli {

using Runner = std::function<int()>;

// `plan DEMO... TARGET.json -o PLAN.bin [--report DIR]` and `inspect PLAN.bin [--csv]` (cmd_plan.cpp).
Runner add_plan_command(CLI::App& app);
Runner add_inspect_command(CLI::App& app);
// `coverage LIBRARY -o COVERAGE.json [--plot PNG]` (cmd_coverage.cpp).
Runner add_coverage_command(CLI::App& app);

}  // namespace exemplar::cli
