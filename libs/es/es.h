// Evolution strategies on a parameter vector (Salimans et al. 2017, "Evolution Strategies as a
// Scalable Alternative to Reinforcement Learning"): each iteration draws `pairs` Gaussian
// directions e_j, scores theta + sigma e_j and theta - sigma e_j (antithetic pairs) by the
// objective, all 2 * pairs on the same episodes (common random numbers: the iteration's episode
// seed), turns the scores into centred ranks u in [-0.5, 0.5] (fitness shaping: a lost swing-up
// in one episode cannot outweigh the rest), and estimates the ascent direction
//   g = 1 / (2 pairs sigma) sum_j (u(theta + sigma e_j) - u(theta - sigma e_j)) e_j,
// which Adam (nn/adam.h) follows, with optional decay of theta toward where it started (an L2
// trust region around the start, for fine-tuning a policy without forgetting what it does).
// The objective sees nothing but a parameter vector and a seed, so the library knows no RDIP;
// evaluations run on `threads` workers. Deterministic for a seed, whatever the thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "core/result.h"
#include "nn/adam.h"

namespace rdip::es {

struct EsOptions {
  int pairs = 16;               // antithetic pairs per iteration (2 * pairs evaluations)
  // Bounds before allocation (issue 27): each pair holds a perturbation of every parameter.
  static constexpr int kMaxPairs = 1024;
  double sigma = 0.01;          // std of the parameter perturbation
  double lr = 1e-3;             // Adam's step
  double anchor_decay = 0.0;    // theta -= lr * anchor_decay * (theta - theta_start) each step
  int threads = 1;              // workers evaluating perturbations at once
  std::uint64_t seed = 0;       // directions and episode seeds

  std::vector<std::string> validate() const;  // every problem, naming the field
};

// The score to maximise of `params` on the episodes of `episode_seed`, computed by worker
// `worker` (0 .. threads - 1; two workers are never given the same index at once). Errors end
// the iteration.
using Objective =
    std::function<Result<double>(int worker, const std::vector<float>& params, std::uint64_t episode_seed)>;

// The score of `params` on the episodes of `episode_seed` and its gradient dscore/dparams (an
// exact one, e.g. libs/apg's), for Es::step_gradient.
struct ScoreGradient {
  double score = 0;
  std::vector<float> gradient;
};
using GradientObjective =
    std::function<Result<ScoreGradient>(const std::vector<float>& params, std::uint64_t episode_seed)>;

struct EsIteration {
  int iteration = 0;            // 1 for the first
  std::uint64_t episode_seed = 0;
  double mean_score = 0;        // over the 2 * pairs perturbations
  double best_score = 0;
  double worst_score = 0;
  double gradient_norm = 0;     // |g|
  double step_norm = 0;         // |theta change|
};

class Es {
 public:
  // Errors: invalid options, an empty parameter vector.
  static Result<Es> create(std::vector<float> params, const EsOptions& options);

  // One iteration; errors: the objective's (theta is unchanged then).
  Result<EsIteration> step(const Objective& objective);
  // One iteration of the same optimiser along an exact gradient instead of the perturbations'
  // estimate (sigma, pairs and threads unused): Adam ascends the objective's gradient on the
  // iteration's episodes (the episode seed step would use), with the anchor. The state, save and
  // load are shared with step. Errors: the objective's, a gradient of the wrong size.
  Result<EsIteration> step_gradient(const GradientObjective& objective);

  const std::vector<float>& params() const { return params_; }
  const std::vector<float>& start() const { return start_; }
  int iteration() const { return iteration_; }
  const EsOptions& options() const { return options_; }

  // The whole state (theta, the start, Adam's moments, the iteration) for resuming: a run
  // resumed from it continues exactly as the uninterrupted run. load fails, leaving the
  // optimiser unchanged, on a truncated or mismatched record (naming it).
  Status save(std::ostream& out) const;
  Status load(std::istream& in);

 private:
  Es(std::vector<float> params, const EsOptions& options);
  std::uint64_t iteration_seed(int iteration) const;
  std::uint64_t episode_seed_of(int iteration) const;  // the iteration's episodes, for step and step_gradient
  // Adam (and the anchor) on the loss gradient `grad`; counts the iteration; fills the norms.
  EsIteration apply(const nn::Vector<float>& grad);

  EsOptions options_;
  std::vector<float> params_, start_;
  nn::AdamState<float> adam_;
  int iteration_ = 0;
};

}  // namespace rdip::es
