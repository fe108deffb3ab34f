// Demonstrations: transitions a teacher produced (`rdip-lab demos`: the MPPI planner of libs/mpc
// refining a policy), in a trainer's observation encoding, which `rdip train --local --demos`
// mixes into every minibatch (a fixed fraction of each batch from them, the rest from the
// agent's own replay: RLPD, Ball et al. 2023, "Efficient online RL with offline data").
//
// File (little-endian, core/binary_io.h: each array and string is its u64 length, then its
// elements): the 8 bytes "RDIPDEMO", u32 version 2, i32 obs_size, i32 act_size, u32 ep_encoding
// (0 scalar, 1 one-hot), f64 rate_scale, f64 u_max, string notes, string environment (version 2:
// environment_key() of the environment they were made in), u64 n, then the n transitions field
// by field as arrays: obs (n x obs_size f32), act (n x act_size f32), reward (n f32), next_obs
// (n x obs_size f32), terminal (n f32, 1 where no bootstrap). Version 3 adds u32 labels_only
// after the environment and a last array, label (n x act_size f32). Versions 1 (no environment)
// and 2 still load: version 1 as made in the default environment (all `rdip-lab demos` could make
// then), both with label = act and labels_only false.
//
// act is the action that moved the system (the transition's, for a critic, and what `rdip train
// --bc-weight` clones); label is what the teacher says the policy should output at obs (what
// `rdip-lab distill` fits). With the planner as teacher they differ where the LQR catch acted (label:
// the policy's own action there, which the catch overrode) and in a labels-only file (`rdip
// demos --label-only`: the deployed controller acted, the planner labelled); with the deployed
// controller as teacher (`--teacher deployed`) they are the same, unless a student acted
// (`--student`, labels only).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"
#include "env/options.h"

namespace rdip::trainer {

struct Demos {
  int obs_size = 0, act_size = 1;
  policy::EpEncoding ep_encoding = policy::EpEncoding::kScalar;
  double rate_scale = 1.0, u_max = 50.0;
  std::string notes;        // who made them: the teacher and its options
  std::string environment;  // environment_key() of the environment they were made in
  bool labels_only = false;  // the transitions are the deployed controller's, the labels the teacher's
  std::vector<float> obs, act, reward, next_obs, terminal, label;

  std::size_t size() const { return reward.size(); }
  // FNV-1a over the transitions and labels: two reads of a file agree on it unless it changed.
  std::uint64_t checksum() const;
  // `l`: the label (null: the label is `a`).
  void add(const float* o, const float* a, float r, const float* next, bool term, const float* l = nullptr);
  // What the trainer's environment must match: "" when it does, else what differs.
  std::string mismatch(const env::EnvOptions& e, int obs_size) const;
  // The observation and action form alone (sizes, EP encoding, rate_scale, u_max): "" when they
  // are these, else what differs, each with `whose` value (e.g. "the environment's").
  std::string form_mismatch(policy::EpEncoding encoding, double rate_scale, double u_max, int obs_size, int act_size,
                            const std::string& whose) const;
};

// What makes transitions of two environments alike beyond the observation's form: the reward
// form, time steps, limits, termination reward, encoders, latency, parameter spread and the
// model parameters, one "name=value" per line (the parameters as model::to_yaml writes them).
std::string environment_key(const env::EnvOptions& e);

// `from`'s transitions after `to`'s (the caller keeps them of one environment and encoding).
void append_demos(Demos& to, const Demos& from);

// Atomically (a reader never sees half a file). Errors: the file cannot be written.
Status save_demos(const std::string& path, const Demos& d);
// Errors: unreadable, wrong magic or version, truncated, inconsistent sizes, non-finite values;
// each names the file.
Result<Demos> load_demos(const std::string& path);

}  // namespace rdip::trainer
