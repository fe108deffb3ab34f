#include "es/es.h"
#include "core/format.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <istream>
#include <mutex>
#include <numeric>
#include <ostream>
#include <thread>

#include "core/rng.h"
#include "nn/serialize.h"

namespace rdip::es {

std::vector<std::string> EsOptions::validate() const {
  std::vector<std::string> p;
  if (pairs < 1 || pairs > kMaxPairs)
    p.push_back("pairs must be in [1, " + std::to_string(kMaxPairs) + "], got " + std::to_string(pairs));
  if (!(sigma > 0) || !std::isfinite(sigma)) p.push_back("sigma must be > 0, got " + format_number(sigma));
  if (!(lr > 0) || !std::isfinite(lr)) p.push_back("lr must be > 0, got " + format_number(lr));
  if (!(anchor_decay >= 0) || !std::isfinite(anchor_decay))
    p.push_back("anchor_decay must be >= 0, got " + std::to_string(anchor_decay));
  if (threads < 1 || threads > 256) p.push_back("threads must be in [1, 256], got " + std::to_string(threads));
  return p;
}

Es::Es(std::vector<float> params, const EsOptions& options)
    : options_(options), params_(std::move(params)), start_(params_),
      adam_(static_cast<nn::Index>(params_.size())) {}

Result<Es> Es::create(std::vector<float> params, const EsOptions& options) {
  if (auto p = options.validate(); !p.empty()) return Error{"evolution strategies: " + join_problems(p)};
  if (params.empty()) return Error{"evolution strategies: no parameters"};
  return Es(std::move(params), options);
}

std::uint64_t Es::iteration_seed(int iteration) const {
  // splitmix64 of (seed, iteration): iterations' streams unrelated to each other. The offset is
  // the one the shipped runs were made with (mixed: seed * golden + iteration + 0x632BE59BD9B4E019).
  std::uint64_t x = options_.seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(iteration) +
                    (0x632BE59BD9B4E019ULL - 0x9E3779B97F4A7C15ULL);
  return Rng::splitmix64(x);
}

std::uint64_t Es::episode_seed_of(int iteration) const { return Rng(iteration_seed(iteration)).next_u64(); }

namespace {

// Centred ranks in [-0.5, 0.5] (ties share their mean rank).
std::vector<double> centred_ranks(const std::vector<double>& scores) {
  const std::size_t n = scores.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] < scores[b]; });
  std::vector<double> u(n, 0.0);
  if (n < 2) return u;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && scores[order[j + 1]] == scores[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + j);
    for (std::size_t k = i; k <= j; ++k) u[order[k]] = rank / static_cast<double>(n - 1) - 0.5;
    i = j + 1;
  }
  return u;
}

}  // namespace

Result<EsIteration> Es::step(const Objective& objective) {
  const int k = iteration_ + 1;
  const std::uint64_t seed = iteration_seed(k);
  const std::size_t n = params_.size();
  const int pairs = options_.pairs;
  // The directions, each from its own stream (the same whatever the threads).
  std::vector<std::vector<float>> dirs(pairs, std::vector<float>(n));
  for (int j = 0; j < pairs; ++j) {
    Rng rng(seed + 1 + static_cast<std::uint64_t>(j));
    for (float& e : dirs[j]) e = static_cast<float>(rng.normal());
  }
  const std::uint64_t episode_seed = episode_seed_of(k);

  std::vector<double> scores(2 * pairs, 0.0);
  std::atomic<int> next{0};
  std::mutex error_mutex;
  std::string error;
  auto work = [&](int worker) {
    std::vector<float> theta(n);
    for (int t; (t = next.fetch_add(1)) < 2 * pairs;) {
      const int j = t / 2;
      const float s = static_cast<float>(t % 2 == 0 ? options_.sigma : -options_.sigma);
      for (std::size_t i = 0; i < n; ++i) theta[i] = params_[i] + s * dirs[j][i];
      auto r = objective(worker, theta, episode_seed);
      if (!r) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = r.message();
        next.store(2 * pairs);
        return;
      }
      scores[t] = *r;
    }
  };
  const int threads = std::min(options_.threads, 2 * pairs);
  std::vector<std::thread> pool;
  for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& th : pool) th.join();
  if (!error.empty()) return Error{"iteration " + std::to_string(k) + ": " + error};

  const std::vector<double> u = centred_ranks(scores);
  nn::Vector<float> grad = nn::Vector<float>::Zero(static_cast<nn::Index>(n));  // of the loss: -g
  const double scale = 1.0 / (2.0 * pairs * options_.sigma);
  for (int j = 0; j < pairs; ++j) {
    const float w = static_cast<float>(-(u[2 * j] - u[2 * j + 1]) * scale);
    for (std::size_t i = 0; i < n; ++i) grad[static_cast<nn::Index>(i)] += w * dirs[j][i];
  }
  EsIteration it = apply(grad);
  it.iteration = k;
  it.episode_seed = episode_seed;
  it.mean_score = std::accumulate(scores.begin(), scores.end(), 0.0) / scores.size();
  it.best_score = *std::max_element(scores.begin(), scores.end());
  it.worst_score = *std::min_element(scores.begin(), scores.end());
  return it;
}

Result<EsIteration> Es::step_gradient(const GradientObjective& objective) {
  const int k = iteration_ + 1;
  const std::uint64_t episode_seed = episode_seed_of(k);
  auto r = objective(params_, episode_seed);
  if (!r) return Error{"iteration " + std::to_string(k) + ": " + r.message()};
  const std::vector<float>& ascent = r->gradient;
  if (ascent.size() != params_.size())
    return Error{"iteration " + std::to_string(k) + ": the gradient has " + std::to_string(ascent.size()) +
                 " entries for " + std::to_string(params_.size()) + " parameters"};
  nn::Vector<float> grad(static_cast<nn::Index>(ascent.size()));  // of the loss: -dJ/dtheta
  for (std::size_t i = 0; i < ascent.size(); ++i) grad[static_cast<nn::Index>(i)] = -ascent[i];
  EsIteration it = apply(grad);
  it.iteration = k;
  it.episode_seed = episode_seed;
  it.mean_score = it.best_score = it.worst_score = r->score;
  return it;
}

EsIteration Es::apply(const nn::Vector<float>& grad) {
  std::vector<float> before = params_;
  nn::AdamOptions adam;
  adam.lr = options_.lr;
  Eigen::Map<nn::Vector<float>> theta(params_.data(), static_cast<nn::Index>(params_.size()));
  nn::adam_step<float>(adam, adam_, theta, grad);
  if (options_.anchor_decay > 0) {
    const float d = static_cast<float>(options_.lr * options_.anchor_decay);
    for (std::size_t i = 0; i < params_.size(); ++i) params_[i] -= d * (params_[i] - start_[i]);
  }
  ++iteration_;
  EsIteration it;
  it.gradient_norm = static_cast<double>(grad.norm());
  double step2 = 0;
  for (std::size_t i = 0; i < params_.size(); ++i) step2 += double(params_[i] - before[i]) * (params_[i] - before[i]);
  it.step_norm = std::sqrt(step2);
  return it;
}

Status Es::save(std::ostream& out) const {
  const auto count = static_cast<nn::Index>(params_.size());
  const std::int64_t iteration = iteration_;
  if (Status s = nn::write_record<std::int64_t>(out, "es.iteration", &iteration, 1); !s) return s;
  if (Status s = nn::write_record<float>(out, "es.params", params_.data(), count); !s) return s;
  if (Status s = nn::write_record<float>(out, "es.start", start_.data(), count); !s) return s;
  return nn::save_adam_state(out, adam_, "es.adam");
}

Status Es::load(std::istream& in) {
  const auto count = static_cast<nn::Index>(params_.size());
  std::int64_t iteration = 0;
  std::vector<float> params(params_.size()), start(start_.size());
  nn::AdamState<float> adam(count);
  if (Status s = nn::read_record<std::int64_t>(in, "es.iteration", &iteration, 1); !s) return s;
  if (iteration < 0 || iteration > (1LL << 30)) return Error{"record 'es.iteration': " + std::to_string(iteration) + " out of range"};
  if (Status s = nn::read_record<float>(in, "es.params", params.data(), count); !s) return s;
  if (Status s = nn::read_record<float>(in, "es.start", start.data(), count); !s) return s;
  if (Status s = nn::load_adam_state(in, adam, "es.adam"); !s) return s;
  iteration_ = static_cast<int>(iteration);
  params_ = std::move(params);
  start_ = std::move(start);
  adam_ = std::move(adam);
  return Status::Ok();
}

}  // namespace rdip::es
