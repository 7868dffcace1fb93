// Batch inference of a rule set: what `flctune infer` and the Python
// module's Controller.infer compute (one definition for both).
#pragma once

#include <cstddef>
#include <vector>

#include "flctune/core/engine.hpp"

namespace flctune::apps {

// Evaluates `engine` with the reference evaluator (core::Evaluate) on `rows`
// rows of engine.inputs.size() values each (row-major, the engine's input
// order), in row order with one EvaluationState, so that an output with
// lock-previous keeps its last value from row to row as in fuzzylite.
// Returns rows x engine.outputs.size() values, row-major.
std::vector<double> InferRows(const core::Engine& engine, const double* inputs, std::size_t rows);

}  // namespace flctune::apps
