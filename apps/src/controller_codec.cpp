#include "flctune/apps/controller_codec.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "flctune/core/numbers.hpp"

namespace flctune::apps {
namespace {

constexpr double kDeg = 3.141592653589793 / 180.0;

// The pipeline field of a gene, in the gene's unit (degrees for *_deg).
double Get(const sim::PipelineOptions& p, const std::string& name) {
  if (name == "memory_s") return p.perception.memory_s;
  if (name == "memory_range_m") return p.perception.memory_range_m;
  if (name == "lookahead_m") return p.guidance.lookahead_m;
  if (name == "center_deg") return p.perception.center_half_rad / kDeg;
  if (name == "outer_deg") return p.perception.side_outer_rad / kDeg;
  if (name == "obstacle_deg") return p.perception.obstacle_half_rad / kDeg;
  if (name == "obstacle_band_m") return p.perception.obstacle_band_m;
  throw std::invalid_argument("unknown pipeline gene '" + name + "'");
}

void Set(sim::PipelineOptions& p, const std::string& name, double v) {
  if (name == "memory_s") p.perception.memory_s = v;
  else if (name == "memory_range_m") p.perception.memory_range_m = v;
  else if (name == "lookahead_m") p.guidance.lookahead_m = v;
  else if (name == "center_deg") p.perception.center_half_rad = v * kDeg;
  else if (name == "outer_deg") p.perception.side_outer_rad = v * kDeg;
  else if (name == "obstacle_deg") p.perception.obstacle_half_rad = v * kDeg;
  else if (name == "obstacle_band_m") p.perception.obstacle_band_m = v;
  else throw std::invalid_argument("unknown pipeline gene '" + name + "'");
}

bool IsSectorGene(const std::string& n) {
  return n == "center_deg" || n == "outer_deg" || n == "obstacle_deg" || n == "obstacle_band_m";
}

std::string Num(double v) { return core::FormatNumber(v); }

}  // namespace

const std::vector<std::string>& PipelineGeneNames() {
  static const std::vector<std::string> names = {"memory_s",   "memory_range_m", "lookahead_m",    "center_deg",
                                                 "outer_deg",  "obstacle_deg",   "obstacle_band_m"};
  return names;
}

ControllerCodec::ControllerCodec(core::Codec rules, sim::PipelineOptions template_pipeline, std::vector<PipelineGene> genes)
    : rules_(std::move(rules)), template_pipeline_(template_pipeline), genes_(std::move(genes)) {
  const std::vector<std::string>& known = PipelineGeneNames();
  const PipelineGene* center = nullptr;
  const PipelineGene* outer = nullptr;
  for (std::size_t k = 0; k < genes_.size(); ++k) {
    const PipelineGene& g = genes_[k];
    const std::string where = "pipeline gene '" + g.name + "'";
    if (std::find(known.begin(), known.end(), g.name) == known.end()) {
      std::string list;
      for (const std::string& n : known) list += (list.empty() ? "" : ", ") + n;
      throw std::invalid_argument("unknown pipeline gene '" + g.name + "' (known: " + list + ")");
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (genes_[j].name == g.name) throw std::invalid_argument(where + " is listed twice");
    }
    if (!(std::isfinite(g.lower) && std::isfinite(g.upper) && g.lower < g.upper)) {
      throw std::invalid_argument(where + ": lower = " + Num(g.lower) + ", upper = " + Num(g.upper) +
                                  "; must be finite with lower < upper");
    }
    if (IsSectorGene(g.name) && !template_pipeline_.perception.custom_sectors) {
      throw std::invalid_argument(where + ": the template's perception has the sensor's own sectors; "
                                  "set sectors = \"custom\" in the template controller to tune sector angles");
    }
    const double t = Get(template_pipeline_, g.name);
    if (!(t >= g.lower && t <= g.upper)) {
      throw std::invalid_argument(where + ": the template's value " + Num(t) + " lies outside [" + Num(g.lower) + ", " +
                                  Num(g.upper) + "]");
    }
    for (double v : {g.lower, g.upper}) {  // both ends valid => every value valid (each rule is an interval)
      sim::PipelineOptions p = template_pipeline_;
      Set(p, g.name, v);
      if (auto e = sim::Validate(p)) throw std::invalid_argument(where + " = " + Num(v) + ": " + *e);
    }
    if (g.name == "center_deg") center = &g;
    if (g.name == "outer_deg") outer = &g;
    template_values_.push_back(t);
    template_genes_.push_back(t == g.lower ? 0.0 : (t == g.upper ? 1.0 : 0.5));
  }
  const double c_hi = center ? center->upper : template_pipeline_.perception.center_half_rad / kDeg;
  const double o_lo = outer ? outer->lower : template_pipeline_.perception.side_outer_rad / kDeg;
  if ((center || outer) && !(c_hi < o_lo)) {
    throw std::invalid_argument("pipeline genes center_deg and outer_deg: the centre's upper end " + Num(c_hi) +
                                " must be below the outer edge's lower end " + Num(o_lo) +
                                " (so that every genome keeps centre < outer)");
  }
  template_genome_ = rules_.template_genome();
  names_ = rules_.names();
  for (std::size_t k = 0; k < genes_.size(); ++k) {
    template_genome_.push_back(template_genes_[k]);
    names_.push_back("pipeline." + genes_[k].name);
  }
}

std::pair<std::vector<double>, std::vector<double>> ControllerCodec::bounds() const {
  const std::size_t n = static_cast<std::size_t>(dimension());
  return {std::vector<double>(n, 0.0), std::vector<double>(n, 1.0)};
}

core::Engine ControllerCodec::Decode(const std::vector<double>& genome) const {
  if (genome.size() != static_cast<std::size_t>(dimension())) {
    throw std::invalid_argument("ControllerCodec::Decode: genome of " + std::to_string(genome.size()) +
                                " genes; expected " + std::to_string(dimension()));
  }
  return rules_.Decode(genome.data());
}

double ControllerCodec::Value(std::size_t k, double gene) const {
  const PipelineGene& g = genes_[k];
  const double t = template_genes_[k], tv = template_values_[k];
  if (std::isnan(gene)) return tv;
  gene = std::min(1.0, std::max(0.0, gene));
  if (gene == t) return tv;  // the template, bit for bit
  if (gene < t) return g.lower + (tv - g.lower) * (gene / t);
  return tv + (g.upper - tv) * ((gene - t) / (1.0 - t));
}

sim::PipelineOptions ControllerCodec::DecodePipeline(const double* genome) const {
  sim::PipelineOptions p = template_pipeline_;
  const std::size_t offset = static_cast<std::size_t>(rules_.dimension());
  for (std::size_t k = 0; k < genes_.size(); ++k) Set(p, genes_[k].name, Value(k, genome[offset + k]));
  return p;
}

}  // namespace flctune::apps
