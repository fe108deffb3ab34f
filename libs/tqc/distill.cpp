#include "tqc/distill.h"
#include "core/format.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/rng.h"
#include "nn/adam.h"
#include "tqc/bc.h"

namespace rdip::tqc {

std::vector<std::string> DistillOptions::validate() const {
  std::vector<std::string> p;
  if (epochs < 1) p.push_back("epochs must be >= 1, got " + std::to_string(epochs));
  if (batch_size < 1) p.push_back("batch_size must be >= 1, got " + std::to_string(batch_size));
  if (!(lr > 0 && lr < 1)) p.push_back("lr must be in (0, 1), got " + format_number(lr));
  if (!(holdout > 0 && holdout < 1)) p.push_back("holdout must be in (0, 1), got " + std::to_string(holdout));
  if (holdout_block < 1) p.push_back("holdout_block must be >= 1, got " + std::to_string(holdout_block));
  return p;
}

namespace {

// Columns `idx` of a (rows x n) array, gathered into `out` (rows x idx.size()).
void gather(const float* src, nn::Index rows, const std::size_t* idx, std::size_t count, nn::Matrix<float>& out) {
  out.resize(rows, static_cast<nn::Index>(count));
  for (std::size_t j = 0; j < count; ++j)
    std::copy_n(src + idx[j] * static_cast<std::size_t>(rows), rows, out.col(static_cast<nn::Index>(j)).data());
}

}  // namespace

Result<DistillResult> distill(policy::Policy& policy, const float* obs, const float* labels, std::size_t n,
                              const DistillOptions& o, const std::atomic<bool>* stop,
                              const std::function<void(const DistillEpoch&)>& on_epoch) {
  if (auto p = o.validate(); !p.empty()) return Error{join_problems(p)};
  const nn::Index O = policy.obs_size(), A = policy.act_size();
  for (std::size_t i = 0; i < n * static_cast<std::size_t>(O); ++i)
    if (!std::isfinite(obs[i])) return Error{"observation " + std::to_string(i / O) + " is not finite"};
  for (std::size_t i = 0; i < n * static_cast<std::size_t>(A); ++i)
    if (!std::isfinite(labels[i])) return Error{"label " + std::to_string(i / A) + " is not finite"};
  for (int c : o.mirror)
    if (c < 0 || c >= O)
      return Error{"mirror coordinate " + std::to_string(c) + " is outside the observation (0.." + std::to_string(O - 1) + ")"};

  Rng rng(o.seed);
  auto shuffle = [&](std::size_t* first, std::size_t count) {  // Fisher–Yates with our generator
    for (std::size_t i = count; i > 1; --i) std::swap(first[i - 1], first[rng.below(i)]);
  };
  // Whole blocks, in random order, until the share is held out; the rest trains.
  const std::size_t block = static_cast<std::size_t>(o.holdout_block), want = static_cast<std::size_t>(std::ceil(o.holdout * static_cast<double>(n)));
  std::vector<std::size_t> blocks((n + block - 1) / block);
  std::iota(blocks.begin(), blocks.end(), std::size_t{0});
  shuffle(blocks.data(), blocks.size());
  std::vector<std::size_t> order;  // held-out labels first
  order.reserve(n);
  std::size_t b = 0;
  for (; b < blocks.size() && order.size() < want; ++b)
    for (std::size_t i = blocks[b] * block; i < std::min(n, (blocks[b] + 1) * block); ++i) order.push_back(i);
  const std::size_t held = order.size();
  for (; b < blocks.size(); ++b)
    for (std::size_t i = blocks[b] * block; i < std::min(n, (blocks[b] + 1) * block); ++i) order.push_back(i);
  const std::size_t train = n - held;
  if (held == 0 || train < static_cast<std::size_t>(o.batch_size))
    return Error{std::to_string(n) + " labels are too few: " + std::to_string(held) + " held out (blocks of " +
                 std::to_string(block) + ") leave " + std::to_string(train) + ", less than a minibatch of " +
                 std::to_string(o.batch_size)};
  const std::size_t* held_idx = order.data();
  std::size_t* train_idx = order.data() + held;

  nn::Mlp<float>& mlp = policy.mlp();
  const int B = o.batch_size;
  nn::MlpWorkspace<float> ws(mlp.shape(), std::max(B, 4096));
  nn::Matrix<float> x, label_batch, a_work, g_work, d_mean;
  auto holdout_mse = [&] {
    double sum = 0;
    for (std::size_t from = 0; from < held; from += 4096) {
      const std::size_t count = std::min<std::size_t>(4096, held - from);
      gather(obs, O, held_idx + from, count, x);
      gather(labels, A, held_idx + from, count, label_batch);
      const auto y = mlp.forward(x, ws);
      for (nn::Index j = 0; j < y.cols(); ++j)
        for (nn::Index a = 0; a < A; ++a) {
          const double e = std::tanh(y(a, j)) - std::clamp(label_batch(a, j), -0.999f, 0.999f);
          sum += e * e;
        }
    }
    return sum / static_cast<double>(held);
  };

  nn::AdamOptions adam_o;
  adam_o.lr = o.lr;
  nn::AdamState<float> adam(mlp.num_params());
  DistillResult r;
  r.train = train, r.held_out = held;
  r.epochs.push_back({0, 0.0, holdout_mse()});
  if (on_epoch) on_epoch(r.epochs.back());
  nn::Vector<float> best = mlp.params();
  double best_mse = r.epochs.back().holdout_mse;
  for (int epoch = 1; epoch <= o.epochs && !(stop && stop->load()); ++epoch) {
    shuffle(train_idx, train);
    double sum = 0;
    int batches = 0;
    for (std::size_t from = 0; from + static_cast<std::size_t>(B) <= train; from += static_cast<std::size_t>(B)) {
      if (stop && stop->load()) break;
      gather(obs, O, train_idx + from, static_cast<std::size_t>(B), x);
      gather(labels, A, train_idx + from, static_cast<std::size_t>(B), label_batch);
      if (!o.mirror.empty())
        for (int j = 0; j < B; ++j)
          if (rng.below(2) == 1) {
            for (int c : o.mirror) x(c, j) = -x(c, j);
            label_batch.col(j) = -label_batch.col(j);
          }
      const auto mean = mlp.forward(x, ws);
      d_mean.setZero(A, B);
      sum += add_bc_gradient_on_mean(mean, label_batch.data(), 0, 1.0f, a_work, g_work, d_mean);
      ++batches;
      mlp.backward(d_mean, ws, nn::ParamGrad::kOverwrite);
      nn::adam_step<float>(adam_o, adam, mlp.params(), mlp.grads());
    }
    if (batches == 0) break;  // stopped before this epoch's first minibatch
    r.epochs.push_back({epoch, sum / batches, holdout_mse()});
    if (r.epochs.back().holdout_mse < best_mse) best_mse = r.epochs.back().holdout_mse, best = mlp.params(), r.best_epoch = epoch;
    if (on_epoch) on_epoch(r.epochs.back());
  }
  if (o.keep_best) mlp.params() = best;
  return r;
}

}  // namespace rdip::tqc
