// The MCAP writer and reader (vgt::mcap, docs/recording.md "The file format"):
//  - Write/sync and Write/nosync: one ~300-byte JSON message, as a 250 Hz recording writes
//    them, through McapWriter into 1 MiB chunks, with and without fdatasync after each chunk;
//    200 000 messages a repetition, each repetition into a new file;
//  - Open/summary: McapReader::open of a complete file of 600 000 such messages (about
//    200 MB, 8 channels; a 40-minute session at 250 Hz), which reads the footer and the
//    summary only;
//  - Open/scan: the same file cut by one byte, which the reader scans record by record.
// Files live in $TMPDIR (or /tmp) and the page cache is warm: Open measures the reader, not
// the disk.
#include "vgt/recording/mcap.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using vgt::mcap::McapReader;
using vgt::mcap::McapWriter;

fs::path scratch() {
  const char* t = std::getenv("TMPDIR");
  const fs::path dir = fs::path(t ? t : "/tmp") / ("vgt-bench-mcap-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// A joint-state message of about 300 bytes, as the recorder writes at the control rate.
std::string jointsMessage(std::uint64_t cycle) {
  std::string s = R"({"cycle":)" + std::to_string(cycle) +
                  R"(,"t":12.345678,"L":[0.1234567,0.2345678,0.3456789,0.4567891,0.5678912,)"
                  R"(0.6789123,0.7891234,0.8912345],"Phi":[0.0123456,-0.0234567,0.0345678,)"
                  R"(-0.0456789,0.0567891,-0.0678912,0.0789123,-0.0891234],"Ldot":[0.001,)"
                  R"(0.002,0.003,0.004,0.005,0.006,0.007,0.008],"mode":"jog"})";
  s.resize(300, ' ');
  return s;
}

void writeMessages(benchmark::State& state, bool sync) {
  const fs::path dir = scratch();
  int file = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const std::string path = (dir / ("write-" + std::to_string(file++) + ".mcap")).string();
    McapWriter w;
    McapWriter::Options o;
    o.syncChunks = sync;
    if (!w.open(path, o).ok()) state.SkipWithError("cannot create the file");
    const auto schema = *w.addSchema("vgt.Joints", "jsonschema", R"({"type":"object"})");
    const auto ch = *w.addChannel(schema, "/vgt/joints", "json");
    const std::string data = jointsMessage(0);
    const auto count = static_cast<std::uint64_t>(state.range(0));
    state.ResumeTiming();
    for (std::uint64_t i = 0; i < count; ++i) {
      if (!w.write(ch, i * 4'000'000, i * 4'000'000, data).ok())
        state.SkipWithError("write failed");
    }
    if (!w.close().ok()) state.SkipWithError("close failed");
    state.PauseTiming();
    fs::remove(path);
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  fs::remove_all(dir);
}

void BM_WriteSync(benchmark::State& state) {
  writeMessages(state, true);
}
void BM_WriteNoSync(benchmark::State& state) {
  writeMessages(state, false);
}
BENCHMARK(BM_WriteSync)
    ->Name("Write/sync")
    ->Arg(200000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(5)
    ->UseRealTime();
BENCHMARK(BM_WriteNoSync)
    ->Name("Write/nosync")
    ->Arg(200000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(5)
    ->UseRealTime();

// The large file, written once: complete, and a copy cut by one byte.
struct LargeFile {
  std::string whole, cut;
  LargeFile() {
    const fs::path dir = scratch();
    whole = (dir / "large.mcap").string();
    cut = (dir / "large-cut.mcap").string();
    fs::remove(whole);
    fs::remove(cut);
    McapWriter w;
    McapWriter::Options o;
    o.syncChunks = false;
    (void)w.open(whole, o);
    const auto schema = *w.addSchema("vgt.Joints", "jsonschema", R"({"type":"object"})");
    std::uint16_t ch[8];
    for (int c = 0; c < 8; ++c) ch[c] = *w.addChannel(schema, "/vgt/c" + std::to_string(c), "json");
    for (std::uint64_t i = 0; i < 600000; ++i)
      (void)w.write(ch[i % 8], i * 500'000, i * 500'000, jointsMessage(i));
    (void)w.close();
    fs::copy_file(whole, cut);
    fs::resize_file(cut, fs::file_size(cut) - 1);
  }
  ~LargeFile() {
    fs::remove(whole);
    fs::remove(cut);
    fs::remove(fs::path(whole).parent_path());
  }
};
const LargeFile& largeFile() {
  static const LargeFile f;
  return f;
}

void openFile(benchmark::State& state, bool scan) {
  const LargeFile& f = largeFile();
  const std::string& path = scan ? f.cut : f.whole;
  for (auto _ : state) {
    McapReader r;
    if (!r.open(path).ok() || r.truncated() != scan) state.SkipWithError("open failed");
    benchmark::DoNotOptimize(r.chunks().size());
  }
  state.counters["MB"] = static_cast<double>(fs::file_size(path)) / 1e6;
}
void BM_OpenSummary(benchmark::State& state) {
  openFile(state, false);
}
void BM_OpenScan(benchmark::State& state) {
  openFile(state, true);
}
BENCHMARK(BM_OpenSummary)
    ->Name("Open/summary")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->UseRealTime();
BENCHMARK(BM_OpenScan)
    ->Name("Open/scan")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
