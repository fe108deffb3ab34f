// What the tag costs a 1 kHz loop: one telemetry decode and one command encode per period, plain
// (version 1) and authenticated (version 2, HMAC-SHA256). docs/benchmarks.md, "Rig link
// authentication".
#include <benchmark/benchmark.h>

#include "rig_protocol/hmac.h"
#include "rig_protocol/packet.h"

namespace {

using namespace rdip::rig;

const HmacSha256& test_key() {
  static const std::array<std::uint8_t, 32> k{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,
                                               17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32};
  static const HmacSha256 h(k);
  return h;
}

// One loop's link work: decode the rig's telemetry, encode the bridge's command.
void BM_LinkPeriod(benchmark::State& state) {
  const HmacSha256* key = state.range(0) ? &test_key() : nullptr;
  Buffer tele, cmd;
  const std::size_t n = encode(TelemetryPacket{.seq = 7, .stamp_ns = 123, .counts_theta = 42}, tele, key);
  std::uint32_t seq = 0;
  for (auto _ : state) {
    TelemetryPacket t;
    benchmark::DoNotOptimize(decode({tele.data(), n}, t, key));
    benchmark::DoNotOptimize(encode(CommandPacket{.seq = ++seq, .value = 1.5f}, cmd, key));
    benchmark::ClobberMemory();
  }
  state.SetLabel(key ? "authenticated" : "plain");
}
BENCHMARK(BM_LinkPeriod)->Arg(0)->Arg(1);

}  // namespace
