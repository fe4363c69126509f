// `hexapose reduce` and `hexapose bias-fit` end to end: the real-data check against the PEER
// NGA records, the eqs. (8)-(9) contract, the bias.yaml round trip and every bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>

#include "hexapose/io/csv.hpp"
#include "hexapose/io/peer_nga.hpp"
#include "run_command.hpp"

namespace hexapose {
namespace {

const std::string kExe = HEXAPOSE_EXE;
const std::string kPeer = std::string(HEXAPOSE_SHARED_DIR) + "/data/peer-nga/";
constexpr double kG = 9.80665;

class ReduceCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratchDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

std::string csv(const std::vector<double>& t, const std::vector<double>& a) {
  std::ostringstream s;
  s.precision(17);
  s << "t,a\n";
  for (size_t k = 0; k < t.size(); ++k) s << t[k] << "," << a[k] << "\n";
  return s.str();
}

double rmsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s / static_cast<double>(a.size()));
}

double rmsOf(const std::vector<double>& a) { return rmsDiff(a, std::vector<double>(a.size(), 0.0)); }

TEST_F(ReduceCli, TrapezoidWithoutCorrectionReproducesPublishedStrongMotionRecords) {
  // The PEER NGA records are third-party data kept outside the repository (HEXAPOSE_SHARED_DIR).
  if (!std::filesystem::is_directory(kPeer))
    GTEST_SKIP() << "PEER NGA records not found in " << kPeer << " (configure with -DHEXAPOSE_SHARED_DIR=DIR)";
  for (const std::string name : {"RSN1633_MANJIL_ABBAR--L", "RSN1616_DUZCE_362-E"}) {
    const io::PeerRecord at2 = io::loadPeerRecord(kPeer + name + ".AT2");
    const io::PeerRecord vt2 = io::loadPeerRecord(kPeer + name + ".VT2");
    const io::PeerRecord dt2 = io::loadPeerRecord(kPeer + name + ".DT2");
    ASSERT_EQ(at2.values.size(), vt2.values.size());
    ASSERT_EQ(at2.values.size(), dt2.values.size());
    std::vector<double> t(at2.values.size()), a(t.size()), v_ref(t.size()), x_ref(t.size());
    for (size_t k = 0; k < t.size(); ++k) {
      t[k] = k * at2.dt;
      a[k] = at2.values[k] * kG;       // g -> m/s^2
      v_ref[k] = vt2.values[k] / 100;  // cm/s -> m/s
      x_ref[k] = dt2.values[k] / 100;  // cm -> m
    }
    test::writeFile(path("a.csv"), csv(t, a));
    double v_err[2], x_err[2];
    int i = 0;
    for (const std::string rule : {"trapezoid", "rectangle"}) {
      const auto r =
          test::runCommand(kExe + " reduce --accel " + path("a.csv") +
                           " --filter none --reconstruct none --integrator " + rule + " --out " + path("m.csv"));
      ASSERT_EQ(r.exit_code, 0) << r.output;
      const io::CsvColumns m = io::readCsvColumns(path("m.csv"), {"t", "a", "v", "x"});
      ASSERT_EQ(m.rows(), t.size());
      v_err[i] = rmsDiff(m.columns[2], v_ref);
      x_err[i] = rmsDiff(m.columns[3], x_ref);
      ++i;
    }
    // The publisher's integrals are the trapezoid rule: agreement to the 7 printed digits.
    EXPECT_LT(v_err[0], 2e-5 * std::max(1.0, rmsOf(v_ref) / 0.1)) << name;
    EXPECT_LT(v_err[0], 1e-3 * rmsOf(v_ref)) << name;
    EXPECT_LT(x_err[0], 1e-3 * rmsOf(x_ref)) << name;
    // The rectangle rule is visibly different: a check that has the power to fail.
    EXPECT_GT(v_err[1], 10 * v_err[0]) << name;
  }
}

TEST_F(ReduceCli, LinearTrapezoidIsExactlyEquationsEightAndNine) {
  // A record with rest, a move and a bias; the contract: --filter none --integrator trapezoid
  // --reconstruct linear == eqs. (8)-(9) on the cumulative trapezoid integrals over the record.
  const int n = 2001;
  std::vector<double> t(n), a(n);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (int k = 0; k < n; ++k) {
    t[k] = 0.001 * k;
    const double s = std::clamp((t[k] - 0.5) / 1.0, 0.0, 1.0);
    const bool moving = t[k] > 0.5 && t[k] < 1.5;
    a[k] = (moving ? 0.1 * (60 * s - 180 * s * s + 120 * s * s * s) : 0.0) + 0.02 + noise(rng);
  }
  test::writeFile(path("a.csv"), csv(t, a));
  const auto r = test::runCommand(kExe + " reduce --accel " + path("a.csv") +
                                  " --filter none --integrator trapezoid --reconstruct linear --out " + path("m.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const io::CsvColumns m = io::readCsvColumns(path("m.csv"), {"t", "a", "v", "x"});
  std::vector<double> v(n, 0.0), x(n, 0.0);
  for (int k = 1; k < n; ++k) {
    v[k] = v[k - 1] + 0.5 * (t[k] - t[k - 1]) * (a[k - 1] + a[k]);
    x[k] = x[k - 1] + 0.5 * (t[k] - t[k - 1]) * (v[k - 1] + v[k]);
  }
  const double T = t[n - 1] - t[0], v0 = v[0], vT = v[n - 1], x0 = x[0];
  for (int k = 0; k < n; ++k) {
    const double tau = t[k] - t[0];
    EXPECT_NEAR(m.columns[1][k], a[k], 0.0);
    EXPECT_NEAR(m.columns[2][k], v[k] + tau * (v0 - vT) / T - v0, 1e-14) << k;
    EXPECT_NEAR(m.columns[3][k], x[k] + tau * tau * (v0 - vT) / (2 * T) - v0 * tau - x0, 1e-14) << k;
  }
}

TEST_F(ReduceCli, BiasFitRecoversTheDriftAndReduceRemovesIt) {
  std::vector<double> t(3601), y(3601);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 1e-4);
  for (int k = 0; k <= 3600; ++k) {
    t[k] = k;
    y[k] = 0.05 + 0.02 * std::exp(-k / 900.0) + noise(rng);
  }
  test::writeFile(path("zero.csv"), csv(t, y));
  const auto fit = test::runCommand(kExe + " bias-fit --zero-input " + path("zero.csv") + " --out " + path("b.yaml"));
  ASSERT_EQ(fit.exit_code, 0) << fit.output;
  EXPECT_NE(fit.output.find("C0 = "), std::string::npos);
  EXPECT_NE(fit.output.find("autocorrelation lag 1"), std::string::npos);
  const std::string yaml = test::readFile(path("b.yaml"));
  EXPECT_NE(yaml.find("model: exponential-drift"), std::string::npos);
  EXPECT_NE(yaml.find("unit: m/s^2"), std::string::npos);
  // A constant record of 0.05 + 0.02 exp(-t/900) read 600 s after power-on: removing the model
  // leaves almost nothing to integrate.
  std::vector<double> tr(1001), ar(1001);
  for (int k = 0; k <= 1000; ++k) {
    tr[k] = 0.001 * k;
    ar[k] = 0.05 + 0.02 * std::exp(-(600.0 + tr[k]) / 900.0);
  }
  test::writeFile(path("a.csv"), csv(tr, ar));
  const auto red =
      test::runCommand(kExe + " reduce --accel " + path("a.csv") + " --bias-model " + path("b.yaml") +
                       " --time-since-power-on 600 --filter none --reconstruct none --out " + path("m.csv"));
  ASSERT_EQ(red.exit_code, 0) << red.output;
  const io::CsvColumns m = io::readCsvColumns(path("m.csv"), {"t", "a", "v", "x"});
  EXPECT_LT(std::abs(m.columns[1].back()), 2e-5);
  EXPECT_LT(std::abs(m.columns[3].back()), 1e-5);
  // Strict keys: a typo in bias.yaml is an error naming the file and the key.
  test::writeFile(path("bad.yaml"), yaml + "c2: 1.0\n");
  const auto bad = test::runCommand(kExe + " reduce --accel " + path("a.csv") + " --bias-model " + path("bad.yaml") +
                                    " --out " + path("m.csv"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("bad.yaml"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("c2"), std::string::npos) << bad.output;
}

TEST_F(ReduceCli, BadInputsGiveOneClearError) {
  struct Case {
    std::string name, text, extra, expect;
  };
  std::string moving = "t,a\n";
  for (int k = 0; k < 1000; ++k) moving += std::to_string(0.001 * k) + "," + std::to_string(k < 500 ? 0.0 : 1.0) + "\n";
  const std::vector<Case> cases = {
      {"duplicate t", "t,a\n0,0\n0.001,0\n0.001,0\n0.003,0\n", "--reconstruct none", "repeats"},
      {"decreasing t", "t,a\n0,0\n0.002,0\n0.001,0\n0.003,0\n", "--reconstruct none", "before"},
      {"NaN", "t,a\n0,0\n0.001,nan\n0.002,0\n0.003,0\n", "--reconstruct none", ":3"},
      {"too short", "t,a\n0,0\n0.001,0\n", "--reconstruct none", "too short"},
      {"no rest after", moving, "--filter none", "rest"},
      {"no column", "t,b\n0,0\n0.001,0\n0.002,0\n", "", "volts"},
      {"bad flag", "t,a\n0,0\n0.001,0\n0.002,0\n", "--integrator euler", "--integrator"},
      {"window outside", "t,a\n0,0\n0.001,0\n0.002,0\n", "--filter none --window 5,9", "not inside the record"},
      {"quadratic without encoder", moving, "--filter none --window 0.1,0.9 --reconstruct quadratic", "encoder"},
  };
  for (const auto& c : cases) {
    test::writeFile(path("a.csv"), c.text);
    const auto r =
        test::runCommand(kExe + " reduce --accel " + path("a.csv") + " " + c.extra + " --out " + path("m.csv"));
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.name << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << c.name << ": " << r.output;
  }
  test::writeFile(path("z.csv"), "t,a\n0,0\n1,0\n1,0\n");
  const auto r = test::runCommand(kExe + " bias-fit --zero-input " + path("z.csv") + " --out " + path("b.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("z.csv:4"), std::string::npos) << r.output;
  test::writeFile(path("z.csv"), "t,a\n0,0\n1,0\n2,0\n");
  const auto s = test::runCommand(kExe + " bias-fit --zero-input " + path("z.csv") + " --out " + path("b.yaml"));
  EXPECT_EQ(s.exit_code, 2) << s.output;
  EXPECT_NE(s.output.find("too short"), std::string::npos) << s.output;
}

// A number the FIR or the smoother refused naming its own field ("fir: transition_hz must be
// > 0"), or that was silently ignored (--time-since-power-on without --bias-model, a NaN one
// with it; --encoder-sigma without --encoder or without the smoother, --cutoff with --filter
// none), stops with one line naming the flag, exit 2.
// Without the checks every case would run on the one-second record of zeros below (rc 0).
TEST_F(ReduceCli, BadNumbersGiveOneLineNamingTheOption) {
  std::string zeros = "t,a\n", encoder = "t,x\n";
  for (int k = 0; k < 1000; ++k)
    zeros += std::to_string(0.001 * k) + ",0\n", encoder += std::to_string(0.001 * k) + ",0\n";
  test::writeFile(path("a.csv"), zeros);
  test::writeFile(path("x.csv"), encoder);
  test::writeFile(path("b.yaml"),
                  "model: exponential-drift\nunit: m/s^2\nc0: 0.01\nc1: 0.002\ntime_constant_s: 600\nt0_s: 0\n");
  const std::string bias = " --bias-model " + path("b.yaml"), enc = " --encoder " + path("x.csv");
  struct Case {
    std::string flags, expected;
  };
  for (const Case& c : {
           Case{" --cutoff 0", "--cutoff: expected a frequency [Hz] > 0 and finite, got '0'"},
           Case{" --cutoff inf", "--cutoff: expected a frequency [Hz] > 0 and finite, got 'inf'"},
           Case{" --transition -40", "--transition: expected a width [Hz] > 0 and finite, got '-40'"},
           Case{" --attenuation nan", "--attenuation: expected an attenuation [dB] > 0 and < 200, got 'nan'"},
           Case{" --attenuation 200", "--attenuation: expected an attenuation [dB] > 0 and < 200, got '200'"},
           Case{" --time-since-power-on 7200", "--time-since-power-on requires --bias-model"},
           Case{bias + " --time-since-power-on nan",
                "--time-since-power-on: expected a time [s] that is finite, got 'nan'"},
           Case{bias + " --time-since-power-on inf", "--time-since-power-on: expected a time [s] that is finite"},
           Case{" --encoder-sigma 1e-5", "--encoder-sigma requires --encoder"},
           Case{" --strut-mode-hz 40", "--strut-mode-hz requires --encoder"},
           Case{enc + " --encoder-sigma 0", "--encoder-sigma: expected a length sigma [m] > 0 and finite, got '0'"},
           Case{enc + " --encoder-sigma inf", "--encoder-sigma: expected a length sigma [m] > 0 and finite, got 'inf'"},
           Case{enc + " --strut-mode-hz -1", "--strut-mode-hz: expected a frequency [Hz] >= 0 and finite, got '-1'"},
           Case{enc + " --strut-mode-hz nan", "--strut-mode-hz: expected a frequency [Hz] >= 0 and finite"},
           Case{" --filter none --cutoff 80", "--cutoff: not used with --filter none (it sets the FIR)"},
           Case{" --filter none --attenuation 50", "--attenuation: not used with --filter none"},
           Case{enc + " --encoder-sigma 1e-5", "--encoder-sigma: only the smoother uses it (--reconstruct smoother)"},
           Case{enc + " --reconstruct quadratic --strut-mode-hz 40", "--strut-mode-hz: only the smoother uses it"},
       }) {
    const auto r = test::runCommand(kExe + " reduce --accel " + path("a.csv") + c.flags + " --out " + path("m.csv"));
    EXPECT_EQ(test::oneLineErrorMismatch(r, "reduce", c.expected), "") << c.flags;
  }
  // The documented zero (a rigid strut) and a negative clock offset stay valid.
  const auto ok = test::runCommand(kExe + " reduce --accel " + path("a.csv") + bias + " --time-since-power-on -5" +
                                   enc + " --reconstruct smoother --strut-mode-hz 0 --out " + path("m.csv"));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

}  // namespace
}  // namespace hexapose
