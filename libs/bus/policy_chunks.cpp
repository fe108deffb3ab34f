#include "bus/policy_chunks.h"

#include <algorithm>
#include <cmath>

namespace rdip::bus {

std::vector<idl::PolicyWeights> split_policy(const float* params, std::size_t n, const std::vector<std::uint32_t>& dims,
                                             std::uint32_t version, std::uint64_t updates) {
  const std::size_t per = idl::kPolicyChunkFloats;
  const std::size_t count = std::max<std::size_t>(1, (n + per - 1) / per);
  std::vector<idl::PolicyWeights> out(count);
  for (std::size_t c = 0; c < count; ++c) {
    idl::PolicyWeights& w = out[c];
    const std::size_t begin = c * per, end = std::min(n, begin + per);
    w.chunk_index(static_cast<std::uint32_t>(c));
    w.chunk_count(static_cast<std::uint32_t>(count));
    w.version(version);
    w.updates(updates);
    w.total_floats(static_cast<std::uint32_t>(n));
    w.offset(static_cast<std::uint32_t>(begin));
    w.dims(dims);
    w.data(std::vector<float>(params + begin, params + end));
  }
  return out;
}

bool PolicyAssembler::add(const idl::PolicyWeights& c) {
  const std::size_t count = c.chunk_count(), total = c.total_floats();
  const bool consistent = count >= 1 && count <= 4096 && c.chunk_index() < count && c.offset() + c.data().size() <= total &&
                          c.data().size() <= idl::kPolicyChunkFloats &&
                          std::all_of(c.data().begin(), c.data().end(), [](float v) { return std::isfinite(v); });
  if (!consistent) {
    ++rejected_;
    return false;
  }
  latest_ = std::max(latest_, c.version());
  if (chunks_.size() != count) chunks_.assign(count, {});
  idl::PolicyWeights& slot = chunks_[c.chunk_index()];
  if (c.version() >= slot.version()) slot = c;
  if (c.version() <= version_) return false;
  std::size_t covered = 0;
  for (const auto& k : chunks_) {
    if (k.version() != c.version() || k.total_floats() != total) return false;
    covered += k.data().size();
  }
  if (covered != total) {
    ++rejected_;
    return false;
  }
  params_.assign(total, 0.0f);
  for (const auto& k : chunks_) std::copy(k.data().begin(), k.data().end(), params_.begin() + k.offset());
  dims_ = c.dims();
  version_ = c.version();
  updates_ = c.updates();
  return true;
}

}  // namespace rdip::bus
