#include "export_onnx_command.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/output_file.h"
#include "core/format.h"
#include "core/rng.h"
#include "policy/onnx.h"
#include "policy/policy.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip export-onnx";

struct ExportArgs {
  std::string policy, out;
  int check = 1000;  // random observations compared after the export
};

int run_export(const ExportArgs& a) {
  if (Status s = output_is_not_an_input(a.out, "OUT", {a.policy}); !s) return report_error(kWho, s.message()), kBadInput;
  auto policy = policy::Policy::load(a.policy);
  if (!policy) return report_error(kWho, policy.message()), kBadInput;
  // Written beside OUT and renamed over it once checked: a graph that fails leaves OUT as it was.
  const std::string tmp = a.out + ".tmp-" + std::to_string(::getpid());
  struct Remove {
    const std::string& path;
    ~Remove() { std::remove(path.c_str()); }
  } remove_tmp{tmp};
  if (auto s = policy::export_onnx(*policy, tmp); !s) return report_error(kWho, s.message()), kOutputFailed;
  auto onnx = policy::OnnxPolicy::load(tmp);
  if (!onnx) return report_error(kWho, "the written model does not read back: " + onnx.message()), kOutputFailed;
  // Observations over the ranges the policy sees: sin/cos in [-1, 1], scaled rates, EP entries.
  Rng rng(1);
  const int d = policy->obs_size();
  std::vector<float> x(static_cast<std::size_t>(d) * a.check);
  for (float& v : x) v = static_cast<float>(rng.uniform(-2, 2));
  std::vector<float> want(static_cast<std::size_t>(policy->act_size()) * a.check), got(want.size());
  policy->act(x.data(), a.check, want.data());
  onnx->act(x.data(), a.check, got.data());
  double worst = 0;
  for (std::size_t k = 0; k < want.size(); ++k) worst = std::max(worst, static_cast<double>(std::abs(want[k] - got[k])));
  if (!(worst < 1e-5))
    return report_error(kWho, "the ONNX graph does not reproduce the policy (its actions differ by up to " +
                                  format_number(worst, 3) + "); " + a.out + " not written"),
           kOutputFailed;
  if (std::rename(tmp.c_str(), a.out.c_str()) != 0)
    return report_error(kWho, "cannot replace '" + a.out + "' by '" + tmp + "': " + std::strerror(errno)), kOutputFailed;
  std::printf("wrote %s (opset %d, %d inputs, %d outputs); the graph's actions on %d random observations differ "
              "from the policy's by at most %.3g\n",
              a.out.c_str(), onnx->opset(), onnx->obs_size(), onnx->act_size(), a.check, worst);
  return kOk;
}

}  // namespace

void add_export_onnx_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* c = app.add_subcommand("export-onnx", "Export a policy (.rdpol) as an ONNX model and check it");
  c->footer("Exit status: 0 written and checked; 2 bad input; 1 not written, or the graph does not reproduce the policy.");
  c->add_option("policy", a->policy, "Exported policy (.rdpol)")->required();
  c->add_option("out", a->out, "ONNX model to write")->required();
  c->add_option("--check", a->check, "Random observations compared after writing")->capture_default_str()->check(CLI::Range(1, 1000000));
  c->callback([a, &exit_code] { exit_code = run_export(*a); });
}

}  // namespace rdip::cli
