// What the MCAP writer and reader sustain on one core (target: the recorder writes >= 100 000
// EmgFrame samples/s; the rig makes ~5 000/s). The payload is a real EmgFrame (tentacle/emg/raw)
// serialized as the recorder receives it: the RTPS encapsulation header and the CDR body, made
// with the generated type and Fast CDR. Write: samples round-robin over 12 channels (the rig's
// topics) into a file in /tmp, chunks of 1 MiB, zstd level 1 or none; the file I/O (to the page
// cache) is in the time. Read: open (the validating pass, every chunk decompressed once) and
// ForEachMessage over a file of 200 000 such samples. Counters: items_per_second = samples/s,
// bytes_per_second = payload bytes/s.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <memory>
#include <string>
#include <vector>

#include "emg_payload.h"
#include "tentacle/mcap/reader.h"
#include "tentacle/mcap/writer.h"

namespace tentacle::mcap {
namespace {

using bench::Frames;

constexpr int kChannels = 12;

std::string BenchPath(const char* name) {
  return "/tmp/tentacle_mcap_bench_" + std::to_string(::getpid()) + "_" + name + ".mcap";
}

// A writer of `path` with one EmgFrame schema and kChannels channels (their ids into `channels`).
std::unique_ptr<Writer> OpenWriter(const std::string& path, Compression compression,
                                   std::uint16_t* channels) {
  WriterOptions options;
  options.compression = compression;
  auto writer = std::make_unique<Writer>(path, options);
  const std::uint16_t schema = writer->AddSchema("tentacle::msg::EmgFrame", "omgidl", "...");
  for (int c = 0; c < kChannels; ++c) {
    channels[c] = writer->AddChannel(schema, "tentacle/topic" + std::to_string(c), "cdr");
  }
  return writer;
}

void SetCounters(benchmark::State& state, std::size_t payload) {
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(payload));
  state.counters["payload_bytes"] = static_cast<double>(payload);
}

void BM_Write(benchmark::State& state, Compression compression) {
  const auto frames = Frames();
  const std::string path = BenchPath("write");
  std::uint16_t channels[kChannels];
  const auto owned = OpenWriter(path, compression, channels);
  Writer& writer = *owned;
  std::uint64_t i = 0;
  for (auto _ : state) {
    const auto& frame = frames[i % frames.size()];
    writer.Write(channels[i % kChannels], static_cast<std::uint32_t>(i), i * 1000 + 50, i * 1000,
                 frame.data(), frame.size());
    ++i;
  }
  writer.Close();
  SetCounters(state, frames[0].size());
  state.counters["file_bytes_per_sample"] =
      static_cast<double>(writer.stats().bytes) / static_cast<double>(writer.stats().messages);
  ::unlink(path.c_str());
}
BENCHMARK_CAPTURE(BM_Write, zstd, Compression::kZstd);
BENCHMARK_CAPTURE(BM_Write, none, Compression::kNone);

constexpr std::size_t kReadSamples = 200'000;

std::string WriteReadFile(Compression compression) {
  const auto frames = Frames();
  const std::string path = BenchPath(compression == Compression::kZstd ? "read_zstd" : "read_none");
  std::uint16_t channels[kChannels];
  const auto owned = OpenWriter(path, compression, channels);
  Writer& writer = *owned;
  for (std::size_t i = 0; i < kReadSamples; ++i) {
    const auto& frame = frames[i % frames.size()];
    writer.Write(channels[i % kChannels], static_cast<std::uint32_t>(i), i * 1000, i * 1000,
                 frame.data(), frame.size());
  }
  writer.Close();
  return path;
}

void BM_ReadOpen(benchmark::State& state, Compression compression) {
  const std::string path = WriteReadFile(compression);
  for (auto _ : state) {
    const Reader reader(path);
    benchmark::DoNotOptimize(reader.message_count());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kReadSamples));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(kReadSamples) *
                          static_cast<std::int64_t>(Frames()[0].size()));
  ::unlink(path.c_str());
}
BENCHMARK_CAPTURE(BM_ReadOpen, zstd, Compression::kZstd)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadOpen, none, Compression::kNone)->Unit(benchmark::kMillisecond);

void BM_ReadForEach(benchmark::State& state, Compression compression) {
  const std::string path = WriteReadFile(compression);
  const Reader reader(path);
  for (auto _ : state) {
    std::uint64_t sum = 0;
    reader.ForEachMessage([&](const MessageView& m) {
      sum += m.size + m.data[m.size - 1];
      return true;
    });
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kReadSamples));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(kReadSamples) *
                          static_cast<std::int64_t>(Frames()[0].size()));
  ::unlink(path.c_str());
}
BENCHMARK_CAPTURE(BM_ReadForEach, zstd, Compression::kZstd)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadForEach, none, Compression::kNone)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tentacle::mcap

BENCHMARK_MAIN();
