// The replay buffer's snapshot (format 3: counters, generator, priorities, the first log segment
// after it and the workers' batches stored, then the store) and its restore: snapshot + log.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "buffer_impl.h"

namespace rdip::replay_buffer {

namespace {
constexpr std::uint64_t kSnapshotMagic = 0x31534252'50494452ULL;  // "RDIPRBS1"
// 1: before prioritized replay; 2: adds the prioritized batch count and priority counters, and the
// store's snapshot of format 2 (its priorities); 3: adds the first log segment after it and the
// workers' batches stored (ingest_log.h).
constexpr std::uint32_t kSnapshotVersion = 3;
}  // namespace

void ReplayBuffer::Impl::save(BinaryWriter& w, std::uint64_t first_segment) const {
  w.put(kSnapshotMagic);
  w.put(kSnapshotVersion);
  for (std::uint64_t v : {stats.inserted(), stats.rejected_nonfinite(), stats.rejected_range(), stats.sampled(),
                          stats.refused_requests(), limiter.inserts(), limiter.samples()})
    w.put(v);
  w.put(rng.state());
  for (std::uint64_t v : {prioritized_batches, stats.priorities_applied(), stats.priorities_stale(),
                          stats.priority_updates_refused()})
    w.put(v);
  w.put(first_segment);
  log.save_sources(w);
  store.save(w);
}

Status ReplayBuffer::Impl::load(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return Error{bytes.message()};
  BinaryReader r(std::move(*bytes), path);
  std::uint64_t magic = 0, v[7] = {}, per[4] = {};
  std::uint32_t version = 0;
  Rng::State st{};
  Status s = r.get(magic);
  if (s && magic != kSnapshotMagic) return Error{path + ": not a replay buffer snapshot"};
  if (s) s = r.get(version);
  if (s && (version < 1 || version > kSnapshotVersion))
    return Error{path + ": snapshot version " + std::to_string(version) + ", this build reads 1 to 3"};
  for (auto& x : v)
    if (s) s = r.get(x);
  if (s) s = r.get(st);
  for (auto& x : per)
    if (s && version >= 2) s = r.get(x);
  if (s && version >= 3) s = r.get(log_first_segment);
  if (s && version >= 3) s = log.load_sources(r);
  if (s) s = store.load(r, std::min<std::uint32_t>(version, 2));  // versions 2 and 3 hold a store of format 2
  if (!s) return s;
  prioritized_batches = per[0];
  stats.priorities_applied(per[1]), stats.priorities_stale(per[2]), stats.priority_updates_refused(per[3]);
  stats.inserted(v[0]), stats.rejected_nonfinite(v[1]), stats.rejected_range(v[2]), stats.sampled(v[3]);
  stats.refused_requests(v[4]);
  limiter.set_counts(v[5], v[6]);
  rng.set_state(st);
  return Status::Ok();
}

Status ReplayBuffer::Impl::snapshot() {
  if (cfg.snapshot_path.empty()) return Status::Ok();
  const auto t0 = clock::now();
  // Everything logged so far is synced into the segment that ends here; the snapshot covers it
  // and replaces it once written.
  auto first = log.begin_snapshot();
  if (!first) return Error{first.message()};
  BinaryWriter w;
  save(w, *first);
  if (auto s = write_file_atomically(cfg.snapshot_path, w.bytes()); !s) return s;
  log.end_snapshot(*first);
  log_first_segment = *first;
  stats.snapshots(stats.snapshots() + 1);
  stats.last_snapshot_s(seconds_since(t0));
  return Status::Ok();
}

// A logged batch back into the store (restore): its rows were checked when first received.
std::uint64_t ReplayBuffer::Impl::restore_batch(const LoggedBatch& b) {
  const int O = b.obs_size, A = b.act_size;
  const std::size_t row = static_cast<std::size_t>(2 * O + A + 2);
  std::uint64_t added = 0;
  for (std::uint32_t i = 0; i < b.count; ++i) {
    const float* x = b.rows + i * row;
    if (store.add(x, x + O, x[O + A], x + O + A + 1, x[2 * O + A + 1] != 0)) ++added;
  }
  stats.inserted(stats.inserted() + added);
  // Not into the rate limiter: its counts come back as of the snapshot, balanced. The samples
  // drawn since are not logged, so counting the replayed inserts alone held the workers back
  // until the learner had sampled them all again (20.5 s to full rate in plane_bench.sh faults).
  return added;
}
Status restore(ReplayBuffer::Impl& m) {
  const BufferConfig& c = m.cfg;
  if (c.snapshot_path.empty()) return Status::Ok();
  const auto t0 = clock::now();
  // A snapshot write cut short by a kill left its temporary file (write_file_atomically's).
  const std::filesystem::path snap(c.snapshot_path);
  const std::string tmp_prefix = snap.filename().string() + ".tmp.";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(snap.parent_path().empty() ? "." : snap.parent_path(), ec))
    if (e.path().filename().string().rfind(tmp_prefix, 0) == 0) std::filesystem::remove(e.path(), ec);
  const bool snapshot = std::filesystem::exists(c.snapshot_path);
  if (snapshot)
    if (auto st = m.load(c.snapshot_path); !st) return Error{"cannot restore the snapshot: " + st.message()};
  const std::uint64_t from_snapshot = m.stats.inserted();
  auto logged = m.log.restore(m.log_first_segment, from_snapshot, [&](const LoggedBatch& b) { return m.restore_batch(b); });
  if (!logged) return Error{"cannot restore the log: " + logged.message()};
  if (snapshot || logged->batches > 0) {
    std::printf("replay_buffer: restored %zu transitions (%llu inserted in all: %llu from %s, %llu from %llu batches in "
                "%llu log segments) in %.2f s\n",
                m.store.size(), static_cast<unsigned long long>(m.stats.inserted()),
                static_cast<unsigned long long>(from_snapshot), snapshot ? c.snapshot_path.c_str() : "no snapshot",
                static_cast<unsigned long long>(logged->transitions), static_cast<unsigned long long>(logged->batches),
                static_cast<unsigned long long>(logged->segments), seconds_since(t0));
    if (logged->torn_bytes > 0)
      std::printf("replay_buffer: dropped %llu bytes of the log's last records, never synced (never acknowledged)\n",
                  static_cast<unsigned long long>(logged->torn_bytes));
    std::fflush(stdout);
  }
  return Status::Ok();
}

}  // namespace rdip::replay_buffer
