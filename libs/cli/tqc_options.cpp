#include "cli/tqc_options.h"

#include <cmath>
#include <optional>

#include "core/command_line.h"
#include "core/format.h"

namespace rdip::cli {

namespace {

using Tqc = tqc::TqcOptions;

std::string join(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
  return s;
}

std::string exact(float x) { return format_number(x, 9); }  // a float's exact value

std::optional<float> entropy_in(const std::string& s) {
  const std::optional<double> x = number_in(s);
  if (!x || !std::isfinite(static_cast<float>(*x))) return std::nullopt;
  return static_cast<float>(*x);
}

}  // namespace

TqcCliOptions add_tqc_options(CLI::App& app, Tqc& o) {
  TqcCliOptions t;
  auto add = [&](CLI::Option* opt) { return t.all.push_back(opt), opt; };
  // Sizes are bounded before anything is allocated (issue 27): the bounds are the library's own.
  t.batch = add(app.add_option("--batch", o.batch_size, "Minibatch size")->capture_default_str()->check(in_range(1, Tqc::kMaxBatch)));
  add(app.add_option("--actor-hidden", o.actor_hidden, "Actor hidden layer sizes, e.g. 256,256")
          ->capture_default_str()->check(in_range(1, Tqc::kMaxLayerSize))->delimiter(','));
  add(app.add_option("--critic-hidden", o.critic_hidden, "Critic hidden layer sizes, e.g. 256,256")
          ->capture_default_str()->check(in_range(1, Tqc::kMaxLayerSize))->delimiter(','));
  add(app.add_option("--critics", o.n_critics, "Number of critics N")->capture_default_str()->check(in_range(1, Tqc::kMaxCritics)));
  add(app.add_option("--quantiles", o.n_quantiles, "Quantiles per critic M")->capture_default_str()->check(in_range(1, Tqc::kMaxQuantiles)));
  add(app.add_option("--drop", o.quantiles_to_drop, "Top quantiles dropped per critic d (less than --quantiles)")
          ->capture_default_str()->check(finite_at_least(0)));
  add(app.add_option_function<float>("--lr", [&o](const float& lr) { o.actor_lr = o.critic_lr = o.alpha_lr = lr; },
                                     "Learning rate of actor (unless --actor-lr), critics and entropy coefficient")
          ->default_str(CLI::detail::to_string(o.critic_lr))  // as capture_default_str shows a float
          ->check(as_float(above(0))));
  add(app.add_option_function<float>("--actor-lr", [&o](const float& lr) { if (lr != 0) o.actor_lr = lr; },
                                     "The actor's learning rate, where it should differ from --lr (0: --lr)")
          ->default_str("0")->check(as_float(finite_at_least(0))));
  add(app.add_option("--gamma", o.gamma, "Discount")->capture_default_str()->check(as_float(interval(0, 1, "()"))));
  add(app.add_option("--tau", o.tau, "Polyak factor of the target critics")->capture_default_str()->check(as_float(interval(0, 1, "(]"))));
  add(app.add_option("--initial-alpha", o.initial_alpha, "Entropy coefficient to start from")->capture_default_str()->check(as_float(above(0))));
  add(app.add_flag_callback("--fixed-alpha", [&o] { o.learn_alpha = false; },
                            "Keep the entropy coefficient where it starts (--initial-alpha, or a checkpoint's own; no automatic tuning)"));
  add(app.add_option_function<std::string>(
             "--target-entropy",
             [&o](const std::string& s) {
               o.target_entropy_auto = s == "auto";
               if (!o.target_entropy_auto) o.target_entropy = *entropy_in(s);
             },
             "Entropy the automatic coefficient aims for: a number, or auto (-dim(A) = -1)")
          ->default_str("auto")
          ->check(CLI::Validator(
              [](std::string& s) { return s == "auto" || entropy_in(s) ? std::string() : "must be a number or auto, got '" + s + "'"; },
              "")));
  return t;
}

std::vector<std::string> tqc_argv(const Tqc& o) {
  const Tqc d;
  std::vector<std::string> a = {"--batch", std::to_string(o.batch_size), "--actor-hidden", join(o.actor_hidden),
                                "--critic-hidden", join(o.critic_hidden), "--critics", std::to_string(o.n_critics),
                                "--quantiles", std::to_string(o.n_quantiles), "--drop", std::to_string(o.quantiles_to_drop),
                                "--lr", exact(o.critic_lr), "--gamma", exact(o.gamma), "--tau", exact(o.tau)};
  if (o.actor_lr != o.critic_lr) a.insert(a.end(), {"--actor-lr", exact(o.actor_lr)});
  if (o.initial_alpha != d.initial_alpha) a.insert(a.end(), {"--initial-alpha", exact(o.initial_alpha)});
  if (!o.learn_alpha) a.push_back("--fixed-alpha");
  if (!o.target_entropy_auto) a.insert(a.end(), {"--target-entropy", exact(o.target_entropy)});
  return a;
}

}  // namespace rdip::cli
