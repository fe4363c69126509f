// The hand-written CSV reader (hexapose/io/csv.hpp) against libfccp-dev's reader (Ben
// Strasser's fast-cpp-csv-parser, Debian's header <libfccp/csv.h>) on an Allan-style six-axis
// record `t,ax,ay,az,wx,wy,wz` (issue 13: keep ours only if it is the faster). Both stream the
// whole file and sum every cell; the record is written once with io::CsvWriter (shortest
// round-trip doubles, as `simulate` writes them), so its size is what the tools meet.
//
//   csv_reader_benchmark [--rows=N] [--file=PATH] [benchmark flags]
//     --rows  rows of the record (default 100000; the figure is --rows=10000000)
//     --file  where the record is kept (default: the temp folder); reused when it has N rows
//
// Besides time it reports `mismatched_cells`: cells whose fccp value differs from the exact
// std::from_chars value (fccp accumulates digits in floating point: not correctly rounded).
#include <benchmark/benchmark.h>

#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "hexapose/io/csv.hpp"

#if __has_include(<libfccp/csv.h>)
#define CSV_IO_NO_THREAD
#include <libfccp/csv.h>
#define HEXAPOSE_HAVE_FCCP 1
#endif

namespace {

std::string g_file;
long g_rows = 100000;
const std::vector<std::string> kColumns = {"t", "ax", "ay", "az", "wx", "wy", "wz"};

long countRows(const std::string& path) {
  if (!std::filesystem::exists(path)) return -1;
  hexapose::io::CsvReader reader(path, {"t"});
  double t = 0.0;
  long n = 0;
  while (reader.next({&t, 1})) ++n;
  return n;
}

// A zero-input record at 1 kHz: gravity plus white noise and a slow drift, like `simulate`'s.
void writeRecord(const std::string& path, long rows) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  hexapose::io::CsvWriter out(path, kColumns, {"csv_reader_benchmark: six-axis zero-input record, 1 kHz"});
  for (long k = 0; k < rows; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    out << t << 2e-3 * noise(rng) + 1e-7 * t << 2e-3 * noise(rng) << 9.80665 + 2e-3 * noise(rng) << 5e-5 * noise(rng)
        << 5e-5 * noise(rng) << 5e-5 * noise(rng);
    out.endRow();
  }
  out.close();
}

void BM_HexaposeCsvReader(benchmark::State& state) {
  double sum = 0.0;
  for (auto _ : state) {
    hexapose::io::CsvReader reader(g_file, kColumns);
    double row[7];
    long n = 0;
    while (reader.next(row)) {
      for (double v : row) sum += v;
      ++n;
    }
    if (n != g_rows) state.SkipWithError("row count differs");
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * g_rows);
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(std::filesystem::file_size(g_file)));
}
BENCHMARK(BM_HexaposeCsvReader)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef HEXAPOSE_HAVE_FCCP
// fccp needs the `#` lines before the header skipped (its comment policy skips them anywhere).
using FccpReader = ::io::CSVReader<7, ::io::trim_chars<' ', '\t'>, ::io::no_quote_escape<','>, ::io::throw_on_overflow,
                                   ::io::single_line_comment<'#'>>;

void BM_FccpReader(benchmark::State& state) {
  double sum = 0.0;
  for (auto _ : state) {
    FccpReader reader(g_file);
    reader.read_header(::io::ignore_extra_column, "t", "ax", "ay", "az", "wx", "wy", "wz");
    double t, ax, ay, az, wx, wy, wz;
    long n = 0;
    while (reader.read_row(t, ax, ay, az, wx, wy, wz)) {
      sum += t + ax + ay + az + wx + wy + wz;
      ++n;
    }
    if (n != g_rows) state.SkipWithError("row count differs");
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * g_rows);
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(std::filesystem::file_size(g_file)));
}
BENCHMARK(BM_FccpReader)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Not timed: how many cells fccp parses to a different double than the exact parse.
long mismatchedCells() {
  FccpReader fccp(g_file);
  fccp.read_header(::io::ignore_extra_column, "t", "ax", "ay", "az", "wx", "wy", "wz");
  hexapose::io::CsvReader exact(g_file, kColumns);
  double a[7], b[7];
  long mismatched = 0;
  while (exact.next(b) && fccp.read_row(a[0], a[1], a[2], a[3], a[4], a[5], a[6])) {
    for (int c = 0; c < 7; ++c) mismatched += std::memcmp(&a[c], &b[c], sizeof(double)) != 0 ? 1 : 0;
  }
  return mismatched;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--rows=", 0) == 0) {
      const char* v = argv[i] + 7;
      if (std::from_chars(v, v + std::strlen(v), g_rows).ec != std::errc{} || g_rows < 1) {
        std::fprintf(stderr, "csv_reader_benchmark: --rows: expected a positive integer, got '%s'\n", v);
        return 2;
      }
    } else if (arg.rfind("--file=", 0) == 0) {
      g_file = arg.substr(7);
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (g_file.empty()) {
    g_file = (std::filesystem::temp_directory_path() / ("hexapose-allan-" + std::to_string(g_rows) + ".csv")).string();
  }
  if (countRows(g_file) != g_rows) writeRecord(g_file, g_rows);
  std::printf("record: %s, %ld rows, %.1f MB\n", g_file.c_str(), g_rows,
              static_cast<double>(std::filesystem::file_size(g_file)) / 1e6);
#ifdef HEXAPOSE_HAVE_FCCP
  std::printf("fccp cells parsed to another double than std::from_chars: %ld of %ld\n", mismatchedCells(), 7 * g_rows);
#else
  std::printf("libfccp-dev not installed: only the hexapose reader runs\n");
#endif
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
