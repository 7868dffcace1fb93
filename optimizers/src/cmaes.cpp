// CMA-ES with IPOP restarts (cmaes.hpp has the model). Eigen is used
// single-threaded so that results never depend on OpenMP's thread count.
#define EIGEN_DONT_PARALLELIZE
#include "flctune/base/schema.hpp"
#include "flctune/optimizers/cmaes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "common.hpp"
#include "flctune/base/random.hpp"

namespace flctune::opt {

namespace {
using internal::Str;
constexpr double kInf = std::numeric_limits<double>::infinity();
using Vec = Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VecMap = Eigen::Map<Vec>;
using CVecMap = Eigen::Map<const Vec>;
using MatMap = Eigen::Map<RowMat>;
using CMatMap = Eigen::Map<const RowMat>;

// The strategy parameters of the tutorial's Table 1 for n genes and lambda samples.
struct Parameters {
  int mu = 0;
  std::vector<double> w;
  double mueff = 0, cc = 0, cs = 0, c1 = 0, cmu = 0, damps = 0, chi_n = 0;
  Parameters(std::size_t dim, int lambda) {
    const double n = static_cast<double>(dim);
    mu = lambda / 2;
    w.resize(static_cast<std::size_t>(mu));
    double sum = 0.0;
    for (int i = 0; i < mu; ++i) {
      w[static_cast<std::size_t>(i)] = std::log(mu + 0.5) - std::log(i + 1.0);
      sum += w[static_cast<std::size_t>(i)];
    }
    double sum2 = 0.0;
    for (double& v : w) {
      v /= sum;
      sum2 += v * v;
    }
    mueff = 1.0 / sum2;
    cc = (4.0 + mueff / n) / (n + 4.0 + 2.0 * mueff / n);
    cs = (mueff + 2.0) / (n + mueff + 5.0);
    c1 = 2.0 / ((n + 1.3) * (n + 1.3) + mueff);
    cmu = std::min(1.0 - c1, 2.0 * (mueff - 2.0 + 1.0 / mueff) / ((n + 2.0) * (n + 2.0) + mueff));
    damps = 1.0 + 2.0 * std::max(0.0, std::sqrt((mueff - 1.0) / (n + 1.0)) - 1.0) + cs;
    chi_n = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
  }
};

std::vector<double> Identity(std::size_t n) {
  std::vector<double> m(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) m[i * n + i] = 1.0;
  return m;
}

nlohmann::json OptionsToJson(const CmaesOptions& o) {
  return {{"population_size", o.population_size},
          {"sigma0", EncodeDouble(o.sigma0)},
          {"max_restarts", o.max_restarts},
          {"population_growth", EncodeDouble(o.population_growth)},
          {"tol_fun", EncodeDouble(o.tol_fun)},
          {"tol_x", EncodeDouble(o.tol_x)},
          {"max_condition", EncodeDouble(o.max_condition)},
          {"seed", o.seed}};
}

CmaesOptions OptionsFromJson(const nlohmann::json& j) {
  using namespace internal;
  const std::string owner = "CmaesState.options";
  CmaesOptions o;
  o.population_size = Get<int>(j, "population_size", owner);
  o.sigma0 = GetDouble(j, "sigma0", owner);
  o.max_restarts = Get<int>(j, "max_restarts", owner);
  o.population_growth = GetDouble(j, "population_growth", owner);
  o.tol_fun = GetDouble(j, "tol_fun", owner);
  o.tol_x = GetDouble(j, "tol_x", owner);
  o.max_condition = GetDouble(j, "max_condition", owner);
  o.seed = Get<std::uint64_t>(j, "seed", owner);
  return o;
}
}  // namespace

const base::Schema<CmaesOptions>& CmaesOptionsSchema() {
  using C = CmaesOptions;
  using namespace base;
  static const Schema<C> s{
      "optimizer.cmaes",
      "CmaesOptions",
      {IntegerRule<C>("population_size", &C::population_size, "0 (automatic) or >= 4",
                      [](const C& o) -> std::optional<std::string> {
                        if (o.population_size == 0 || o.population_size >= 4) return std::nullopt;
                        return std::string("0 (automatic) or >= 4");
                      },
                      "samples per generation of the first run; 0 = 4 + floor(3 ln n)"),
       Number<C>("sigma0", &C::sigma0, "", Above(0).AtMost(1), "initial step size as a fraction of each box width"),
       Integer<C>("max_restarts", &C::max_restarts, AtLeast(0), "IPOP restarts at most; 0 = a single run"),
       Number<C>("population_growth", &C::population_growth, "", Between(1, 10), "population multiplier per restart"),
       Number<C>("tol_fun", &C::tol_fun, "", AtLeast(0).Finite(), "restart when the recent best values lie within this"),
       Number<C>("tol_x", &C::tol_x, "", AtLeast(0).Finite(), "restart when the distribution is narrower (box units)"),
       Number<C>("max_condition", &C::max_condition, "", Above(1).OrInfinite(),
                 "restart when the condition number of C exceeds this")},
      {}};
  return s;
}

std::optional<std::string> Validate(const CmaesOptions& o) { return CmaesOptionsSchema().Validate(o); }

Specs CmaesSpecs() { return Specs{true, false, true, true}; }

int CmaesPopulationSize(const CmaesOptions& o, std::size_t n) {
  if (o.population_size > 0) return o.population_size;
  return n <= 1 ? 4 : 4 + static_cast<int>(std::floor(3.0 * std::log(static_cast<double>(n))));
}

CmaesState CmaesState::Start(const Bounds& bounds, const CmaesOptions& options, const Batch& initial) {
  if (auto error = Validate(options)) throw std::invalid_argument(*error);
  if (auto error = Validate(bounds)) throw std::invalid_argument(*error);
  const int lambda = CmaesPopulationSize(options, bounds.dimension());
  if (initial.size() > static_cast<std::size_t>(lambda)) {
    throw std::invalid_argument("CmaesState::Start: " + std::to_string(initial.size()) +
                                " initial genomes for a population of " + std::to_string(lambda));
  }
  for (std::size_t i = 0; i < initial.size(); ++i) {
    if (!bounds.Contains(initial[i])) {
      throw std::invalid_argument("CmaesState::Start: initial genome " + std::to_string(i) +
                                  " has the wrong length or lies outside the bounds");
    }
  }
  CmaesState s;
  s.options_ = options;
  s.bounds_ = bounds;
  s.initial_ = initial;
  s.progress_.best_f = kInf;
  s.lambda_ = lambda;
  return s;
}

void CmaesState::Sample() {
  const std::size_t n = bounds_.dimension();
  const std::size_t lambda = static_cast<std::size_t>(lambda_);
  const std::uint64_t g = static_cast<std::uint64_t>(progress_.generation + 1);
  pending_.assign(lambda, Genome(n));
  steps_.assign(lambda, std::vector<double>(n, 0.0));
  slots_.resize(lambda);
  for (std::size_t k = 0; k < lambda; ++k) slots_[k] = k;
  auto to_genome = [&](const std::vector<double>& u, Genome& x) {
    for (std::size_t d = 0; d < n; ++d) {
      x[d] = std::clamp(bounds_.lower[d] + u[d] * (bounds_.upper[d] - bounds_.lower[d]), bounds_.lower[d],
                        bounds_.upper[d]);
    }
  };
  std::vector<double> u(n);
  if (progress_.generation < 0) {
    for (std::size_t k = 0; k < lambda; ++k) {
      if (k < initial_.size()) {
        pending_[k] = initial_[k];
        continue;
      }
      Stream s({options_.seed, Purpose::kInitialPopulation, 0, k, 0});
      for (std::size_t d = 0; d < n; ++d) u[d] = s.Uniform();
      to_genome(u, pending_[k]);
    }
    return;
  }
  const CMatMap b(b_.data(), static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  const CVecMap dvec(d_.data(), static_cast<Eigen::Index>(n));
  const CVecMap m(mean_.data(), static_cast<Eigen::Index>(n));
  const std::size_t injected = std::min(injected_.size(), lambda - 1);
  const double n_d = static_cast<double>(n);
  const double max_length = std::sqrt(n_d) + 2.0 * n_d / (n_d + 2.0);
  Vec z(static_cast<Eigen::Index>(n)), y(static_cast<Eigen::Index>(n));
  for (std::size_t k = 0; k < lambda; ++k) {
    if (k < injected) {
      const Genome& x = injected_[k];
      for (std::size_t d = 0; d < n; ++d) {
        const double w = bounds_.upper[d] - bounds_.lower[d];
        y[static_cast<Eigen::Index>(d)] = ((w > 0 ? (x[d] - bounds_.lower[d]) / w : 0.0) - m[static_cast<Eigen::Index>(d)]) / sigma_;
      }
      // Mahalanobis length |C^{-1/2} y| = |D^{-1} B^T y|.
      const double length = (b.transpose() * y).cwiseQuotient(dvec).norm();
      if (length > max_length) y *= max_length / length;
      pending_[k] = x;
    } else {
      Stream s({options_.seed, Purpose::kOptimizer, g, k, 0});
      for (std::size_t d = 0; d < n; ++d) z[static_cast<Eigen::Index>(d)] = s.Normal();
      y = b * dvec.cwiseProduct(z);
      for (std::size_t d = 0; d < n; ++d) {
        const Eigen::Index i = static_cast<Eigen::Index>(d);
        u[d] = std::clamp(m[i] + sigma_ * y[i], 0.0, 1.0);  // repair by projection
        y[i] = (u[d] - m[i]) / sigma_;                        // ... and learn from the repaired point
      }
      to_genome(u, pending_[k]);
    }
    for (std::size_t d = 0; d < n; ++d) steps_[k][d] = y[static_cast<Eigen::Index>(d)];
  }
}

const Batch& CmaesState::Ask() {
  if (!has_pending_) {
    Sample();
    has_pending_ = true;
  }
  return pending_;
}

void CmaesState::Decompose() {
  const Eigen::Index n = static_cast<Eigen::Index>(bounds_.dimension());
  MatMap c(c_.data(), n, n);
  const RowMat sym = 0.5 * (c + c.transpose());
  c = sym;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(sym), Eigen::ComputeEigenvectors);
  MatMap b(b_.data(), n, n);
  b = es.eigenvectors();
  for (Eigen::Index i = 0; i < n; ++i) {
    d_[static_cast<std::size_t>(i)] = std::sqrt(std::max(es.eigenvalues()[i], 1e-300));
  }
}

void CmaesState::ResetDistribution() {
  const std::size_t n = bounds_.dimension();
  sigma_ = options_.sigma0;
  c_ = Identity(n);
  b_ = Identity(n);
  d_.assign(n, 1.0);
  ps_.assign(n, 0.0);
  pc_.assign(n, 0.0);
  // Called from Tell before the generation is closed: progress_.generation + 1
  // is the generation being told, the last of the old run.
  const int told = progress_.generation + 1;
  run_start_ = told + 1;
  decomposed_at_ = told;
  recent_best_.clear();
}

void CmaesState::Restart(const char* reason) {
  const std::size_t n = bounds_.dimension();
  const int g = progress_.generation + 1;  // the generation being told (Tell has not closed it yet)
  ++restarts_;
  const double lambda0 = CmaesPopulationSize(options_, n);
  lambda_ = static_cast<int>(std::min(1e6, std::round(lambda0 * std::pow(options_.population_growth, restarts_))));
  Stream s({options_.seed, Purpose::kInitialPopulation, static_cast<std::uint64_t>(g), 0,
            static_cast<std::uint64_t>(restarts_)});
  for (std::size_t d = 0; d < n; ++d) mean_[d] = s.Uniform();
  ResetDistribution();
  restart_reason_ = reason;
}

void CmaesState::Update(const std::vector<std::size_t>& rank) {
  const std::size_t n = bounds_.dimension();
  const Eigen::Index ni = static_cast<Eigen::Index>(n);
  const int g = progress_.generation + 1;  // the generation being told
  const Parameters p(n, lambda_);
  VecMap m(mean_.data(), ni), ps(ps_.data(), ni), pc(pc_.data(), ni), dvec(d_.data(), ni);
  MatMap c(c_.data(), ni, ni), b(b_.data(), ni, ni);
  auto step = [&](std::size_t k) { return CVecMap(steps_[k].data(), ni); };
  Vec yw = Vec::Zero(ni);
  for (int i = 0; i < p.mu; ++i) yw += p.w[static_cast<std::size_t>(i)] * step(rank[static_cast<std::size_t>(i)]);
  m += sigma_ * yw;
  for (Eigen::Index d = 0; d < ni; ++d) m[d] = std::clamp(m[d], 0.0, 1.0);  // rounding only
  const Vec inv_sqrt_c_yw = b * (b.transpose() * yw).cwiseQuotient(dvec);
  ps = (1.0 - p.cs) * ps + std::sqrt(p.cs * (2.0 - p.cs) * p.mueff) * inv_sqrt_c_yw;
  const double t = static_cast<double>(g - run_start_ + 1);
  const double ps_norm = ps.norm();
  const bool hsig =
      ps_norm / std::sqrt(1.0 - std::pow(1.0 - p.cs, 2.0 * t)) < (1.4 + 2.0 / (static_cast<double>(n) + 1.0)) * p.chi_n;
  pc = (1.0 - p.cc) * pc + (hsig ? std::sqrt(p.cc * (2.0 - p.cc) * p.mueff) : 0.0) * yw;
  RowMat rank_mu = RowMat::Zero(ni, ni);
  for (int i = 0; i < p.mu; ++i) {
    const auto y = step(rank[static_cast<std::size_t>(i)]);
    rank_mu.noalias() += p.w[static_cast<std::size_t>(i)] * (y * y.transpose());
  }
  const double keep = 1.0 - p.c1 - p.cmu + (hsig ? 0.0 : p.c1 * p.cc * (2.0 - p.cc));
  c = keep * c + p.c1 * (pc * pc.transpose()) + p.cmu * rank_mu;
  sigma_ *= std::exp(std::min(1.0, (p.cs / p.damps) * (ps_norm / p.chi_n - 1.0)));
  const std::size_t flat_at = std::min(rank.size() - 1, static_cast<std::size_t>(std::ceil(0.1 + lambda_ / 4.0)));
  if (fitness_[rank[0]] == fitness_[rank[flat_at]]) sigma_ *= std::exp(0.2 + p.cs / p.damps);
  const int gap = std::max(1, static_cast<int>(std::floor(1.0 / (10.0 * static_cast<double>(n) * (p.c1 + p.cmu)))));
  if (g - decomposed_at_ >= gap) {
    Decompose();
    decomposed_at_ = g;
  }
  // IPOP restart criteria.
  const std::size_t history = 10 + static_cast<std::size_t>(std::ceil(30.0 * static_cast<double>(n) / lambda_));
  recent_best_.push_back(fitness_[rank[0]]);
  if (recent_best_.size() > history) recent_best_.erase(recent_best_.begin());
  const char* reason = nullptr;
  if (recent_best_.size() >= history) {
    const auto [lo, hi] = std::minmax_element(recent_best_.begin(), recent_best_.end());
    if (*hi - *lo < options_.tol_fun && fitness_[rank.back()] - fitness_[rank[0]] < options_.tol_fun) reason = "tol_fun";
  }
  double widest = 0.0;
  for (Eigen::Index d = 0; d < ni; ++d) widest = std::max({widest, std::sqrt(c(d, d)), std::fabs(pc[d])});
  if (!reason && sigma_ * widest < options_.tol_x) reason = "tol_x";
  const auto [dmin, dmax] = std::minmax_element(d_.begin(), d_.end());
  if (!reason && (*dmax / *dmin) * (*dmax / *dmin) > options_.max_condition) reason = "condition";
  if (!reason && !std::isfinite(sigma_)) reason = "tol_x";
  if (reason && restarts_ < options_.max_restarts) Restart(reason);
}

GenerationRecord CmaesState::Tell(const std::vector<double>& fitness, double elapsed_s) {
  if (!has_pending_) throw std::logic_error("CmaesState::Tell called without a pending Ask()");
  if (fitness.size() != pending_.size()) {
    throw std::invalid_argument("CmaesState::Tell: " + std::to_string(fitness.size()) + " values for a batch of " +
                                std::to_string(pending_.size()));
  }
  std::vector<double> f(fitness.size());
  for (std::size_t i = 0; i < fitness.size(); ++i) {
    f[i] = fitness[i];
    if (!std::isfinite(f[i])) {
      f[i] = kInf;
      ++progress_.nonfinite;
    }
    if (f[i] < progress_.best_f || progress_.best_x.empty()) {
      progress_.best_f = f[i];
      progress_.best_x = pending_[i];
    }
  }
  progress_.evaluations += fitness.size();
  population_.swap(pending_);
  fitness_ = std::move(f);
  has_pending_ = false;
  const std::vector<std::size_t> rank = internal::Rank(fitness_);
  const std::size_t n = bounds_.dimension();
  if (progress_.generation < 0) {
    // The best of generation 0 is the first mean.
    const Genome& x = population_[rank[0]];
    mean_.resize(n);
    for (std::size_t d = 0; d < n; ++d) {
      const double w = bounds_.upper[d] - bounds_.lower[d];
      mean_[d] = w > 0 ? std::clamp((x[d] - bounds_.lower[d]) / w, 0.0, 1.0) : 0.0;
    }
    ResetDistribution();
  } else {
    Update(rank);
  }
  injected_.clear();
  return internal::CloseGeneration(progress_, population_, fitness_, bounds_, elapsed_s);
}

bool CmaesState::Inject(const Genome& x, double f, std::uint64_t evaluations) {
  if (!bounds_.Contains(x)) throw std::invalid_argument("CmaesState::Inject: genome outside the bounds or wrong length");
  if (!started()) throw std::logic_error("CmaesState::Inject before generation 0 was told");
  if (!std::isfinite(f)) f = kInf;
  has_pending_ = false;
  const bool queued = static_cast<int>(injected_.size()) < lambda_ - 1;
  if (queued) injected_.push_back(x);
  internal::AfterInject(progress_, x, f, evaluations, population_, fitness_, bounds_);
  return queued;
}

std::vector<std::pair<Genome, double>> CmaesState::Best(int k) const {
  return internal::BestOf(population_, fitness_, k);
}

nlohmann::json CmaesState::ToJson(std::size_t history_from) const {
  nlohmann::json j;
  internal::StateHeaderToJson(j, kFormat, bounds_);
  internal::ProgressToJson(j, progress_, history_from);
  j["options"] = OptionsToJson(options_);
  j["initial"] = EncodeMatrix(initial_);
  j["population"] = EncodeMatrix(population_);
  j["fitness"] = EncodeDoubles(fitness_);
  j["mean"] = EncodeDoubles(mean_);
  j["sigma"] = EncodeDouble(sigma_);
  j["covariance"] = EncodeDoubles(c_);
  j["eigenvectors"] = EncodeDoubles(b_);
  j["sqrt_eigenvalues"] = EncodeDoubles(d_);
  j["path_sigma"] = EncodeDoubles(ps_);
  j["path_c"] = EncodeDoubles(pc_);
  j["lambda"] = lambda_;
  j["restarts"] = restarts_;
  j["run_start"] = run_start_;
  j["decomposed_at"] = decomposed_at_;
  j["recent_best"] = EncodeDoubles(recent_best_);
  j["restart_reason"] = restart_reason_;
  j["injected"] = EncodeMatrix(injected_);
  return j;
}

CmaesState CmaesState::FromJson(const nlohmann::json& j, const std::vector<GenerationRecord>& earlier) {
  using namespace internal;
  const std::string owner = "CmaesState";
  const Bounds bounds = StateHeaderFromJson(j, kFormat, owner);
  const CmaesOptions options = OptionsFromJson(Field(j, "options", owner));
  CmaesState s = Start(bounds, options, DecodeMatrix(Field(j, "initial", owner), "CmaesState.initial"));
  s.progress_ = ProgressFromJson(j, owner, earlier);
  s.population_ = DecodeMatrix(Field(j, "population", owner), "CmaesState.population");
  s.fitness_ = DecodeDoubles(Field(j, "fitness", owner), "CmaesState.fitness");
  s.mean_ = DecodeDoubles(Field(j, "mean", owner), "CmaesState.mean");
  s.sigma_ = GetDouble(j, "sigma", owner);
  s.c_ = DecodeDoubles(Field(j, "covariance", owner), "CmaesState.covariance");
  s.b_ = DecodeDoubles(Field(j, "eigenvectors", owner), "CmaesState.eigenvectors");
  s.d_ = DecodeDoubles(Field(j, "sqrt_eigenvalues", owner), "CmaesState.sqrt_eigenvalues");
  s.ps_ = DecodeDoubles(Field(j, "path_sigma", owner), "CmaesState.path_sigma");
  s.pc_ = DecodeDoubles(Field(j, "path_c", owner), "CmaesState.path_c");
  s.lambda_ = Get<int>(j, "lambda", owner);
  s.restarts_ = Get<int>(j, "restarts", owner);
  s.run_start_ = Get<int>(j, "run_start", owner);
  s.decomposed_at_ = Get<int>(j, "decomposed_at", owner);
  s.recent_best_ = DecodeDoubles(Field(j, "recent_best", owner), "CmaesState.recent_best");
  s.restart_reason_ = Get<std::string>(j, "restart_reason", owner);
  s.injected_ = DecodeMatrix(Field(j, "injected", owner), "CmaesState.injected");
  if (s.started()) {
    const std::size_t n = bounds.dimension();
    if (s.lambda_ < 4 || s.population_.size() != s.fitness_.size() || s.mean_.size() != n || s.ps_.size() != n ||
        s.pc_.size() != n || s.d_.size() != n || s.c_.size() != n * n || s.b_.size() != n * n ||
        !(s.sigma_ > 0)) {
      throw std::invalid_argument("CmaesState: distribution arrays of the wrong size for " + std::to_string(n) +
                                  " genes (or sigma <= 0, lambda < 4)");
    }
    for (const Genome& x : s.injected_) {
      if (!bounds.Contains(x)) throw std::invalid_argument("CmaesState: an injected genome lies outside the bounds");
    }
  }
  return s;
}

bool operator==(const CmaesState& a, const CmaesState& b) {
  auto same_m = [](const Batch& x, const Batch& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!internal::SameBits(x[i], y[i])) return false;
    }
    return true;
  };
  using internal::SameBits;
  return internal::SameProgress(a.progress_, b.progress_) && same_m(a.population_, b.population_) &&
         same_m(a.injected_, b.injected_) && SameBits(a.fitness_, b.fitness_) && SameBits(a.mean_, b.mean_) &&
         SameBits({a.sigma_}, {b.sigma_}) && SameBits(a.c_, b.c_) && SameBits(a.b_, b.b_) && SameBits(a.d_, b.d_) &&
         SameBits(a.ps_, b.ps_) && SameBits(a.pc_, b.pc_) && SameBits(a.recent_best_, b.recent_best_) &&
         a.lambda_ == b.lambda_ && a.restarts_ == b.restarts_ && a.run_start_ == b.run_start_ &&
         a.decomposed_at_ == b.decomposed_at_ && OptionsToJson(a.options_) == OptionsToJson(b.options_);
}

Summary Run(Problem& problem, CmaesState& state, const StoppingOptions& stopping, const Observer& observer) {
  return internal::Drive<CmaesState>(problem, state, stopping, observer, "cmaes");
}

Summary Run(Problem& problem, const CmaesOptions& options, const StoppingOptions& stopping, const Observer& observer) {
  if (auto error = Validate(options)) {
    Summary s;
    s.method = "cmaes";
    s.seed = options.seed;
    s.message = *error;
    return s;
  }
  CmaesState state = CmaesState::Start(problem.bounds(), options);
  return Run(problem, state, stopping, observer);
}

}  // namespace flctune::opt
