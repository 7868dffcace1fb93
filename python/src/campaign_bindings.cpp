// flctune.Campaign.
#include <pybind11/stl.h>

#include <memory>
#include <stdexcept>

#include "bindings.hpp"
#include "controller.hpp"
#include "flctune/apps/campaign.hpp"
#include "flctune/apps/campaign_config.hpp"

namespace flctune::python {
namespace {

struct Campaign {
  std::string path;
  apps::CampaignConfig config;
  apps::CampaignInputs inputs;
  std::unique_ptr<apps::NavigationObjective> objective;

  sim::RobotConfig Robot() const {
    sim::RobotConfig r;
    r.robot = config.robot;
    r.sensor = config.sensor;
    r.world = config.world;
    r.odometry = config.odometry;
    return r;
  }

  opt::Batch Genomes(const py::array& a, bool* one) const {
    const std::size_t d = static_cast<std::size_t>(inputs.codec.dimension());
    std::size_t rows = 0;
    const std::vector<double> flat = Rows(a, d, "genomes", &rows, one);
    const auto [lower, upper] = inputs.codec.bounds();
    opt::Batch batch(rows);
    for (std::size_t r = 0; r < rows; ++r) {
      batch[r].assign(flat.begin() + static_cast<std::ptrdiff_t>(r * d), flat.begin() + static_cast<std::ptrdiff_t>((r + 1) * d));
      for (std::size_t k = 0; k < d; ++k) {
        const double g = batch[r][k];
        if (!(g >= lower[k] && g <= upper[k])) {
          throw std::invalid_argument("genome " + std::to_string(r) + ": gene " + std::to_string(k) + " (" +
                                      inputs.codec.names()[k] + ") = " + std::to_string(g) + " is outside its bounds [" +
                                      std::to_string(lower[k]) + ", " + std::to_string(upper[k]) + "]");
        }
      }
    }
    return batch;
  }
};

py::object CostArray(const std::vector<double>& costs, bool one) {
  if (one) return py::float_(costs.at(0));
  py::array_t<double> out(static_cast<py::ssize_t>(costs.size()));
  std::copy(costs.begin(), costs.end(), out.mutable_data());
  return out;
}

std::unique_ptr<Campaign> LoadCampaign(const std::string& path, const std::vector<std::string>& set,
                                       const py::object& seed, const py::object& threads) {
  apps::CampaignOverrides ov;
  ov.set = set;
  if (!seed.is_none()) ov.has_seed = true, ov.seed = seed.cast<std::uint64_t>();
  if (!threads.is_none()) ov.has_threads = true, ov.threads = threads.cast<int>();
  apps::CampaignConfig config = apps::LoadCampaign(path, ov);
  apps::CampaignInputs inputs = apps::PrepareCampaign(config);
  auto objective = std::make_unique<apps::NavigationObjective>(apps::MakeObjective(config, inputs));
  auto c = std::make_unique<Campaign>(Campaign{path, std::move(config), std::move(inputs), std::move(objective)});
  return c;
}

py::dict Run(const Campaign& c, const std::string& out_dir, bool resume, bool force) {
  apps::TuneOptions to;
  to.out_dir = out_dir;
  to.resume = resume;
  to.force = force;
  apps::TuneResult r;
  {
    py::gil_scoped_release release;
    r = apps::RunCampaign(c.config, c.inputs, to);
  }
  py::dict d;
  d["run_dir"] = r.run_dir;
  d["finished"] = r.status == apps::TuneStatus::kFinished;
  d["generations"] = r.generations;
  d["evaluations"] = r.evaluations;
  d["best_genome"] = r.best_genome;
  d["best_validation_cost"] = r.best_validation_cost;
  d["template_validation_cost"] = r.template_validation_cost;
  d["best_generation"] = r.best_generation;
  d["total_s"] = r.total_s;
  return d;
}

}  // namespace

void BindCampaign(py::module_& m) {
  py::class_<Campaign>(m, "Campaign",
                       "A tuning campaign (configs/campaigns/README.md), loaded and checked as `flctune tune` does.")
      .def(py::init(&LoadCampaign), py::arg("path"), py::arg("set") = std::vector<std::string>{},
           py::arg("seed") = py::none(), py::arg("threads") = py::none(),
           "path: campaign TOML; set: 'key=value' overrides (as --set); seed, threads: as --seed, --threads.")
      .def_property_readonly("name", [](const Campaign& c) { return c.config.name; })
      .def_property_readonly("seed", [](const Campaign& c) { return c.config.seed; })
      .def_property_readonly("dimension", [](const Campaign& c) { return c.inputs.codec.dimension(); })
      .def_property_readonly("gene_names", [](const Campaign& c) { return c.inputs.codec.names(); })
      .def_property_readonly(
          "bounds",
          [](const Campaign& c) {
            const auto [lower, upper] = c.inputs.codec.bounds();
            return py::make_tuple(py::array_t<double>(static_cast<py::ssize_t>(lower.size()), lower.data()),
                                  py::array_t<double>(static_cast<py::ssize_t>(upper.size()), upper.data()));
          },
          "(lower, upper) arrays of the genes")
      .def_property_readonly(
          "template_genome",
          [](const Campaign& c) {
            const std::vector<double>& g = c.inputs.codec.template_genome();
            return py::array_t<double>(static_cast<py::ssize_t>(g.size()), g.data());
          },
          "the genome of the hand-made template controller")
      .def(
          "decode",
          [](const Campaign& c, const py::array& genome) {
            bool one = false;
            const opt::Batch b = c.Genomes(genome, &one);
            if (!one) throw std::invalid_argument("decode: expected one genome (a 1-D array)");
            apps::ControllerFile f;
            f.path = c.path + ":genome";
            f.rules_path = f.path;
            f.description = "decoded genome of campaign " + c.config.name;
            f.rules = c.inputs.codec.Decode(b[0]);
            f.pipeline = c.inputs.codec.DecodePipeline(b[0]);
            return std::make_unique<Controller>(std::move(f), c.Robot(), std::string("<campaign robot>"));
          },
          py::arg("genome"), "The controller of a genome (rule set + pipeline), with the campaign's robot.")
      .def(
          "training_cost",
          [](const Campaign& c, const py::array& genomes, std::uint64_t generation) {
            bool one = false;
            const opt::Batch b = c.Genomes(genomes, &one);
            opt::BatchContext ctx;
            ctx.generation = generation;
            std::vector<double> costs;
            {
              py::gil_scoped_release release;
              costs = c.objective->fitness(b, ctx);
            }
            return CostArray(costs, one);
          },
          py::arg("genomes"), py::arg("generation") = 0,
          "The campaign's fitness of each genome (rows of a 2-D array, or one 1-D genome) on the training set\n"
          "with the sensor noise of `generation` (the same for every genome: common random numbers).")
      .def(
          "validation_cost",
          [](const Campaign& c, const py::array& genomes) {
            bool one = false;
            const opt::Batch b = c.Genomes(genomes, &one);
            std::vector<double> costs;
            {
              py::gil_scoped_release release;
              costs = c.objective->AggregatedCosts(
                  b, c.inputs.validation, apps::NoiseSeed(c.config.seed, apps::NoisePurpose::kValidation));
            }
            return CostArray(costs, one);
          },
          py::arg("genomes"), "The aggregated cost on the validation set with its fixed noise, as the campaign validates.")
      .def("run", &Run, py::arg("out_dir"), py::arg("resume") = false, py::arg("force") = false,
           "Run the campaign into out_dir (the files of `flctune tune --out out_dir`); the GIL is released.\n"
           "Returns run_dir, finished, generations, evaluations, best_genome, best_validation_cost,\n"
           "template_validation_cost, best_generation, total_s.");
}

}  // namespace flctune::python
