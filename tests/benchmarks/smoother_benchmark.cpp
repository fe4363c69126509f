// Figures of issue 8's smoother rows and issue 15's bounded-memory smoother: the real-time
// filter (PoseCorrector), the whole-record RTS smoother, the windowed one (default windows,
// spilling) and the design card's literal pipeline on a simulated hexapod scenario, each
// against the truth: TCP position and rotation RMS / max and the error above 20 Hz (hp20),
// plus the process's peak memory. Optionally a long record (the scenario's steps repeated,
// a chain break at each repeat) through the windowed smoother: wall time and peak memory.
//   build/<dir>/tests/smoother_benchmark [--scenario FILE] [--sensor FILE] [--seed N]
//                                        [--ringing] [--long-seconds S] [--compliance-states]
// --ringing: the scenario with its structural damping ratio at 0.002 and four back-and-forth
// 20 mm moves with 0.3 s dwells (a stand-in for a record with continuous ringing).
// It also prints the fused and smoothed TCP position RMS by part of the record (the rest before
// the first move, the moves, the rests between, the rest after the last move) and the mean TCP
// error with the RMS about it.
// --compliance-states: the filter estimates the compliance errors c_k as states
// (CorrectorOptions::compliance_states), which the smoother then carries back in time.
// Needs hexapose::io (YAML scenarios); without it (the brief CI run) it says so and exits 0.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hexapose/fusion/card_pipeline.hpp"
#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/fusion/strut_smoother.hpp"
#include "hexapose/sim/hexapod.hpp"
#include "load_average.hpp"
#include "nominal_options.hpp"
#if __has_include("hexapose/io/scenario_yaml.hpp")
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#define HEXAPOSE_SMOOTHER_BENCHMARK_IO 1
#endif

namespace {
using namespace hexapose;

#ifdef HEXAPOSE_SMOOTHER_BENCHMARK_IO

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

using test::loadAverage;

void printRow(const fusion::ErrorRow& r) {
  std::printf("| %-24s | %8.3f | %8.3f | %9.3f | %9.3f | %8.3f | %9.3f |\n", r.id.c_str(), r.position_rms * 1e6,
              r.position_max * 1e6, r.rotation_rms * 1e6, r.rotation_max * 1e6, r.position_hp20_rms * 1e6,
              r.rotation_hp20_rms * 1e6);
}

int run(const std::string& scenario_path, const std::string& sensor_path, long long seed_arg, bool ringing,
        double long_seconds, bool compliance_states) {
  io::ScenarioConfig config = io::loadScenario(scenario_path);
  if (!config.hexapod) {
    std::fprintf(stderr, "smoother_benchmark: %s: not a hexapod scenario\n", scenario_path.c_str());
    return 2;
  }
  if (!sensor_path.empty()) io::replaceSensor(&config, sensor_path);
  sim::HexapodScenario scenario = *config.hexapod;
  if (ringing) {
    scenario.damping_ratio = 0.002;
    const sim::TcpMove first = scenario.moves.front();
    scenario.moves.clear();
    const Vec3 home = scenario.geometry.T_b_p_home.act(scenario.geometry.p_p_tcp);
    for (int i = 0; i < 4; ++i) {
      sim::TcpMove m = first;
      m.position = home + Vec3(i % 2 == 0 ? 0.02 : 0.0, 0.0, 0.0);
      m.dwell = 0.3;
      scenario.moves.push_back(m);
    }
    std::string why;
    if (!scenario.isValid(&why)) {
      std::fprintf(stderr, "smoother_benchmark: ringing variant invalid: %s\n", why.c_str());
      return 2;
    }
  }
  const uint64_t seed = seed_arg >= 0 ? static_cast<uint64_t>(seed_arg) : config.seed;
  std::printf("smoother_benchmark: scenario %s%s%s, sensor %s, seed %llu; load before: %s\n", scenario_path.c_str(),
              ringing ? " (ringing variant)" : "", compliance_states ? ", compliance states on" : "",
              config.sensor_path.c_str(), static_cast<unsigned long long>(seed), loadAverage().c_str());
  const sim::HexapodRunResult run = sim::runHexapod(scenario, seed, 0);
  if (!run.summary.ok()) {
    std::fprintf(stderr, "smoother_benchmark: simulation failed: %s\n", run.summary.message.c_str());
    return 1;
  }
  const Geometry& g = scenario.geometry;
  const size_t n = run.imu.size();
  fusion::CorrectorOptions options = test::nominalOptions(scenario, true);
  options.compliance_states = compliance_states;
  fusion::PoseCorrector corrector(g, options);
  if (corrector.reset(run.imu[0], run.encoders[0], run.T_b_p_commanded[0]) != fusion::CorrectorStatus::Ok) {
    std::fprintf(stderr, "smoother_benchmark: corrector reset failed\n");
    return 1;
  }
  fusion::SmootherOptions whole_options;
  whole_options.max_window_s = 0.0;
  whole_options.memory_records = n;
  fusion::WindowedRtsSmoother whole(g, whole_options), windowed(g, fusion::SmootherOptions{});
  std::vector<Pose> fused, encoder, smoothed, smoothed_windowed;
  whole.setSink([&](double, const Pose& T) { smoothed.push_back(T); });
  windowed.setSink([&](double, const Pose& T) { smoothed_windowed.push_back(T); });
  std::vector<fusion::SmootherStep> steps;
  Pose T_enc = run.T_b_p_commanded[0];
  forwardKinematics(g, run.encoders[0], run.T_b_p_commanded[0], &T_enc);
  double t_filter = 0.0, t_whole = 0.0, t_windowed = 0.0;
  using clock = std::chrono::steady_clock;
  fusion::CorrectorOutput out;
  for (size_t k = 1; k < n; ++k) {
    auto t0 = clock::now();
    corrector.step(run.imu[k], run.encoders[k], run.T_b_p_commanded[k], &out);
    const fusion::SmootherStep step = fusion::smootherStep(corrector, out);
    auto t1 = clock::now();
    whole.push(step);
    auto t2 = clock::now();
    windowed.push(step);
    auto t3 = clock::now();
    t_filter += std::chrono::duration<double>(t1 - t0).count();
    t_whole += std::chrono::duration<double>(t2 - t1).count();
    t_windowed += std::chrono::duration<double>(t3 - t2).count();
    if (long_seconds > 0.0) steps.push_back(step);
    fused.push_back(out.T_b_p_fused);
    Pose T;
    if (forwardKinematics(g, run.encoders[k], T_enc, &T).converged()) T_enc = T;
    encoder.push_back(T_enc);
  }
  auto t0 = clock::now();
  whole.finish();
  auto t1 = clock::now();
  windowed.finish();
  t_whole += std::chrono::duration<double>(t1 - t0).count();
  t_windowed += std::chrono::duration<double>(clock::now() - t1).count();
  const fusion::CardPipelineResult card = fusion::cardPipeline(g, run.imu, run.encoders, run.T_b_p_commanded);
  if (!card.ok()) std::fprintf(stderr, "smoother_benchmark: card pipeline: %s\n", card.message.c_str());

  const std::span<const Pose> truth(run.T_b_p.data() + 1, n - 1);
  const double rate = scenario.sample_rate_hz;
  std::vector<fusion::ErrorRow> rows;
  rows.push_back(fusion::errorRow(g, "encoder_fk", "", encoder, truth, rate));
  rows.push_back(fusion::errorRow(g, "fused", "", fused, truth, rate));
  rows.push_back(fusion::errorRow(g, "fused_smoothed", "", smoothed, truth, rate));
  rows.push_back(fusion::errorRow(g, "fused_smoothed_windowed", "", smoothed_windowed, truth, rate));
  if (card.ok()) {
    rows.push_back(fusion::errorRow(g, "card_pipeline", "", std::span(card.T_b_p).subspan(1), truth, rate));
    rows.push_back(fusion::errorRow(g, "card_pipeline_seed", "", std::span(card.T_b_p_seed).subspan(1), truth, rate));
    rows.push_back(
        fusion::errorRow(g, "imu_strapdown_bias_removed", "", std::span(card.T_b_p_raw).subspan(1), truth, rate));
  }
  std::printf("%zu samples at %.0f Hz; TCP error against the truth [um, urad]:\n", n, rate);
  std::printf("| %-24s | %8s | %8s | %9s | %9s | %8s | %9s |\n", "row", "pos RMS", "pos max", "rot RMS", "rot max",
              "pos hp20", "rot hp20");
  for (const auto& r : rows) printRow(r);
  // Where the error is: the rest before the first move, the moves, the rests between them and
  // the rest after the last one (no future for a smoother there), and the record's mean TCP
  // error (an offset no reading resolves is common to the filter and the smoother: the RMS of
  // either is at least its length) with the RMS about it.
  {
    const Vec3 p_tcp = g.p_p_tcp;
    std::vector<int> part(n - 1);  // 0 first rest, 1 move, 2 rest between moves, 3 rest after the last move
    size_t first_move = n - 1, last_move = 0;
    for (size_t k = 1; k < n; ++k) {
      const Pose& a = run.T_b_p_commanded[k - 1];
      const Pose& b = run.T_b_p_commanded[k];
      const bool moving = (a.act(p_tcp) - b.act(p_tcp)).norm() > 0.0 || !(a.R.array() == b.R.array()).all();
      part[k - 1] = moving ? 1 : 2;
      if (moving) first_move = std::min(first_move, k - 1), last_move = k - 1;
    }
    for (size_t k = 0; k < n - 1; ++k) {
      if (k < first_move) part[k] = 0;
      if (k > last_move) part[k] = 3;
    }
    const char* names[4] = {"rest before the first move", "moves", "rests between moves", "rest after the last move"};
    std::printf("TCP position RMS by part of the record [um] (samples):\n");
    for (int q = 0; q < 4; ++q) {
      double f2 = 0.0, s2 = 0.0;
      long m = 0;
      for (size_t k = 0; k < n - 1; ++k) {
        if (part[k] != q) continue;
        const Vec3 p = truth[k].act(p_tcp);
        f2 += (fused[k].act(p_tcp) - p).squaredNorm(), s2 += (smoothed[k].act(p_tcp) - p).squaredNorm(), ++m;
      }
      if (m > 0) {
        std::printf("  %-27s fused %7.3f smoothed %7.3f (%ld)\n", names[q], std::sqrt(f2 / m) * 1e6,
                    std::sqrt(s2 / m) * 1e6, m);
      }
    }
    for (int e = 0; e < 2; ++e) {
      const std::vector<Pose>& est = e == 0 ? fused : smoothed;
      Vec3 mean = Vec3::Zero();
      for (size_t k = 0; k < n - 1; ++k) mean += est[k].act(p_tcp) - truth[k].act(p_tcp);
      mean /= static_cast<double>(n - 1);
      double about = 0.0;
      for (size_t k = 0; k < n - 1; ++k) about += (est[k].act(p_tcp) - truth[k].act(p_tcp) - mean).squaredNorm();
      std::printf("  %-8s mean TCP error (%.2f, %.2f, %.2f) um, length %.3f um; RMS about it %.3f um\n",
                  e == 0 ? "fused" : "smoothed", mean.x() * 1e6, mean.y() * 1e6, mean.z() * 1e6, mean.norm() * 1e6,
                  std::sqrt(about / static_cast<double>(n - 1)) * 1e6);
    }
  }
  const fusion::SmootherSummary& ws = windowed.summary();
  std::printf(
      "ratios: fused_smoothed / fused position RMS %.3f (target <= 0.6); windowed / whole %.4f; fused_smoothed / "
      "encoder_fk position RMS %.3f, hp20 %.3f\n",
      rows[2].position_rms / rows[1].position_rms, rows[3].position_rms / rows[2].position_rms,
      rows[2].position_rms / rows[0].position_rms, rows[2].position_hp20_rms / rows[0].position_hp20_rms);
  if (card.ok()) {
    std::printf(
        "card pipeline: %zu move windows, bias b_a (%.4g %.4g %.4g) m/s^2, b_g (%.3g %.3g %.3g) rad/s, mean FK "
        "iterations %.2f from the seed, %d FK fallbacks\n",
        card.windows.size() / 2, card.bias.b_a.x(), card.bias.b_a.y(), card.bias.b_a.z(), card.bias.b_g.x(),
        card.bias.b_g.y(), card.bias.b_g.z(), card.mean_fk_iterations, card.fk_fallbacks);
  }
  std::printf(
      "smoother: %ld cycles, %ld smoothed, %ld pass-through, %ld chain breaks (%ld at a strut kept in while the "
      "play shifted its offset); windowed: %ld windows (%ld at a rest), %ld records spilled, peak %zu records in "
      "memory of %zu bytes\n",
      whole.summary().cycles, whole.summary().smoothed, whole.summary().pass_through, whole.summary().chain_breaks,
      whole.summary().play_breaks, ws.windows, ws.windows_at_rest, ws.spilled_records, ws.peak_records_in_memory,
      ws.record_bytes);
  std::printf(
      "time: filter %.2f us/cycle, whole-record smoother %.2f us/cycle, windowed %.2f us/cycle; peak RSS %.1f "
      "MB; load after: %s\n",
      t_filter / (n - 1) * 1e6, t_whole / (n - 1) * 1e6, t_windowed / (n - 1) * 1e6, peakRssMb(),
      loadAverage().c_str());

  if (long_seconds > 0.0) {
    // A long record through the windowed smoother alone: the record's steps repeated (times
    // shifted, no chain break at the seams), windows closed only at their maximum length (the
    // worst case: every window spills beyond memory_records), so memory and time per cycle are
    // those of a long log without rests.
    const double rss_before = peakRssMb();
    fusion::SmootherOptions long_options;
    long_options.min_window_s = long_options.max_window_s;
    fusion::WindowedRtsSmoother smoother(g, long_options);
    long emitted = 0;
    smoother.setSink([&](double, const Pose&) { ++emitted; });
    const double span_t = steps.back().t - steps.front().t + 1.0 / rate;
    const long cycles = static_cast<long>(long_seconds * rate);
    auto s0 = clock::now();
    for (long c = 0; c < cycles; ++c) {
      const size_t i = static_cast<size_t>(c) % steps.size();
      fusion::SmootherStep s = steps[i];
      s.t += span_t * static_cast<double>(static_cast<size_t>(c) / steps.size());
      smoother.push(s);
    }
    smoother.finish();
    const double wall = std::chrono::duration<double>(clock::now() - s0).count();
    std::printf(
        "long record: %.0f s at %.0f Hz (%ld cycles, %ld put out), windowed smoother %.1f s wall (%.1f us/cycle), "
        "peak RSS %.1f MB (%.1f MB before it), %ld records spilled, peak %zu in memory; load: %s\n",
        long_seconds, rate, cycles, emitted, wall, wall / cycles * 1e6, peakRssMb(), rss_before,
        smoother.summary().spilled_records, smoother.summary().peak_records_in_memory, loadAverage().c_str());
  }
  return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  std::string scenario = HEXAPOSE_SOURCE_DIR "/config/scenarios/hexapod-100mm.yaml";
  std::string sensor;
  long long seed = 2003;
  bool ringing = false;
  double long_seconds = 0.0;
  bool compliance_states = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scenario" && i + 1 < argc) {
      scenario = argv[++i];
    } else if (a == "--sensor" && i + 1 < argc) {
      sensor = argv[++i];
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::atoll(argv[++i]);
    } else if (a == "--compliance-states") {
      compliance_states = true;
    } else if (a == "--ringing") {
      ringing = true;
    } else if (a == "--long-seconds" && i + 1 < argc) {
      long_seconds = std::atof(argv[++i]);
    } else if (a.rfind("--benchmark_min_time", 0) == 0) {
      std::printf("smoother_benchmark: brief CI run, no figures (run it without arguments)\n");
      return 0;
    } else {
      std::fprintf(stderr,
                   "smoother_benchmark: unknown argument '%s'\nusage: smoother_benchmark [--scenario FILE] [--sensor "
                   "FILE] [--seed N] [--ringing] [--long-seconds S] [--compliance-states]\n",
                   a.c_str());
      return 2;
    }
  }
#ifdef HEXAPOSE_SMOOTHER_BENCHMARK_IO
  try {
    return run(scenario, sensor, seed, ringing, long_seconds, compliance_states);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "smoother_benchmark: %s\n", e.what());
    return 1;
  }
#else
  (void)seed, (void)ringing, (void)long_seconds, (void)compliance_states;
  std::printf(
      "smoother_benchmark: built without hexapose::io (tests/CMakeLists.txt links benchmarks without it): "
      "cannot read %s\n",
      scenario.c_str());
  return 0;
#endif
}
