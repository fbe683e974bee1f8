// What the recorder's own path sustains, DDS aside: samples handed to Recorder::OnSample (the
// receive threads' side: the copy into the hand-over queue) and written by its writer thread
// to an MCAP file in /tmp (chunks, zstd level 1 or none, indexes, the summary at Close), the
// payload a real 189-byte EmgFrame round-robin over the rig's 12 topics. Each iteration records
// 100 000 samples and closes the file; the time is the whole process's CPU (both threads), so
// items_per_second is samples per CPU second: what one core sustains. A run that dropped a
// sample (the queue full because the writer fell behind) is an error, not a figure. The DDS
// side, the recorder on the running rig, is deploy/bench-recorder.sh (docs/benchmarks.md).
#include <benchmark/benchmark.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "emg_payload.h"
#include "tentacle/msg/topic_catalog.h"
#include "tentacle/recording/recorder.h"

namespace tentacle::recording {
namespace {

constexpr std::size_t kSamples = 100'000;

std::vector<RecordedTopic> RigTopics() {
  std::vector<RecordedTopic> topics;
  for (const auto& entry : msg::kTopicCatalog) {
    topics.push_back(
        {std::string(entry.topic), std::string(entry.type_name), std::string(entry.idl)});
  }
  return topics;
}

void BM_Record(benchmark::State& state, mcap::Compression compression) {
  const auto frames = mcap::bench::Frames();
  const auto topics = RigTopics();
  const std::string path = "/tmp/tentacle_recorder_bench_" + std::to_string(::getpid()) + ".mcap";
  std::uint64_t file_bytes = 0, dropped = 0;
  for (auto _ : state) {
    RecorderOptions options;
    options.output_path = path;
    options.compression = compression;
    Recorder recorder(topics, options);
    for (std::size_t i = 0; i < kSamples; ++i) {
      const auto& frame = frames[i % frames.size()];
      recorder.OnSample(i % topics.size(), i + 1, static_cast<std::int64_t>(i) * 1000, frame.data(),
                        frame.size(), 0);
    }
    recorder.Close();
    for (const auto& c : recorder.Counts()) dropped += c.dropped;
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) file_bytes = static_cast<std::uint64_t>(st.st_size);
  }
  ::unlink(path.c_str());
  state.counters["file_bytes_per_sample"] =
      static_cast<double>(file_bytes) / static_cast<double>(kSamples);
  if (dropped > 0) state.SkipWithError("the queue dropped samples: the writer fell behind");
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kSamples));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(kSamples) *
                          static_cast<std::int64_t>(frames[0].size()));
}
BENCHMARK_CAPTURE(BM_Record, zstd, mcap::Compression::kZstd)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Record, none, mcap::Compression::kNone)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tentacle::recording

BENCHMARK_MAIN();
