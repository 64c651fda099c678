// A strategy library (docs/strategy-library.md): several demonstrations of the
// same task, each a strategy the planner may choose for a new object. Read
// from a library.json, a folder (its library.json, or else every
// exemplar-demonstration *.json in it), a plain demonstration file (a library
// of one) or several demonstration files.
#pragma once

#include "exemplar/common/demonstration.hpp"

#include <string>
#include <vector>

namespace exemplar {

struct Strategy {
  std::string name;
  std::string demonstration;  // path of its demonstration file (absolute, normalised)
  std::string description;
  Demonstration demo;
};

struct Library {
  std::string source;       // what was read: the library.json, the folder, or the file(s)
  std::string description;
  // The half-diagonal (m) of the box a coverage map draws at each cell, stated by
  // the library ("reference_half_diagonal_m"); the shipped demonstration's box
  // (0.32 x 0.44 m) has 0.272 m.
  double reference_half_diagonal_m = 0.27;
  // The hand friction every strategy plans with for a target that gives no
  // mu_hand ("target_mu_hand"; default: the first strategy's demonstration's).
  // One value for the whole library: a target's surface does not change with
  // the strategy tried on it (with each demonstration's own, one-hand-top's
  // 0.9 was assumed for unknown surfaces and 3 of its 4 failed campaign runs were such targets).
  double target_mu_hand = 0.5;
  // True when the library is one plain demonstration file (`plan DEMO TARGET`
  // keeps its single-demonstration output then).
  bool single_demonstration = false;
  std::vector<Strategy> strategies;
};

// Reads one path (library.json, folder or demonstration file) or several
// demonstration files. Throws InputError whose field starts with the file it
// is about ("data/strategies/library.json: strategies[2].demonstration").
Library read_library(const std::vector<std::string>& paths);

}  // namespace exemplar
