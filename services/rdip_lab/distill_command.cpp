#include "distill_command.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "core/binary_io.h"
#include "cli/output_file.h"
#include "control/policy_controller.h"
#include "core/stop_signal.h"
#include "policy/observation.h"
#include "trainer/demos.h"
#include "tqc/distill.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip-lab distill";

struct DistillArgs {
  std::string policy, out;
  std::vector<std::string> demos;
  tqc::DistillOptions options;
  std::string keep = "best";
  bool mirror = false;
};

int run_distill(const DistillArgs& a) {
  if (std::filesystem::exists(a.out)) return report_error(kWho, "'" + a.out + "' exists: give another --out"), kBadInput;
  if (Status s = can_write_beside(a.out); !s) return report_error(kWho, s.message()), kOutputFailed;
  auto policy = policy::Policy::load(a.policy);
  if (!policy) return report_error(kWho, policy.message()), kBadInput;
  std::vector<float> obs, labels;
  for (const std::string& f : a.demos) {
    auto d = trainer::load_demos(f);
    if (!d) return report_error(kWho, d.message()), kBadInput;
    const policy::PolicyInfo& info = policy->info();
    if (const std::string m = d->form_mismatch(info.ep_encoding, info.rate_scale, info.u_max,
                                               policy->obs_size(), policy->act_size(), "the policy's");
        !m.empty())
      return report_error(kWho, f + " does not fit the policy: " + m), kBadInput;
    obs.insert(obs.end(), d->obs.begin(), d->obs.end());
    labels.insert(labels.end(), d->label.begin(), d->label.end());
  }
  const std::size_t n = labels.size() / static_cast<std::size_t>(policy->act_size());
  const char* mirrored = a.options.mirror.empty() ? "" : ", mirrored";
  std::printf("rdip-lab distill %s: %zu labels from %zu file(s); %d epochs, batch %d, lr %g, %g held out in blocks of %d, "
              "seed %llu%s\n",
              a.policy.c_str(), n, a.demos.size(), a.options.epochs, a.options.batch_size, a.options.lr,
              a.options.holdout, a.options.holdout_block, static_cast<unsigned long long>(a.options.seed), mirrored);
  StopFlag stop;
  StopOnSignal<StopFlag>::install();
  StopOnSignal<StopFlag>::attach(&stop);
  auto r = tqc::distill(*policy, obs.data(), labels.data(), n, a.options, &stop.flag, [](const tqc::DistillEpoch& e) {
    std::printf("epoch %3d: train mse %.5f, held-out mse %.5f\n", e.epoch, e.train_mse, e.holdout_mse);
    std::fflush(stdout);
  });
  StopOnSignal<StopFlag>::detach();
  if (!r) return report_error(kWho, r.message()), kBadInput;
  const int kept = a.options.keep_best ? r->best_epoch : r->epochs.back().epoch;
  const double before = r->epochs.front().holdout_mse;
  const double kept_mse = r->epochs[static_cast<std::size_t>(kept)].holdout_mse;
  std::string files;
  for (const std::string& f : a.demos) files += (files.empty() ? "" : ", ") + std::filesystem::path(f).filename().string();
  char line[512];
  std::snprintf(line, sizeof line,
                "rdip-lab distill: %zu labels (%s), %d epochs of batch %d at lr %g, seed %llu%s; kept epoch %d (%s), "
                "held-out mse %.5f -> %.5f",
                n, files.c_str(), a.options.epochs, a.options.batch_size, a.options.lr,
                static_cast<unsigned long long>(a.options.seed), mirrored, kept, a.keep.c_str(), before, kept_mse);
  policy->set_notes(policy->info().notes + (policy->info().notes.empty() ? "" : "\n") + line);
  if (auto s = policy->save(a.out); !s) return report_error(kWho, s.message()), kOutputFailed;
  std::printf("%s: kept epoch %d (held-out mse %.5f, was %.5f; best epoch %d); wrote %s\n",
              stop.flag.load() ? "stopped" : "done", kept, kept_mse, before, r->best_epoch, a.out.c_str());
  return kOk;
}

}  // namespace

void add_distill_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<DistillArgs>();
  CLI::App* c = app.add_subcommand("distill", "Fit a policy to the labels of demonstrations files (DAgger with rdip-lab demos --label-only)");
  c->footer("SIGINT or SIGTERM stops after the current minibatch and writes the epoch --keep says, of those so far. Exit status: 0 "
            "written; 2 bad input (one line on stderr); 1 the policy could not be written.");
  tqc::DistillOptions& o = a->options;
  c->add_option("policy", a->policy, "The policy to start from (.rdpol)")->required();
  c->add_option("--demos", a->demos,
                "Demonstrations or label files (rdip-lab demos) in the policy's observation form (their environments "
                "may differ: e.g. labels with and without --param-spread)")
      ->required()->delimiter(',');
  c->add_option("--out", a->out, "Policy file to write (must not exist)")->required();
  // The bounds are tqc::DistillOptions::validate()'s, checked here so that a bad value is refused
  // naming the flag before the policy and the demonstrations are read.
  c->add_option("--epochs", o.epochs, "Passes over the labels")->capture_default_str()->check(finite_at_least(1));
  c->add_option("--batch", o.batch_size, "Labels per minibatch")->capture_default_str()->check(finite_at_least(1));
  c->add_option("--lr", o.lr, "Adam's learning rate")->capture_default_str()->check(interval(0, 1, "()"));
  c->add_option("--holdout", o.holdout, "Share of the labels held out to pick the best epoch by")
      ->capture_default_str()
      ->check(interval(0, 1, "()"));
  c->add_option("--holdout-block", o.holdout_block,
                "Consecutive labels held out together (an episode's are alike; 1: one by one)")
      ->capture_default_str()
      ->check(finite_at_least(1));
  c->add_option("--keep", a->keep, "Which epoch's weights to write: best (held-out error) or last")
      ->check(CLI::IsMember({"best", "last"}))->capture_default_str();
  c->add_option("--seed", o.seed, "Seed of the hold-out draw, the shuffles and the mirror draws")
      ->capture_default_str()
      ->check(whole_number());
  c->add_flag("--mirror", a->mirror,
              "Also fit each label's mirror image, (x, u) -> (-x, -u) (the RDIP's symmetry: the sines and rates "
              "negated, the action too), each minibatch column with probability 1/2");
  c->callback([a, &exit_code] {
    a->options.keep_best = a->keep == "best";
    if (a->mirror) a->options.mirror = policy::mirror_coordinates();
    exit_code = run_distill(*a);
  });
}

}  // namespace rdip::cli
