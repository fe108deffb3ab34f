#include "eval/evaluator.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/rng.h"
#include "env/batch_env.h"

namespace rdip::eval {

using model::Equilibrium;
using model::State;

std::vector<std::string> EvalOptions::validate() const {
  std::vector<std::string> p = env.validate();
  if (trials < 1) p.push_back("trials must be >= 1");
  if (reward_episodes < 1) p.push_back("reward_episodes must be >= 1");
  if (!(horizon_s > hold_s) || !(hold_s > 0)) p.push_back("need horizon_s > hold_s > 0");
  if (!(recover_s > 0) || !(settle_s >= 0)) p.push_back("need recover_s > 0 and settle_s >= 0");
  if (!(tolerance.angle > 0) || !(tolerance.rate > 0) || !(tolerance.arm_speed > 0))
    p.push_back("tolerances must be > 0");
  if (start_angle_noise < 0 || start_rate_noise < 0) p.push_back("start noise must be >= 0");
  return p;
}

double EvalReport::worst_transition_rate() const {
  double w = 1.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (i != j) w = std::min(w, matrix[i][j].rate());
  return w;
}

double EvalReport::worst_hold_rate() const {
  double w = 1.0;
  for (int i = 0; i < 4; ++i) w = std::min(w, matrix[i][i].rate());
  return w;
}

namespace {

// Instances stepped with the policy for a fixed number of agent steps. An instance whose episode
// ends (a limit violated, or a non-finite state) has failed and is not looked at again; the
// environment's own time limit is set past the horizon so that it never resets one mid-trial.
class Rollout {
 public:
  Rollout(tqc::Policy& policy, env::BatchEnv env) : policy_(policy), env_(std::move(env)),
      alive_(env_.size(), 1), inside_(env_.size(), 0), returns_(env_.size(), 0.0),
      actions_(env_.size()) {}

  env::BatchEnv& env() { return env_; }

  // Steps `steps` agent steps; counts, per instance, the trailing steps within tolerance of
  // `targets[i]` (reset to 0 whenever it leaves).
  void run(int steps, const std::vector<Equilibrium>& targets, const Tolerance& tol) {
    env::StepOutput out;
    for (int k = 0; k < steps; ++k) {
      policy_.act(env_.observations(), env_.size(), actions_.data());
      env_.step(actions_.data(), out);
      for (int i = 0; i < env_.size(); ++i) {
        if (!alive_[i]) continue;
        returns_[i] += out.reward[i];
        if (out.done(i)) {
          alive_[i] = 0;
          continue;
        }
        inside_[i] = within(env_.state(i), targets[i], tol) ? inside_[i] + 1 : 0;
      }
    }
  }
  bool alive(int i) const { return alive_[i] != 0; }
  int inside(int i) const { return inside_[i]; }
  void reset_inside(int i) { inside_[i] = 0; }
  double episode_return(int i) const { return returns_[i]; }

 private:
  tqc::Policy& policy_;
  env::BatchEnv env_;
  std::vector<char> alive_;
  std::vector<int> inside_;
  std::vector<double> returns_;
  std::vector<float> actions_;
};

State perturbed(Equilibrium ep, const EvalOptions& o, Rng& r) {
  State x = model::equilibrium_state(ep);
  const double a = o.start_angle_noise, v = o.start_rate_noise;
  x.theta += r.uniform(-a, a), x.alpha += r.uniform(-a, a), x.beta += r.uniform(-a, a);
  x.dtheta += r.uniform(-v, v), x.dalpha += r.uniform(-v, v), x.dbeta += r.uniform(-v, v);
  return x;
}

int steps_of(double seconds, const env::EnvOptions& e) {
  return static_cast<int>(std::llround(seconds / (e.dt * e.substeps)));
}

}  // namespace

Result<EvalReport> evaluate(tqc::Policy& policy, const EvalOptions& options) {
  if (auto p = options.validate(); !p.empty()) return Error{"evaluation options: " + join_problems(p)};
  EvalOptions o = options;
  const tqc::PolicyInfo& info = policy.info();
  o.env.ep_encoding = info.ep_encoding == tqc::PolicyInfo::EpEncoding::kOneHot ? env::EpEncoding::kOneHot
                                                                              : env::EpEncoding::kScalar;
  o.env.rate_scale = info.rate_scale;
  o.env.u_max = info.u_max;
  if (policy.obs_size() != env::observation_size(o.env.ep_encoding) || policy.act_size() != 1)
    return Error{"policy takes " + std::to_string(policy.obs_size()) + " observations and gives " +
                 std::to_string(policy.act_size()) + " actions; the environment has " +
                 std::to_string(env::observation_size(o.env.ep_encoding)) + " and 1"};
  const int horizon = steps_of(o.horizon_s, o.env), hold = steps_of(o.hold_s, o.env);
  Rng rng(o.seed);
  EvalReport report;

  {  // The transition matrix: 16 cells x trials instances in one batch.
    env::EnvOptions e = o.env;
    e.episode_steps = horizon + 1;
    e.seed = o.seed;
    const int n = 16 * o.trials;
    auto env = env::BatchEnv::create(e, n);
    if (!env) return Error{env.message()};
    Rollout roll(policy, std::move(*env));
    std::vector<Equilibrium> targets(n);
    for (int i = 0; i < n; ++i) {
      const int cell = i / o.trials;
      const auto from = static_cast<Equilibrium>(cell / 4);
      targets[i] = static_cast<Equilibrium>(cell % 4);
      roll.env().reset_to(i, perturbed(from, o, rng), targets[i]);
    }
    roll.run(horizon, targets, o.tolerance);
    for (int i = 0; i < n; ++i) {
      const int cell = i / o.trials;
      Cell& c = report.matrix[cell / 4][cell % 4];
      ++c.trials;
      if (roll.alive(i) && roll.inside(i) >= hold) ++c.successes;
    }
  }

  {  // Mean episode reward over Eq. (15) starts and random targets, as in training.
    env::EnvOptions e = o.env;
    e.seed = o.seed + 1000003;
    auto env = env::BatchEnv::create(e, o.reward_episodes);
    if (!env) return Error{env.message()};
    Rollout roll(policy, std::move(*env));
    std::vector<Equilibrium> targets(o.reward_episodes);
    for (int i = 0; i < o.reward_episodes; ++i) targets[i] = roll.env().target(i);
    roll.run(e.episode_steps, targets, o.tolerance);
    double sum = 0;
    for (int i = 0; i < o.reward_episodes; ++i) sum += roll.episode_return(i);
    report.mean_reward = sum / o.reward_episodes;
    report.reward_episodes = o.reward_episodes;
  }

  {  // Recovery from an impulse on alpha' or beta' at each equilibrium.
    env::EnvOptions e = o.env;
    const int settle = steps_of(o.settle_s, e), after = steps_of(o.recover_s + o.hold_s, e);
    e.episode_steps = settle + after + 1;
    e.seed = o.seed + 2000003;
    const int n = 8 * o.trials;
    auto env = env::BatchEnv::create(e, n);
    if (!env) return Error{env.message()};
    Rollout roll(policy, std::move(*env));
    std::vector<Equilibrium> targets(n);
    for (int i = 0; i < n; ++i) {
      targets[i] = static_cast<Equilibrium>(i / (2 * o.trials));
      roll.env().reset_to(i, perturbed(targets[i], o, rng), targets[i]);
    }
    roll.run(settle, targets, o.tolerance);
    for (int i = 0; i < n; ++i) {
      State x = roll.env().state(i);
      const bool on_beta = (i / o.trials) % 2 == 1;
      (on_beta ? x.dbeta : x.dalpha) += on_beta ? o.impulse_dbeta : o.impulse_dalpha;
      roll.env().reset_to(i, x, targets[i]);
      roll.reset_inside(i);
    }
    roll.run(after, targets, o.tolerance);
    for (int i = 0; i < n; ++i) {
      Cell& c = report.recovery[i / (2 * o.trials)][(i / o.trials) % 2];
      ++c.trials;
      if (roll.alive(i) && roll.inside(i) >= hold) ++c.successes;
    }
  }
  return report;
}

std::string EvalReport::to_json(const EvalOptions& o, const std::string& policy_path) const {
  std::string s = "{\n  \"policy\": \"" + policy_path + "\",\n";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "  \"success_rule\": {\"angle_tol_rad\": %g, \"rate_tol_rad_s\": %g, \"arm_speed_tol_rad_s\": %g, "
                "\"horizon_s\": %g, \"hold_s\": %g, \"start_angle_noise_rad\": %g, \"start_rate_noise_rad_s\": %g},\n",
                o.tolerance.angle, o.tolerance.rate, o.tolerance.arm_speed, o.horizon_s, o.hold_s,
                o.start_angle_noise, o.start_rate_noise);
  s += buf;
  s += "  \"trials\": " + std::to_string(o.trials) + ",\n  \"matrix\": [\n";
  for (int i = 0; i < 4; ++i) {
    s += "    [";
    for (int j = 0; j < 4; ++j) {
      std::snprintf(buf, sizeof buf, "%s%.4f", j ? ", " : "", matrix[i][j].rate());
      s += buf;
    }
    s += i < 3 ? "],\n" : "]\n";
  }
  std::snprintf(buf, sizeof buf,
                "  ],\n  \"matrix_rows\": \"from EP0..EP3\", \"matrix_cols\": \"to EP0..EP3\",\n"
                "  \"worst_transition\": %.4f,\n  \"worst_hold\": %.4f,\n"
                "  \"mean_reward\": %.2f,\n  \"reward_episodes\": %d,\n",
                worst_transition_rate(), worst_hold_rate(), mean_reward, reward_episodes);
  s += buf;
  std::snprintf(buf, sizeof buf, "  \"recovery\": {\"impulse_dalpha\": %g, \"impulse_dbeta\": %g, \"recover_s\": %g, \"rates\": [",
                o.impulse_dalpha, o.impulse_dbeta, o.recover_s);
  s += buf;
  for (int e = 0; e < 4; ++e) {
    std::snprintf(buf, sizeof buf, "%s[%.4f, %.4f]", e ? ", " : "", recovery[e][0].rate(), recovery[e][1].rate());
    s += buf;
  }
  s += "]}\n}\n";
  return s;
}

}  // namespace rdip::eval
