#include "flctune/apps/infer.hpp"

#include "flctune/core/evaluate.hpp"

namespace flctune::apps {

std::vector<double> InferRows(const core::Engine& engine, const double* inputs, std::size_t rows) {
  const std::size_t n_in = engine.inputs.size(), n_out = engine.outputs.size();
  std::vector<double> result;
  result.reserve(rows * n_out);
  core::EvaluationState state;
  std::vector<double> row(n_in);
  for (std::size_t r = 0; r < rows; ++r) {
    row.assign(inputs + r * n_in, inputs + (r + 1) * n_in);
    const std::vector<double> outputs = core::Evaluate(engine, row, &state);
    result.insert(result.end(), outputs.begin(), outputs.end());
  }
  return result;
}

}  // namespace flctune::apps
