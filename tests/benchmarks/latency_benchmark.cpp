// Latency tails of the 1 kHz path (issues 8 and 14): every call of fusion::PoseCorrector::step
// and of seeded forwardKinematics is timed on its own over a long record, the way a real-time
// controller runs it, and the median, p99, p99.9, max and p99.9 / median are printed with the
// settings used, the machine load (/proc/loadavg) and what the machine did meanwhile.
//
//   build/<dir>/tests/latency_benchmark [--cycles N] [--json FILE] [--trace FILE.csv]
//       [--cpu N] [--no-rt] [--ftz] [--warmup N] [--record N] [--period-us P]
//       [--jitter-seconds S] [--callgrind] [--consider-analysis]
//
// --consider-analysis turns CorrectorOptions::consider_analysis on (off by default: the
// covariance of the error the gains leave, beside the filter's; the estimate the same): the
// analysis's share of the step.
// Real-time settings (all on by default; --no-rt turns them off, a refused one is reported
// and the run goes on without it): mlockall(MCL_CURRENT | MCL_FUTURE), malloc told never to
// trim or mmap, 512 KiB of stack prefaulted, the thread pinned to one CPU (the last allowed
// one unless --cpu), SCHED_FIFO priority 80, `--warmup` untimed cycles (default 2000). Each
// call is timed with lfence-fenced rdtsc (calibrated against steady_clock over the run).
// Between replays of the record the thread sleeps 10 ms (untimed): a controller sleeps between
// cycles, and a SCHED_FIFO thread that starves the other tasks of its CPU is stopped by the
// kernel for 50 ms a second (the fair server / RT throttling), a stall no code causes.
// --period-us P paces the steps at P us with clock_nanosleep(TIMER_ABSTIME), as a
// controller's cyclic task does (200 000 cycles at 1000 us take 200 s); the caches are then
// as cold as the other tasks sharing the CPU leave them. The FK loop is never paced.
//
// What the machine did: page faults, voluntary and involuntary context switches during the
// timed loops (getrusage of the thread), the interrupts the pinned CPU took (/proc/interrupts),
// and the machine's own jitter: a loop that only reads the TSC for --jitter-seconds (default
// 0.5) on the same CPU with the same settings, every gap over 1 us counted. A step that lasts
// t_step is hit by such a gap with probability rate * t_step; when that exceeds 0.1 %, p99.9
// is the machine's gap, not the code.
//
// What the code did, per cycle (in the trace, and summarised for the slowest 0.1 %): the
// step's status and flags, its encoder FK's iterations and fallback, the struts it used, and
// (with --trace) the subnormal entries of the 27x27 covariance after the step (untimed). The
// record is replayed cycles / record times: a slow cycle caused by the code is slow at the
// same record index in every replay; one caused by the machine is not (the summary counts the
// slowest cycles whose record index was also among the slowest in another replay, against the
// count expected by chance). --ftz sets flush-to-zero and denormals-are-zero (MXCSR) to show
// whether subnormal arithmetic matters. --callgrind (run under `valgrind --tool=callgrind
// --collect-atstart=no`) collects only inside step() and dumps the instruction count of every
// call (scripts/latency.sh --callgrind summarises them): the code's work per cycle, free of
// the machine.
//
// --scenario FILE [--sensor FILE] times the configuration `hexapose estimate` runs (issue 8's
// "step with all of the above"): the scenario's simulated record (its IMU, encoders and
// commanded poses; seed of the file) and the nominal options of its drawing (tests/common
// nominal_options.hpp: the machine model with flex, play operator and its priors, the sag
// feed-forward, the sensor file's noise, range and filter delay, and for a holding gyro the
// consider compliance and encoder fallback of fusion::adaptToHoldingGyro); --sensor replaces
// the scenario's IMU. --record then caps the record's length.
// Without --scenario, the record: the analytic trajectory of tests/common (1 Hz, 50 mm, 0.1 rad) at 1 kHz with
// exact IMU samples and strut lengths through IK plus white noise (the filter's own IMU
// densities, 1 um on the encoders), 20 000 cycles replayed; the corrector is reset between
// replays outside the timing. FK is seeded by the previous cycle's solution, as `hexapose fk`
// does. CI runs it with --benchmark_min_time=... (the brief run of every benchmark), which
// here means 20 000 cycles and 0.1 s of jitter.
#include <errno.h>
#include <immintrin.h>
#include <malloc.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>
#include <x86intrin.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define HEXAPOSE_HAVE_CALLGRIND 1
#else
#define HEXAPOSE_HAVE_CALLGRIND 0
#endif

#include "alloc_counter.hpp"
#include "analytic_trajectory.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "hexapose/sim/hexapod.hpp"
#include "nominal_options.hpp"

namespace {
using namespace hexapose;

// ---------------------------------------------------------------------------------------
// The record

struct Record {
  std::vector<imu::ImuSample> imu;
  std::vector<StrutLengths> lengths;
  std::vector<Pose> commanded;
  Pose reset_seed;  ///< the pose reset() seeds its FK from
};

Record makeRecord(const Geometry& g, const fusion::CorrectorOptions& options, int n) {
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m, g.R_level_b, g.site.gravity);
  test::AnalyticTrajectory traj;
  traj.T0 = g.T_b_p_home;
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  const double dt = 1e-3;
  std::mt19937_64 rng(14);
  std::normal_distribution<double> normal(0.0, 1.0);
  Record r;
  for (int k = 0; k < n; ++k) {
    const double t = 0.25 + k * dt;  // a turning point: reset() starts at rest
    imu::ImuSample s = imu::exactImuSample(t, traj.motion(t), mount, g_b);
    for (int a = 0; a < 3; ++a) {
      s.f_i[a] += options.ekf.accel_noise_density / std::sqrt(dt) * normal(rng);
      s.w_i[a] += options.ekf.gyro_noise_density / std::sqrt(dt) * normal(rng);
    }
    StrutLengths l = inverseKinematics(g, traj.pose(t));
    for (int j = 0; j < 6; ++j) l[j] += 1e-6 * normal(rng);
    r.imu.push_back(s);
    r.lengths.push_back(l);
    r.commanded.push_back(traj.pose(t));
  }
  r.reset_seed = g.T_b_p_home;
  return r;
}

/// What `--scenario` times: the scenario (its IMU replaced by `sensor_path` when given), the
/// nominal options of its drawing, and at most n samples of its simulated record.
struct ScenarioSetup {
  Geometry geometry;
  fusion::CorrectorOptions options;
  Record record;
  std::string description;
};

bool scenarioSetup(const std::string& scenario_path, const std::string& sensor_path, int n, ScenarioSetup* out,
                   std::string* why) {
  io::ScenarioConfig config = io::loadScenario(scenario_path);
  if (!config.hexapod) {
    *why = scenario_path + ": not a hexapod scenario";
    return false;
  }
  if (!sensor_path.empty()) io::replaceSensor(&config, sensor_path);
  const sim::HexapodScenario& scenario = *config.hexapod;
  const sim::HexapodRunResult run = sim::runHexapod(scenario, config.seed, 0);
  if (!run.summary.ok()) {
    *why = scenario_path + ": the simulation failed: " + run.summary.message;
    return false;
  }
  out->geometry = scenario.geometry;
  out->options = test::nominalOptions(scenario);
  const std::size_t m = std::min(run.imu.size(), static_cast<std::size_t>(n));
  out->record.imu.assign(run.imu.begin(), run.imu.begin() + m);
  out->record.lengths.assign(run.encoders.begin(), run.encoders.begin() + m);
  out->record.commanded.assign(run.T_b_p_commanded.begin(), run.T_b_p_commanded.begin() + m);
  out->record.reset_seed = run.T_b_p_commanded[0];
  out->description = "scenario " + scenario_path + ", sensor " + config.sensor_path + ", seed " +
                     std::to_string(config.seed) + ", nominal machine model";
  return true;
}

// ---------------------------------------------------------------------------------------
// Time: fenced TSC, calibrated against steady_clock

inline std::uint64_t ticks() {
  _mm_lfence();
  const std::uint64_t t = __rdtsc();
  _mm_lfence();
  return t;
}

struct TscClock {
  std::uint64_t tsc0 = 0;
  std::chrono::steady_clock::time_point wall0;
  double ns_per_tick = 1.0;
  void start() {
    wall0 = std::chrono::steady_clock::now();
    tsc0 = ticks();
  }
  void calibrate() {  // over everything since start()
    const auto wall1 = std::chrono::steady_clock::now();
    const std::uint64_t tsc1 = ticks();
    ns_per_tick = std::chrono::duration<double, std::nano>(wall1 - wall0).count() / static_cast<double>(tsc1 - tsc0);
  }
};

// ---------------------------------------------------------------------------------------
// The machine: load, rusage, interrupts of one CPU

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct Usage {
  long minflt = 0, majflt = 0, nvcsw = 0, nivcsw = 0;
};
Usage usageNow() {
  rusage r{};
  getrusage(RUSAGE_THREAD, &r);
  return {r.ru_minflt, r.ru_majflt, r.ru_nvcsw, r.ru_nivcsw};
}
Usage operator-(const Usage& a, const Usage& b) {
  return {a.minflt - b.minflt, a.majflt - b.majflt, a.nvcsw - b.nvcsw, a.nivcsw - b.nivcsw};
}

/// Interrupts taken by `cpu` so far (all sources) and the local timer's alone (LOC).
struct Interrupts {
  long total = 0, timer = 0;
};
Interrupts interruptsOf(int cpu) {
  Interrupts n;
  std::ifstream f("/proc/interrupts");
  std::string line;
  if (cpu < 0 || !std::getline(f, line)) return n;  // header: CPU0 CPU1 ...
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::string name;
    in >> name;
    long v = 0;
    for (int c = 0; c <= cpu; ++c) {
      if (!(in >> v)) {
        v = 0;
        break;
      }
    }
    n.total += v;
    if (name == "LOC:") n.timer = v;
  }
  return n;
}

// ---------------------------------------------------------------------------------------
// Real-time settings

struct Settings {
  long cycles = 200000;
  long warmup = 2000;
  int record = 20000;
  int cpu = -1;
  bool rt = true;
  bool ftz = false;
  bool callgrind = false;
  bool consider_analysis = false;  ///< --consider-analysis: CorrectorOptions::consider_analysis on
  long period_ns = 0;
  double jitter_seconds = 0.5;
  std::string json, trace;
  std::string scenario, sensor;  ///< --scenario / --sensor: the configuration estimate runs
};

struct RtState {
  std::string mlock = "off", stack = "off", affinity = "off", sched = "SCHED_OTHER", malloc = "default";
  int cpu = -1;
};

__attribute__((noinline)) void prefaultStack() {
  constexpr std::size_t kBytes = 512 * 1024;
  volatile char buffer[kBytes];
  for (std::size_t i = 0; i < kBytes; i += 4096) buffer[i] = 0;
  [[maybe_unused]] const char touched = buffer[kBytes - 1];  // a volatile read: the writes stay
}

RtState applyRealTime(const Settings& s) {
  RtState st;
  if (!s.rt) {
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof(set), &set) == 0 && CPU_COUNT(&set) == 1) {
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) st.cpu = c;
    }
    return st;
  }
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  st.malloc = "no trim, no mmap";
  st.mlock = mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? "MCL_CURRENT|MCL_FUTURE"
                                                     : std::string("refused (") + std::strerror(errno) + ")";
  prefaultStack();
  st.stack = "512 KiB prefaulted";
  cpu_set_t allowed;
  int cpu = s.cpu;
  if (cpu < 0 && sched_getaffinity(0, sizeof(allowed), &allowed) == 0) {
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &allowed)) cpu = c;
  }
  if (cpu >= 0) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    if (sched_setaffinity(0, sizeof(one), &one) == 0) {
      st.affinity = "CPU " + std::to_string(cpu);
      st.cpu = cpu;
    } else {
      st.affinity = "CPU " + std::to_string(cpu) + " refused (" + std::strerror(errno) + ")";
    }
  }
  sched_param p{};
  p.sched_priority = 80;
  st.sched = sched_setscheduler(0, SCHED_FIFO, &p) == 0
                 ? "SCHED_FIFO 80"
                 : std::string("SCHED_OTHER (SCHED_FIFO refused: ") + std::strerror(errno) + ")";
  return st;
}

void pauseUntimed(long ns) {
  timespec ts{0, ns};
  nanosleep(&ts, nullptr);
}

// ---------------------------------------------------------------------------------------
// Statistics

struct Tail {
  double median = 0, p99 = 0, p999 = 0, max = 0, mean = 0;  ///< [s]
};

/// Order statistics of d (sorted copy): the value at index floor(q n).
Tail tailOf(std::vector<double> d) {
  std::sort(d.begin(), d.end());
  auto at = [&](double q) { return d[std::min(d.size() - 1, static_cast<size_t>(q * static_cast<double>(d.size())))]; };
  Tail t;
  t.median = at(0.5);
  t.p99 = at(0.99);
  t.p999 = at(0.999);
  t.max = d.back();
  double sum = 0;
  for (double x : d) sum += x;
  t.mean = sum / static_cast<double>(d.size());
  return t;
}

struct Jitter {
  double seconds = 0;    ///< wall time of the loop [s]
  long gaps = 0;         ///< gaps over the threshold
  double rate = 0;       ///< gaps per second [1/s]
  Tail gap;              ///< their durations [s]
  double lost = 0;       ///< fraction of the time in gaps [-]
  double threshold = 0;  ///< [s]
};

/// The machine's own interruptions: a loop doing nothing but read the TSC.
Jitter measureJitter(double seconds, const TscClock& clock, std::vector<std::uint64_t>* buffer) {
  Jitter j;
  j.threshold = 1e-6;
  const auto threshold = static_cast<std::uint64_t>(j.threshold * 1e9 / clock.ns_per_tick);
  const auto end = static_cast<std::uint64_t>(seconds * 1e9 / clock.ns_per_tick);
  const std::uint64_t t0 = ticks();
  std::uint64_t prev = t0, now = t0, lost = 0;
  std::size_t n = 0;
  while ((now = ticks()) - t0 < end) {
    const std::uint64_t gap = now - prev;
    if (gap > threshold) {
      if (n < buffer->size()) (*buffer)[n++] = gap;
      lost += gap;
    }
    prev = now;
  }
  j.seconds = static_cast<double>(now - t0) * clock.ns_per_tick * 1e-9;
  j.gaps = static_cast<long>(n);
  j.rate = static_cast<double>(n) / j.seconds;
  j.lost = static_cast<double>(lost) / static_cast<double>(now - t0);
  if (n > 0) {
    std::vector<double> g(n);
    for (std::size_t i = 0; i < n; ++i) g[i] = static_cast<double>((*buffer)[i]) * clock.ns_per_tick * 1e-9;
    j.gap = tailOf(g);
  }
  return j;
}

void printRow(const char* name, const Tail& t) {
  std::printf("| %-30s | %8.2f | %8.2f | %8.2f | %8.2f | %8.2f | %13.2f |\n", name, t.median * 1e6, t.p99 * 1e6,
              t.p999 * 1e6, t.max * 1e6, t.mean * 1e6, t.p999 / t.median);
}

void jsonTail(std::FILE* f, const char* name, const Tail& t) {
  std::fprintf(f,
               "  \"%s\": {\"median_us\": %.4f, \"p99_us\": %.4f, \"p99_9_us\": %.4f, \"max_us\": %.4f, \"mean_us\": "
               "%.4f, \"p99_9_over_median\": %.4f},\n",
               name, t.median * 1e6, t.p99 * 1e6, t.p999 * 1e6, t.max * 1e6, t.mean * 1e6, t.p999 / t.median);
}

int usage(const char* why) {
  std::fprintf(stderr,
               "latency_benchmark: %s\nusage: latency_benchmark [--cycles N >= 1000] [--json FILE] [--trace FILE] "
               "[--cpu N] [--no-rt] [--ftz] [--warmup N] [--record N >= 100] [--period-us P] [--jitter-seconds S] "
               "[--callgrind] [--consider-analysis] [--scenario FILE [--sensor FILE]]\n",
               why);
  return 2;
}

/// Per-cycle record of the step (preallocated; written in the timed loop only by stores).
struct StepTrace {
  std::vector<std::uint64_t> ticks;
  std::vector<std::int32_t> index;  ///< record index k
  std::vector<std::uint8_t> status, fk_iterations, fk_fallback, struts_used;
  std::vector<std::uint16_t> flags;
  std::vector<std::uint16_t> subnormals;  ///< of the covariance after the step (--trace only)
  explicit StepTrace(long n)
      : ticks(n), index(n), status(n), fk_iterations(n), fk_fallback(n), struts_used(n), flags(n), subnormals(n) {}
};

int subnormalCount(const fusion::MatS& P) {
  int n = 0;
  for (int i = 0; i < P.size(); ++i) n += std::fpclassify(P.data()[i]) == FP_SUBNORMAL;
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  Settings set;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--cycles" && has_value) {
      set.cycles = std::atol(argv[++i]);
    } else if (a == "--warmup" && has_value) {
      set.warmup = std::atol(argv[++i]);
    } else if (a == "--record" && has_value) {
      set.record = std::atoi(argv[++i]);
    } else if (a == "--cpu" && has_value) {
      set.cpu = std::atoi(argv[++i]);
    } else if (a == "--period-us" && has_value) {
      set.period_ns = static_cast<long>(std::atof(argv[++i]) * 1e3);
    } else if (a == "--jitter-seconds" && has_value) {
      set.jitter_seconds = std::atof(argv[++i]);
    } else if (a == "--scenario" && has_value) {
      set.scenario = argv[++i];
    } else if (a == "--sensor" && has_value) {
      set.sensor = argv[++i];
    } else if (a == "--json" && has_value) {
      set.json = argv[++i];
    } else if (a == "--trace" && has_value) {
      set.trace = argv[++i];
    } else if (a == "--no-rt") {
      set.rt = false;
    } else if (a == "--ftz") {
      set.ftz = true;
    } else if (a == "--callgrind") {
      set.callgrind = true;
    } else if (a == "--consider-analysis") {
      set.consider_analysis = true;
    } else if (a.rfind("--benchmark_min_time", 0) == 0) {
      set.cycles = 20000;  // the brief CI run of every benchmark
      set.jitter_seconds = 0.1;
    } else {
      return usage(("unknown argument '" + a + "'").c_str());
    }
  }
  if (set.cycles < 1000) return usage(("--cycles must be >= 1000, got " + std::to_string(set.cycles)).c_str());
  if (set.record < 100) return usage(("--record must be >= 100, got " + std::to_string(set.record)).c_str());
  if (set.warmup < 0 || set.period_ns < 0 || !(set.jitter_seconds >= 0.0) || set.jitter_seconds > 60.0) {
    return usage("--warmup, --period-us >= 0 and --jitter-seconds in [0, 60]");
  }
  if (set.callgrind && !HEXAPOSE_HAVE_CALLGRIND) return usage("--callgrind: built without valgrind/callgrind.h");

  if (!set.sensor.empty() && set.scenario.empty()) return usage("--sensor needs --scenario");
  ScenarioSetup setup;
  if (set.scenario.empty()) {
    setup.geometry = defaultMachineToolGeometry();
    setup.record = makeRecord(setup.geometry, setup.options, set.record);
    setup.description = "analytic record, default options (no machine model)";
  } else {
    std::string why;
    try {
      if (!scenarioSetup(set.scenario, set.sensor, set.record, &setup, &why)) return usage(why.c_str());
    } catch (const std::exception& e) {
      return usage(e.what());
    }
  }
  const Geometry& g = setup.geometry;
  if (set.consider_analysis) setup.options.consider_analysis = true;
  const fusion::CorrectorOptions& options = setup.options;
  const Record& rec = setup.record;
  const int n = static_cast<int>(rec.imu.size());
  const std::string load_before = loadAverage();

  const long cycles = set.cycles;
  StepTrace step_trace(cycles);
  std::vector<std::uint64_t> fk_ticks(static_cast<size_t>(cycles));
  std::vector<std::uint8_t> fk_iterations(static_cast<size_t>(cycles));
  std::vector<std::uint64_t> gap_buffer(1 << 20);
  const bool tracing = !set.trace.empty();

  const RtState rt = applyRealTime(set);
  if (set.ftz) _mm_setcsr(_mm_getcsr() | 0x8040);  // FTZ | DAZ
  TscClock clock;
  clock.start();
  pauseUntimed(20'000'000);  // 20 ms for a first calibration of the TSC (jitter threshold)
  clock.calibrate();

  fusion::PoseCorrector corrector(g, options);
  fusion::CorrectorOutput out;
  EnumArray<fusion::CorrectorStatus, long> statuses{};
  long fk_not_converged = 0;
  // warm-up: the same code on the same data, untimed
  for (long c = 0, k = n; c < set.warmup; ++c, ++k) {
    if (k == n) corrector.reset(rec.imu[0], rec.lengths[0], rec.reset_seed), k = 1;
    corrector.step(rec.imu[k], rec.lengths[k], rec.commanded[k], &out);
  }

  // --- PoseCorrector::step
  const Interrupts irq0 = interruptsOf(rt.cpu);
  const Usage u0 = usageNow();
  const std::size_t alloc0 = test::allocationCount();
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  {
    int k = n;
    for (long c = 0; c < cycles; ++c) {
      if (k == n) {  // replay (untimed)
        if (c > 0 && set.period_ns == 0) {
          // the sleep leaves the caches cold (the first step after it took 22-45 us): the
          // reset and two replayed cycles, untimed, warm them again
          pauseUntimed(10'000'000);
          corrector.reset(rec.imu[0], rec.lengths[0], rec.reset_seed);
          corrector.step(rec.imu[1], rec.lengths[1], rec.commanded[1], &out);
          corrector.step(rec.imu[2], rec.lengths[2], rec.commanded[2], &out);
        }
        corrector.reset(rec.imu[0], rec.lengths[0], rec.reset_seed);
        k = 1;
        clock_gettime(CLOCK_MONOTONIC, &next);
      }
      if (set.period_ns > 0) {
        next.tv_nsec += set.period_ns;
        while (next.tv_nsec >= 1'000'000'000) next.tv_nsec -= 1'000'000'000, ++next.tv_sec;
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      }
#if HEXAPOSE_HAVE_CALLGRIND
      if (set.callgrind) CALLGRIND_TOGGLE_COLLECT;
#endif
      const std::uint64_t t0 = ticks();
      const fusion::CorrectorStatus s = corrector.step(rec.imu[k], rec.lengths[k], rec.commanded[k], &out);
      const std::uint64_t t1 = ticks();
#if HEXAPOSE_HAVE_CALLGRIND
      if (set.callgrind) {
        CALLGRIND_TOGGLE_COLLECT;
        CALLGRIND_DUMP_STATS;
      }
#endif
      const auto i = static_cast<size_t>(c);
      step_trace.ticks[i] = t1 - t0;
      step_trace.index[i] = k;
      step_trace.status[i] = static_cast<std::uint8_t>(s);
      step_trace.flags[i] = static_cast<std::uint16_t>(out.status_flags);
      step_trace.fk_iterations[i] = static_cast<std::uint8_t>(std::min(out.fk.iterations, 255));
      step_trace.fk_fallback[i] = out.fk_used_fallback;
      step_trace.struts_used[i] = static_cast<std::uint8_t>(out.struts_used);
      if (tracing) step_trace.subnormals[i] = static_cast<std::uint16_t>(subnormalCount(corrector.ekf().covariance()));
      ++statuses[s];
      ++k;
    }
  }
  const std::size_t step_allocations = test::allocationCount() - alloc0;
  const Usage u_step = usageNow() - u0;
  const Interrupts irq1 = interruptsOf(rt.cpu);

  // --- forwardKinematics seeded by the previous cycle
  {
    Pose T = g.T_b_p_home;
    for (long c = 0, k = 0; c < set.warmup; ++c, ++k) {
      if (k == n) k = 0, T = g.T_b_p_home;
      Pose T_next;
      forwardKinematics(g, rec.lengths[k], T, &T_next);
      T = T_next;
    }
  }
  const Usage u1 = usageNow();
  const std::size_t alloc1 = test::allocationCount();
  {
    Pose T = g.T_b_p_home;
    int k = 0;
    for (long c = 0; c < cycles; ++c) {
      if (k == n) {
        k = 0, T = g.T_b_p_home;
        if (set.period_ns == 0) pauseUntimed(10'000'000);
      }
      Pose T_next;
      const std::uint64_t t0 = ticks();
      const FkSummary s = forwardKinematics(g, rec.lengths[k], T, &T_next);
      const std::uint64_t t1 = ticks();
      fk_ticks[static_cast<size_t>(c)] = t1 - t0;
      fk_iterations[static_cast<size_t>(c)] = static_cast<std::uint8_t>(std::min(s.iterations, 255));
      if (!s.converged()) ++fk_not_converged;
      T = T_next;
      ++k;
    }
  }
  const std::size_t fk_allocations = test::allocationCount() - alloc1;
  const Usage u_fk = usageNow() - u1;
  const Interrupts irq2 = interruptsOf(rt.cpu);

  clock.calibrate();
  const Jitter jitter = set.jitter_seconds > 0.0 ? measureJitter(set.jitter_seconds, clock, &gap_buffer) : Jitter{};
  const Interrupts irq3 = interruptsOf(rt.cpu);
  const std::string load_after = loadAverage();

  // --- statistics
  std::vector<double> step_time(static_cast<size_t>(cycles)), fk_time(static_cast<size_t>(cycles));
  for (long c = 0; c < cycles; ++c) {
    step_time[static_cast<size_t>(c)] =
        static_cast<double>(step_trace.ticks[static_cast<size_t>(c)]) * clock.ns_per_tick * 1e-9;
    fk_time[static_cast<size_t>(c)] = static_cast<double>(fk_ticks[static_cast<size_t>(c)]) * clock.ns_per_tick * 1e-9;
  }
  const Tail step = tailOf(step_time), fk = tailOf(fk_time);
  double step_seconds = 0, fk_seconds = 0;
  for (long c = 0; c < cycles; ++c) step_seconds += step_time[static_cast<size_t>(c)];
  for (long c = 0; c < cycles; ++c) fk_seconds += fk_time[static_cast<size_t>(c)];

  // The slowest 0.1 % of the steps against all: what the corrector did in them, and whether
  // they recur at the same record index in another replay.
  std::vector<long> order(static_cast<size_t>(cycles));
  for (long c = 0; c < cycles; ++c) order[static_cast<size_t>(c)] = c;
  const long n_slow = std::max(1L, cycles / 1000);
  std::partial_sort(order.begin(), order.begin() + n_slow, order.end(), [&](long a, long b) {
    return step_trace.ticks[static_cast<size_t>(a)] > step_trace.ticks[static_cast<size_t>(b)];
  });
  std::vector<int> slow_at_index(static_cast<size_t>(n), 0);
  double slow_fk_iter = 0, all_fk_iter = 0, slow_struts = 0, all_struts = 0;
  long slow_not_ok = 0, slow_fallback = 0, slow_after_reset = 0;
  for (long i = 0; i < n_slow; ++i) {
    const auto c = static_cast<size_t>(order[static_cast<size_t>(i)]);
    ++slow_at_index[static_cast<size_t>(step_trace.index[c])];
    slow_fk_iter += step_trace.fk_iterations[c];
    slow_struts += step_trace.struts_used[c];
    slow_not_ok += step_trace.status[c] != 0;
    slow_fallback += step_trace.fk_fallback[c];
    slow_after_reset += step_trace.index[c] <= 10;
  }
  for (long c = 0; c < cycles; ++c) {
    all_fk_iter += step_trace.fk_iterations[static_cast<size_t>(c)];
    all_struts += step_trace.struts_used[static_cast<size_t>(c)];
  }
  long recurring = 0;
  for (long i = 0; i < n_slow; ++i) {
    recurring +=
        slow_at_index[static_cast<size_t>(step_trace.index[static_cast<size_t>(order[static_cast<size_t>(i)])])] > 1;
  }
  const double replays = static_cast<double>(cycles) / static_cast<double>(n - 1);
  const double recurring_by_chance = static_cast<double>(n_slow) * std::max(0.0, replays - 1.0) *
                                     static_cast<double>(n_slow) / static_cast<double>(cycles);
  long slow_subnormal = 0, max_subnormal = 0;
  for (long i = 0; i < n_slow; ++i)
    slow_subnormal += step_trace.subnormals[static_cast<size_t>(order[static_cast<size_t>(i)])] > 0;
  for (long c = 0; c < cycles; ++c)
    max_subnormal = std::max<long>(max_subnormal, step_trace.subnormals[static_cast<size_t>(c)]);

  // FK: median time per iteration count
  std::array<std::vector<double>, 8> fk_by_iter;
  for (long c = 0; c < cycles; ++c) {
    const int it = std::min<int>(fk_iterations[static_cast<size_t>(c)], 7);
    fk_by_iter[static_cast<size_t>(it)].push_back(fk_time[static_cast<size_t>(c)]);
  }

  // gaps that would put a step over 3 x its median
  long long_gaps = 0;
  for (long i = 0; i < jitter.gaps; ++i)
    long_gaps += static_cast<double>(gap_buffer[static_cast<size_t>(i)]) * clock.ns_per_tick * 1e-9 > 2.0 * step.median;

  // --- report
  std::printf(
      "latency_benchmark: %ld timed cycles each (a %d-cycle 1 kHz record replayed %.1f times), %ld warm-up, "
      "%u hardware threads\n",
      cycles, n, replays, set.warmup, std::thread::hardware_concurrency());
  std::printf(
      "settings: mlockall %s; malloc %s; stack %s; affinity %s; %s; FTZ/DAZ %s; pacing %s; timer rdtsc "
      "(%.4f ns/tick)%s\n",
      rt.mlock.c_str(), rt.malloc.c_str(), rt.stack.c_str(), rt.affinity.c_str(), rt.sched.c_str(),
      set.ftz ? "on" : "off",
      set.period_ns > 0 ? (std::to_string(set.period_ns / 1000) + " us period").c_str()
                        : "back to back, 10 ms sleep between replays",
      clock.ns_per_tick, set.callgrind ? "; callgrind dumps per step" : "");
  std::printf("configuration: %s%s\n", setup.description.c_str(),
              options.consider_analysis ? ", consider analysis on" : "");
  std::printf("load average (1, 5, 15 min): %s before, %s after\n\n", load_before.c_str(), load_after.c_str());
  std::printf("| %-30s | %8s | %8s | %8s | %8s | %8s | %13s |\n", "per call [us]", "median", "p99", "p99.9", "max",
              "mean", "p99.9/median");
  std::printf("|%s|----------|----------|----------|----------|----------|---------------|\n",
              std::string(32, '-').c_str());
  printRow("PoseCorrector::step", step);
  printRow("forwardKinematics (seeded)", fk);
  std::printf("\nstep statuses:");
  for (const fusion::CorrectorStatus s : enumValues<fusion::CorrectorStatus>())
    if (statuses[s] > 0) std::printf(" %s %ld", toString(s), statuses[s]);
  std::printf("; FK not converged: %ld\n", fk_not_converged);
  std::printf("heap allocations in the timed loops (tests/common allocation counter): step %zu, FK %zu\n",
              step_allocations, fk_allocations);
  std::printf("seeded FK median by iterations:");
  for (int it = 0; it < 8; ++it) {
    if (fk_by_iter[it].empty()) continue;
    std::printf(" %d%s: %.2f us (%zu)", it, it == 7 ? "+" : "", tailOf(fk_by_iter[it]).median * 1e6,
                fk_by_iter[it].size());
  }
  std::printf("\n\nthe machine during the timed loops (thread):\n");
  if (rt.cpu < 0) std::printf("  (not pinned to one CPU: its interrupts are not counted, read 0 below)\n");
  std::printf(
      "  step: %ld minor + %ld major page faults, %ld voluntary + %ld involuntary context switches, "
      "%ld interrupts on the CPU (%ld timer) in %.3f s of steps\n",
      u_step.minflt, u_step.majflt, u_step.nvcsw, u_step.nivcsw, irq1.total - irq0.total, irq1.timer - irq0.timer,
      step_seconds);
  std::printf(
      "  FK:   %ld minor + %ld major page faults, %ld voluntary + %ld involuntary context switches, "
      "%ld interrupts on the CPU (%ld timer) in %.3f s of FK\n",
      u_fk.minflt, u_fk.majflt, u_fk.nvcsw, u_fk.nivcsw, irq2.total - irq1.total, irq2.timer - irq1.timer, fk_seconds);
  if (set.jitter_seconds > 0.0) {
    std::printf(
        "  jitter (a loop reading only the TSC, %.2f s, same CPU and settings): %ld gaps > %.0f us, %.0f /s, "
        "gap median %.2f us, p99 %.2f us, max %.2f us, %.4f %% of the time lost; %ld interrupts (%ld timer), so at "
        "least %ld gaps the guest kernel did not see; "
        "%ld gaps > 2 x the step median (%.0f /s)\n",
        jitter.seconds, jitter.gaps, jitter.threshold * 1e6, jitter.rate, jitter.gap.median * 1e6, jitter.gap.p99 * 1e6,
        jitter.gap.max * 1e6, 100.0 * jitter.lost, irq3.total - irq2.total, irq3.timer - irq2.timer,
        std::max(0L, jitter.gaps - (irq3.total - irq2.total)), long_gaps,
        static_cast<double>(long_gaps) / jitter.seconds);
    std::printf(
        "  a step of the median length is hit by such a gap with probability %.3f %% (p99.9 is the "
        "machine's when this exceeds 0.1 %%)\n",
        100.0 * jitter.rate * step.median);
  }
  std::printf("\nthe slowest %ld steps (0.1 %%, >= %.2f us) against all %ld:\n", n_slow,
              step_time[static_cast<size_t>(order[static_cast<size_t>(n_slow - 1)])] * 1e6, cycles);
  std::printf(
      "  encoder FK iterations %.2f (all %.2f); struts used %.2f (all %.2f); status not ok %ld; FK fallback "
      "%ld; within 10 cycles of a reset %ld\n",
      slow_fk_iter / static_cast<double>(n_slow), all_fk_iter / static_cast<double>(cycles),
      slow_struts / static_cast<double>(n_slow), all_struts / static_cast<double>(cycles), slow_not_ok, slow_fallback,
      slow_after_reset);
  std::printf(
      "  slow at a record index that was also among the slowest in another replay: %ld of %ld (by chance: "
      "%.1f)\n",
      recurring, n_slow, recurring_by_chance);
  if (tracing) {
    std::printf("  covariance entries subnormal after a step: max %ld; in %ld of the slowest steps\n", max_subnormal,
                slow_subnormal);
  }

  if (tracing) {
    std::FILE* f = std::fopen(set.trace.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "latency_benchmark: %s: cannot write: %s\n", set.trace.c_str(), std::strerror(errno));
      return 2;
    }
    std::fprintf(f,
                 "cycle,replay,k,step_ns,fk_ns,status,flags,corrector_fk_iterations,fk_fallback,struts_used,"
                 "bench_fk_iterations,subnormals\n");
    for (long c = 0; c < cycles; ++c) {
      const auto i = static_cast<size_t>(c);
      std::fprintf(f, "%ld,%ld,%d,%.1f,%.1f,%d,%u,%d,%d,%d,%d,%d\n", c, c / (n - 1), step_trace.index[i],
                   step_time[i] * 1e9, fk_time[i] * 1e9, step_trace.status[i], step_trace.flags[i],
                   step_trace.fk_iterations[i], step_trace.fk_fallback[i], step_trace.struts_used[i], fk_iterations[i],
                   step_trace.subnormals[i]);
    }
    std::fclose(f);
  }
  if (!set.json.empty()) {
    std::FILE* f = std::fopen(set.json.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "latency_benchmark: %s: cannot write: %s\n", set.json.c_str(), std::strerror(errno));
      return 2;
    }
    std::fprintf(f, "{\n  \"cycles\": %ld,\n  \"warmup\": %ld,\n  \"record\": %d,\n", cycles, set.warmup, n);
    std::fprintf(f, "  \"loadavg_before\": \"%s\",\n  \"loadavg_after\": \"%s\",\n", load_before.c_str(),
                 load_after.c_str());
    std::fprintf(f, "  \"hardware_threads\": %u,\n", std::thread::hardware_concurrency());
    std::fprintf(f, "  \"configuration\": \"%s\",\n", setup.description.c_str());
    std::fprintf(f,
                 "  \"settings\": {\"mlockall\": \"%s\", \"stack\": \"%s\", \"affinity\": \"%s\", \"scheduler\": "
                 "\"%s\", \"ftz_daz\": %s, \"period_us\": %.1f, \"ns_per_tick\": %.6f},\n",
                 rt.mlock.c_str(), rt.stack.c_str(), rt.affinity.c_str(), rt.sched.c_str(), set.ftz ? "true" : "false",
                 static_cast<double>(set.period_ns) * 1e-3, clock.ns_per_tick);
    jsonTail(f, "corrector_step", step);
    jsonTail(f, "forward_kinematics", fk);
    std::fprintf(f,
                 "  \"machine\": {\"step_minor_faults\": %ld, \"step_major_faults\": %ld, \"step_voluntary_switches\": "
                 "%ld, \"step_involuntary_switches\": %ld, \"step_interrupts\": %ld, \"step_timer_interrupts\": %ld, "
                 "\"fk_minor_faults\": %ld, \"fk_involuntary_switches\": %ld, \"fk_interrupts\": %ld},\n",
                 u_step.minflt, u_step.majflt, u_step.nvcsw, u_step.nivcsw, irq1.total - irq0.total,
                 irq1.timer - irq0.timer, u_fk.minflt, u_fk.nivcsw, irq2.total - irq1.total);
    std::fprintf(f,
                 "  \"jitter\": {\"seconds\": %.4f, \"gaps\": %ld, \"rate_per_s\": %.2f, \"gap_median_us\": %.4f, "
                 "\"gap_p99_us\": %.4f, \"gap_max_us\": %.4f, \"gaps_over_2x_step_median\": %ld, \"lost_fraction\": "
                 "%.6g, \"hit_probability_median_step\": "
                 "%.6g},\n",
                 jitter.seconds, jitter.gaps, jitter.rate, jitter.gap.median * 1e6, jitter.gap.p99 * 1e6,
                 jitter.gap.max * 1e6, long_gaps, jitter.lost, jitter.rate * step.median);
    std::fprintf(f,
                 "  \"slowest\": {\"count\": %ld, \"fk_iterations_mean\": %.4f, \"fk_iterations_mean_all\": %.4f, "
                 "\"not_ok\": %ld, \"recurring_index\": %ld, \"recurring_by_chance\": %.2f},\n",
                 n_slow, slow_fk_iter / static_cast<double>(n_slow), all_fk_iter / static_cast<double>(cycles),
                 slow_not_ok, recurring, recurring_by_chance);
    std::fprintf(f, "  \"statuses\": {");
    bool first = true;
    for (const fusion::CorrectorStatus s : enumValues<fusion::CorrectorStatus>()) {
      if (statuses[s] == 0) continue;
      std::fprintf(f, "%s\"%s\": %ld", first ? "" : ", ", toString(s), statuses[s]);
      first = false;
    }
    std::fprintf(f, "},\n  \"fk_not_converged\": %ld,\n", fk_not_converged);
    std::fprintf(f, "  \"allocations\": {\"step\": %zu, \"fk\": %zu}\n}\n", step_allocations, fk_allocations);
    std::fclose(f);
  }
  return 0;
}
