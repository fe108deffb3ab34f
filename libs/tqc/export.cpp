#include "tqc/export.h"

#include <string>
#include <vector>

#include "tqc/agent.h"

namespace rdip::tqc {

policy::Policy export_policy(const Agent& agent, const policy::PolicyInfo& info) {
  const nn::Mlp<float>& actor = agent.actor();
  const nn::MlpShape& s = actor.shape();
  const nn::Index act = s.output / 2;
  nn::Mlp<float> mlp({s.input, s.hidden, act}, 1);
  // Same layout layer by layer; the last layer keeps only its first `act` rows (the mean).
  for (nn::Index l = 0; l < actor.num_layers(); ++l) {
    const auto& src = actor.layer(l);
    auto& dst = mlp.layer(l);
    dst.weight() = src.weight().topRows(dst.out());
    dst.bias() = src.bias().head(dst.out());
  }
  return policy::Policy::from_mlp(std::move(mlp), info);
}

Status init_actor(Agent& agent, const policy::Policy& policy, float log_std) {
  nn::Mlp<float>& actor = agent.actor();
  const nn::MlpShape& s = actor.shape();
  const nn::MlpShape& p = policy.mlp().shape();
  if (p.input != s.input || p.hidden != s.hidden || 2 * p.output != s.output) {
    auto dims = [](const std::vector<nn::Index>& d) {
      std::string t;
      for (auto v : d) {
        if (!t.empty()) t += '-';
        t += std::to_string(v);
      }
      return t;
    };
    return Error{"the policy's layers " + dims(p.dims()) + " do not fit the actor's " + dims(s.dims()) +
                 " (its last layer is the mean and log-std rows)"};
  }
  for (nn::Index l = 0; l < actor.num_layers(); ++l) {
    const auto& src = policy.mlp().layer(l);
    auto& dst = actor.layer(l);
    const nn::Index rows = src.out();
    dst.weight().topRows(rows) = src.weight();
    dst.bias().head(rows) = src.bias();
    if (l + 1 == actor.num_layers()) {
      dst.weight().bottomRows(dst.out() - rows).setZero();
      dst.bias().tail(dst.out() - rows).setConstant(log_std);
    }
  }
  return Status::Ok();
}

}  // namespace rdip::tqc
