// TQC's side of the deployable policy (policy/policy.h): the agent's deterministic actor written
// out as a policy, and a policy read back into an actor (fine-tuning by TQC from a distilled or
// fine-tuned policy).
#pragma once

#include "core/result.h"
#include "policy/policy.h"

namespace rdip::tqc {

class Agent;

// The deterministic actor of `agent`: its trunk and the mean rows of its last layer, so that
// action = tanh(mean) in [-1, 1].
policy::Policy export_policy(const Agent& agent, const policy::PolicyInfo& info);

// The reverse of export_policy: the agent's actor becomes `policy` (its trunk and mean
// rows), with the log-std rows of the last layer set to the constant `log_std` (weights 0) —
// the exported file has no spread to restore. The critics, targets and optimiser state are left
// as they are. Errors: the policy's layer sizes differ from the actor's (naming both); the agent
// is unchanged then.
Status init_actor(Agent& agent, const policy::Policy& policy, float log_std);

}  // namespace rdip::tqc
