#include "policy/policy.h"

#include <cmath>

#include "core/binary_io.h"

namespace rdip::policy {

namespace {

constexpr char kMagic[8] = {'R', 'D', 'I', 'P', 'P', 'O', 'L', '\0'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kMaxDim = 1 << 16;
constexpr std::uint32_t kMaxLayers = 64;


}  // namespace

Policy Policy::zero(int obs_size, int act_size, const PolicyInfo& info) {
  nn::Mlp<float> mlp({obs_size, {1}, act_size}, 1);
  mlp.params().setZero();
  return Policy(std::move(mlp), info);
}

Status Policy::save(const std::string& path) const { return write_file_atomically(path, serialize()); }

std::vector<std::uint8_t> Policy::serialize() const {
  BinaryWriter w;
  for (char c : kMagic) w.put(c);
  w.put(kVersion);
  const auto dims = mlp_.shape().dims();
  w.put(static_cast<std::uint32_t>(dims.size() - 1));
  for (auto d : dims) w.put(static_cast<std::uint32_t>(d));
  w.put(static_cast<std::uint32_t>(info_.ep_encoding));
  w.put(info_.rate_scale);
  w.put(info_.u_max);
  w.put_string(info_.notes);
  const auto params = mlp_.params();
  w.put_array(params.data(), static_cast<std::size_t>(params.size()));
  std::vector<std::uint8_t> bytes = w.bytes();
  const std::uint64_t sum = fnv1a(bytes.data(), bytes.size());
  const auto* p = reinterpret_cast<const std::uint8_t*>(&sum);
  bytes.insert(bytes.end(), p, p + sizeof sum);
  return bytes;
}

Result<Policy> Policy::load(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return Error{bytes.message()};
  auto fail = [&](const std::string& why) { return Error{"policy file '" + path + "': " + why}; };
  if (bytes->size() < sizeof(kMagic) + 8) return fail("too short to be a policy file");
  std::uint64_t stored_sum;
  std::memcpy(&stored_sum, bytes->data() + bytes->size() - 8, 8);
  if (std::memcmp(bytes->data(), kMagic, sizeof kMagic) != 0) return fail("not an rdip policy file (bad magic)");
  if (fnv1a(bytes->data(), bytes->size() - 8) != stored_sum) return fail("checksum mismatch (truncated or corrupt)");
  bytes->resize(bytes->size() - 8);

  BinaryReader r(std::move(*bytes), path);
  char magic[8];
  for (char& c : magic) (void)r.get(c);
  std::uint32_t version = 0, layers = 0, enc = 0;
  Status s = r.get(version);
  if (s && version != kVersion)
    return fail("format version " + std::to_string(version) + ", this build reads " + std::to_string(kVersion));
  if (s) s = r.get(layers);
  if (s && (layers < 1 || layers > kMaxLayers)) return fail("implausible layer count " + std::to_string(layers));
  std::vector<nn::Index> dims(layers + 1);
  for (auto& d : dims) {
    std::uint32_t v = 0;
    if (s) s = r.get(v);
    if (s && (v < 1 || v > kMaxDim)) return fail("implausible layer size " + std::to_string(v));
    d = v;
  }
  PolicyInfo info;
  if (s) s = r.get(enc);
  if (s && enc > 1) return fail("unknown EP encoding " + std::to_string(enc));
  info.ep_encoding = static_cast<EpEncoding>(enc);
  if (s) s = r.get(info.rate_scale);
  if (s) s = r.get(info.u_max);
  if (s) s = r.get_string(info.notes, 1 << 20);
  if (!s) return fail(s.message());
  if (!(info.rate_scale > 0) || !(info.u_max > 0)) return fail("rate_scale and u_max must be > 0");
  nn::MlpShape shape{dims.front(), {dims.begin() + 1, dims.end() - 1}, dims.back()};
  nn::Mlp<float> mlp(shape, 1);
  auto params = mlp.params();
  s = r.get_array(params.data(), static_cast<std::size_t>(params.size()));
  if (!s) return fail(s.message());
  for (nn::Index i = 0; i < params.size(); ++i)
    if (!std::isfinite(params[i])) return fail("non-finite weight at index " + std::to_string(i));
  if (r.left() != 0) return fail(std::to_string(r.left()) + " unexpected trailing bytes");
  return Policy(std::move(mlp), std::move(info));
}

void Policy::act(const float* obs, int n, float* actions) {
  const auto y = mlp_.forward(nn::ConstMatrixMap<float>(obs, obs_size(), n));
  nn::MatrixMap<float>(actions, act_size(), n) = y.array().tanh().matrix();
}

std::vector<float> get_params(const Policy& p) {
  const auto src = p.mlp().params();
  return {src.data(), src.data() + src.size()};
}

void set_params(Policy& p, const std::vector<float>& theta) {
  auto dst = p.mlp().params();
  for (nn::Index i = 0; i < dst.size(); ++i) dst[i] = theta[static_cast<std::size_t>(i)];
}

}  // namespace rdip::policy
