// Agent::save_checkpoint / load_checkpoint: one file of named records (nn/serialize.h).
//   "tqc.checkpoint"  int64 [format version, 1]
//   "tqc.shape"       int64 [obs, act, N, M, d, #actor hidden, actor hidden..., #critic hidden, ...]
//   "actor.params", "actor.adam.*", then per critic n: "critic<n>.params", "target<n>.params",
//   "critic<n>.adam.*"; "alpha.log" float [1], "alpha.adam.*"; "tqc.counters" int64 [updates];
//   "tqc.rng" int64 [4 words of the generator].
#include <filesystem>
#include <sstream>

#include "core/binary_io.h"
#include "nn/serialize.h"
#include "tqc/agent.h"

namespace rdip::tqc {

namespace {

constexpr std::int64_t kVersion = 1;

std::vector<std::int64_t> shape_record(const TqcOptions& o) {
  std::vector<std::int64_t> s{o.obs_size, o.act_size, o.n_critics, o.n_quantiles, o.quantiles_to_drop};
  s.push_back(static_cast<std::int64_t>(o.actor_hidden.size()));
  s.insert(s.end(), o.actor_hidden.begin(), o.actor_hidden.end());
  s.push_back(static_cast<std::int64_t>(o.critic_hidden.size()));
  s.insert(s.end(), o.critic_hidden.begin(), o.critic_hidden.end());
  return s;
}

std::string describe(const std::vector<std::int64_t>& s) {
  std::string out;
  for (auto v : s) {
    if (!out.empty()) out += ',';
    out += std::to_string(v);
  }
  return out;
}

}  // namespace

Status Agent::save_checkpoint(const std::string& path) const {
  std::ostringstream out(std::ios::binary);
  const std::int64_t version = kVersion;
  Status s = nn::write_record(out, "tqc.checkpoint", &version, 1);
  const auto shape = shape_record(o_);
  if (s) s = nn::write_record(out, "tqc.shape", shape.data(), static_cast<nn::Index>(shape.size()));
  if (s) s = actor_.save_params(out, "actor");
  if (s) s = nn::save_adam_state(out, actor_adam_, "actor.adam");
  for (int n = 0; s && n < o_.n_critics; ++n) {
    const std::string c = "critic" + std::to_string(n), t = "target" + std::to_string(n);
    s = critics_[n].save_params(out, c);
    if (s) s = targets_[n].save_params(out, t);
    if (s) s = nn::save_adam_state(out, critic_adam_[n], c + ".adam");
  }
  if (s) s = nn::write_record(out, "alpha.log", &log_alpha_, 1);
  if (s) s = nn::save_adam_state(out, alpha_adam_, "alpha.adam");
  const std::int64_t counters = updates_;
  if (s) s = nn::write_record(out, "tqc.counters", &counters, 1);
  std::int64_t words[4];
  for (int i = 0; i < 4; ++i) words[i] = static_cast<std::int64_t>(rng_.state()[i]);
  if (s) s = nn::write_record(out, "tqc.rng", words, 4);
  if (!s) return Error{"saving checkpoint '" + path + "': " + s.message()};
  const std::string bytes = out.str();
  return write_file_atomically(path, std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
}

Status Agent::load_checkpoint(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return Error{bytes.message()};
  std::istringstream in(std::string(bytes->begin(), bytes->end()), std::ios::binary);
  auto fail = [&](const std::string& why) { return Error{"checkpoint '" + path + "': " + why}; };

  auto version = nn::read_int64_record(in, "tqc.checkpoint", 1);
  if (!version) return fail("not a TQC checkpoint (" + version.message() + ")");
  if ((*version)[0] != kVersion) return fail("format version " + std::to_string((*version)[0]) + ", this build reads " + std::to_string(kVersion));
  auto shape = nn::read_int64_record(in, "tqc.shape", 64);
  if (!shape) return fail(shape.message());
  const auto expected = shape_record(o_);
  const std::vector<std::int64_t> stored(shape->data(), shape->data() + shape->size());
  if (stored != expected)
    return fail("shape (obs, act, N, M, d, actor, critic) is " + describe(stored) + ", this agent is " + describe(expected));

  Agent tmp = *this;  // loaded in full before anything here changes
  Status s = tmp.actor_.load_params(in, "actor");
  if (s) s = nn::load_adam_state(in, tmp.actor_adam_, "actor.adam");
  for (int n = 0; s && n < o_.n_critics; ++n) {
    const std::string c = "critic" + std::to_string(n), t = "target" + std::to_string(n);
    s = tmp.critics_[n].load_params(in, c);
    if (s) s = tmp.targets_[n].load_params(in, t);
    if (s) s = nn::load_adam_state(in, tmp.critic_adam_[n], c + ".adam");
  }
  if (s) s = nn::read_record(in, "alpha.log", &tmp.log_alpha_, 1);
  if (s) s = nn::load_adam_state(in, tmp.alpha_adam_, "alpha.adam");
  std::int64_t counters = 0, words[4];
  if (s) s = nn::read_record(in, "tqc.counters", &counters, 1);
  if (s) s = nn::read_record(in, "tqc.rng", words, 4);
  if (!s) return fail(s.message());
  tmp.updates_ = counters;
  Rng::State st;
  for (int i = 0; i < 4; ++i) st[i] = static_cast<std::uint64_t>(words[i]);
  tmp.rng_.set_state(st);
  *this = std::move(tmp);
  return Status::Ok();
}

Status save_checkpoint_pair(const Agent& agent, const std::string& ckpt_path, const std::string& state_path,
                            const std::vector<std::uint8_t>& state) {
  if (auto s = agent.save_checkpoint(ckpt_path + ".next"); !s) return s;
  if (auto s = write_file_atomically(state_path + ".next", state); !s) return s;
  std::error_code ec;
  std::filesystem::rename(ckpt_path + ".next", ckpt_path, ec);
  if (!ec) std::filesystem::rename(state_path + ".next", state_path, ec);
  if (ec) return Error{"cannot put the checkpoint '" + ckpt_path + "' in place: " + ec.message()};
  return Status::Ok();
}

Status recover_checkpoint_pair(const std::string& ckpt_path, const std::string& state_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(ckpt_path + ".next")) {  // before the renames: the last pair stands
    fs::remove(ckpt_path + ".next", ec);
    fs::remove(state_path + ".next", ec);
  } else if (fs::exists(state_path + ".next")) {  // between them: the new agent's state
    fs::rename(state_path + ".next", state_path, ec);
  }
  if (ec) return Error{"cannot recover the checkpoint '" + ckpt_path + "': " + ec.message()};
  return Status::Ok();
}

}  // namespace rdip::tqc
