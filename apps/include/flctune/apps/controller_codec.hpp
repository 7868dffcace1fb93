// The genome of a whole controller: the rule set's genes (core::Codec,
// membership breakpoints and TSK constants) followed by the navigation
// pipeline's genes (memory length, carrot look-ahead, sector edges).
//
// Pipeline genes (campaign TOML, [[tunable.pipeline]]):
//   name  = "memory_s" | "memory_range_m" | "lookahead_m" | "center_deg" |
//           "outer_deg" | "obstacle_deg" | "obstacle_band_m"
//   lower, upper  the range, in the parameter's unit (degrees for *_deg)
// A gene g in [0, 1] decodes as the codec's constants do: value = lower +
// (upper - lower) psi(g), psi piecewise linear with psi(t) = the template's
// relative position at the template gene t (0.5 unless the template value
// sits on an end), so the template genome decodes to the template's own
// pipeline bit for bit. Valid by construction, as the codec is:
//   - the template value must lie in [lower, upper];
//   - the sector genes need the template's custom sectors, and the ranges
//     of center_deg and outer_deg must not overlap (upper of center <
//     lower of outer), so every genome keeps centre < outer;
//   - every value in the range must pass the pipeline's Validate().
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "flctune/core/codec.hpp"
#include "flctune/sim/pipeline.hpp"

namespace flctune::apps {

struct PipelineGene {
  std::string name;
  double lower = 0.0, upper = 1.0;
};

// The names a PipelineGene may have, in the order above.
const std::vector<std::string>& PipelineGeneNames();

class ControllerCodec {
 public:
  // Throws std::invalid_argument naming the gene and the rule it breaks.
  ControllerCodec(core::Codec rules, sim::PipelineOptions template_pipeline, std::vector<PipelineGene> genes);

  int dimension() const { return rules_.dimension() + static_cast<int>(genes_.size()); }
  std::pair<std::vector<double>, std::vector<double>> bounds() const;
  const std::vector<double>& template_genome() const { return template_genome_; }
  // The rule-set genes' names, then "pipeline.<name>".
  const std::vector<std::string>& names() const { return names_; }

  // The rule set of a genome (its first rules().dimension() genes).
  core::Engine Decode(const std::vector<double>& genome) const;
  void DecodeInto(const double* genome, core::Engine& out) const { rules_.DecodeInto(genome, out); }
  // The pipeline of a genome (its last genes).
  sim::PipelineOptions DecodePipeline(const double* genome) const;
  sim::PipelineOptions DecodePipeline(const std::vector<double>& genome) const { return DecodePipeline(genome.data()); }

  const core::Codec& rules() const { return rules_; }
  const core::Engine& template_engine() const { return rules_.template_engine(); }
  const sim::PipelineOptions& template_pipeline() const { return template_pipeline_; }
  const std::vector<PipelineGene>& pipeline_genes() const { return genes_; }

 private:
  double Value(std::size_t k, double gene) const;

  core::Codec rules_;
  sim::PipelineOptions template_pipeline_;
  std::vector<PipelineGene> genes_;
  std::vector<double> template_values_, template_genes_;
  std::vector<double> template_genome_;
  std::vector<std::string> names_;
};

}  // namespace flctune::apps
