#include "apg/apg.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "apg/step_gradient.h"
#include "control/policy_controller.h"
#include "env/batch_env.h"

namespace rdip::apg {

namespace {

using detail::Mat6;
using detail::Vec6;

// Episodes are split into chunks of this many, each one network batch; the chunks' gradients are
// added in chunk order, so the result does not depend on the thread count.
constexpr int kChunk = 16;

struct ChunkResult {
  double sum_return = 0;
  int terminated = 0;
  double max_adjoint = 0;
  std::vector<float> grad;  // summed over the chunk's episodes
};

struct Episode {
  model::State x0;
  model::Equilibrium target;
  model::Coefficients h;  // the episode's model (its own parameters under param_spread)
};

ChunkResult run_chunk(nn::Mlp<float>& net, const RolloutOptions& o, const Episode* episodes, int nb) {
  const env::EnvOptions& e = o.env;
  const int H = o.horizon, obs_size = static_cast<int>(net.shape().input);
  const auto at = [nb](int t, int i) { return static_cast<std::size_t>(t) * nb + i; };
  std::vector<nn::MlpWorkspace<float>> ws;
  ws.reserve(static_cast<std::size_t>(H));
  for (int t = 0; t < H; ++t) ws.emplace_back(net.shape(), nb);
  std::vector<float> obs(static_cast<std::size_t>(obs_size) * nb, 0.0f), action(static_cast<std::size_t>(H) * nb);
  std::vector<model::State> x(static_cast<std::size_t>(H + 1) * nb);
  std::vector<Mat6> jx(static_cast<std::size_t>(H) * nb);
  std::vector<Vec6> ju(jx.size()), rx(jx.size());
  std::vector<double> ru(jx.size());
  std::vector<int> end(static_cast<std::size_t>(nb), H);  // the step a limit ended it at, else H
  ChunkResult res;

  for (int i = 0; i < nb; ++i) x[at(0, i)] = episodes[i].x0;
  for (int t = 0; t < H; ++t) {
    for (int i = 0; i < nb; ++i)
      if (t < end[i])
        policy::write_observation<model::StdTrig>(x[at(t, i)], static_cast<int>(episodes[i].target), e.ep_encoding,
                                               e.rate_scale, obs.data() + static_cast<std::size_t>(i) * obs_size);
    const auto y = net.forward(nn::ConstMatrixMap<float>(obs.data(), obs_size, nb), ws[static_cast<std::size_t>(t)]);
    for (int i = 0; i < nb; ++i) {
      if (t >= end[i]) continue;
      model::State next;
      double u;
      if (!detail::forward_step(episodes[i].h, e, x[at(t, i)], y(0, i), action[at(t, i)], u, next, jx[at(t, i)], ju[at(t, i)])) {
        end[i] = t;
        res.sum_return += e.termination_reward;
        ++res.terminated;
        continue;
      }
      x[at(t + 1, i)] = next;
      res.sum_return += detail::reward_with_gradient(next, u, episodes[i].target,
                                                     rx[at(t, i)], ru[at(t, i)]);
    }
  }

  net.zero_grads();
  std::vector<Vec6> adj(static_cast<std::size_t>(nb), Vec6::Zero());  // dJ/dx_{t+1}, then dJ/dx_t
  std::vector<float> dy(static_cast<std::size_t>(nb));
  const double k = e.rate_scale;
  for (int t = H - 1; t >= 0; --t) {
    for (int i = 0; i < nb; ++i) {
      if (t >= end[i]) {
        dy[i] = 0.0f;
        continue;
      }
      dy[i] = static_cast<float>(detail::backward_step(adj[i], rx[at(t, i)], ru[at(t, i)], jx[at(t, i)], ju[at(t, i)],
                                                        action[at(t, i)], e.u_max, 1.0));
    }
    const auto dobs = net.backward(nn::ConstMatrixMap<float>(dy.data(), 1, nb), ws[static_cast<std::size_t>(t)],
                                   nn::ParamGrad::kAccumulate, nn::InputGrad::kCompute);
    for (int i = 0; i < nb; ++i) {
      if (t >= end[i]) continue;
      detail::add_observation_adjoint(x[at(t, i)], dobs, i, k, adj[i]);
      const double n = adj[i].norm();
      res.max_adjoint = std::max(res.max_adjoint, n);
      if (o.adjoint_clip > 0 && n > o.adjoint_clip) adj[i] *= o.adjoint_clip / n;
    }
  }
  const auto g = net.grads();
  res.grad.assign(g.data(), g.data() + g.size());
  return res;
}

}  // namespace

std::vector<std::string> RolloutOptions::validate() const {
  std::vector<std::string> p = env.validate();
  if (episodes < 1) p.push_back("episodes must be >= 1");
  if (horizon < 1) p.push_back("horizon must be >= 1");
  if (!(adjoint_clip >= 0)) p.push_back("adjoint_clip must be >= 0 (0: off)");
  if (threads < 1) p.push_back("threads must be >= 1");
  for (std::string& q : detail::undifferentiable(env)) p.push_back(std::move(q));
  return p;
}

Result<ReturnGradient> return_gradient(const policy::Policy& policy, const RolloutOptions& o, std::uint64_t seed) {
  if (auto p = o.validate(); !p.empty()) return Error{"apg: " + join_problems(p)};
  // The observation as the policy was trained on it (as the evaluator builds it).
  RolloutOptions opt = o;
  opt.env.ep_encoding = policy.info().ep_encoding;
  opt.env.rate_scale = policy.info().rate_scale;
  if (policy.obs_size() != policy::observation_size(opt.env.ep_encoding) || policy.act_size() != 1)
    return Error{"apg: the policy has " + std::to_string(policy.obs_size()) + " inputs and " +
                 std::to_string(policy.act_size()) + " outputs; its encoding needs " +
                 std::to_string(policy::observation_size(opt.env.ep_encoding)) + " and 1"};
  env::EnvOptions draw = opt.env;
  draw.seed = seed;
  auto made = env::BatchEnv::create(draw, o.episodes);
  if (!made) return Error{made.message()};
  std::vector<Episode> episodes(static_cast<std::size_t>(o.episodes));
  for (int i = 0; i < o.episodes; ++i)
    episodes[static_cast<std::size_t>(i)] = {made->state(i), made->target(i), model::coefficients(made->params(i))};

  const int chunks = (o.episodes + kChunk - 1) / kChunk;
  std::vector<ChunkResult> results(static_cast<std::size_t>(chunks));
  std::atomic<int> next{0};
  auto work = [&] {
    nn::Mlp<float> net = policy.mlp();
    for (int c; (c = next.fetch_add(1)) < chunks;) {
      const int first = c * kChunk, nb = std::min(kChunk, o.episodes - first);
      results[static_cast<std::size_t>(c)] = run_chunk(net, opt, episodes.data() + first, nb);
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < std::min(o.threads, chunks); ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();

  ReturnGradient out;
  std::vector<double> sum(results[0].grad.size(), 0.0);
  for (const ChunkResult& r : results) {
    out.mean_return += r.sum_return;
    out.terminated += r.terminated;
    out.max_adjoint = std::max(out.max_adjoint, r.max_adjoint);
    for (std::size_t j = 0; j < sum.size(); ++j) sum[j] += r.grad[j];
  }
  out.mean_return /= o.episodes;
  out.gradient.resize(sum.size());
  double sq = 0;
  for (std::size_t j = 0; j < sum.size(); ++j) {
    out.gradient[j] = static_cast<float>(sum[j] / o.episodes);
    sq += static_cast<double>(out.gradient[j]) * out.gradient[j];
  }
  out.gradient_norm = std::sqrt(sq);
  return out;
}

}  // namespace rdip::apg
