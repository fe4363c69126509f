// The section-4 experiment as library code (experiments/paper.hpp): ablation, the power-on
// zero, the targets, and two strut-100mm runs end to end.
#include "hexapose/experiments/paper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hexapose/io/scenario_yaml.hpp"

using namespace hexapose;

namespace {

sim::StrutBedScenario strut100() {
  return *io::loadScenario(HEXAPOSE_SOURCE_DIR "/config/scenarios/strut-100mm.yaml").strut_bed;
}

TEST(PaperAblation, EveryListedTermIsKnownAndAnUnknownOneChangesNothing) {
  const sim::StrutBedScenario s = strut100();
  for (const char* term : experiments::ablationTerms()) {
    sim::StrutBedScenario t = s;
    EXPECT_TRUE(experiments::ablateTerm(term, &t)) << term;
    std::string why;
    EXPECT_TRUE(t.isValid(&why)) << term << ": " << why;
  }
  sim::StrutBedScenario t = s;
  EXPECT_FALSE(experiments::ablateTerm("gremlins", &t));
  EXPECT_EQ(t.accelerometer.scale_misalignment, s.accelerometer.scale_misalignment);
  EXPECT_EQ(t.encoder.backlash, s.encoder.backlash);
}

TEST(PaperAblation, ScaleFactorKeepsTheCrossAxisTerms) {
  sim::StrutBedScenario s = strut100();
  s.accelerometer.scale_misalignment << 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3, 9e-3;
  ASSERT_TRUE(experiments::ablateTerm("scale_factor", &s));
  EXPECT_EQ(s.accelerometer.scale_misalignment.diagonal().norm(), 0.0);
  EXPECT_EQ(s.accelerometer.scale_misalignment(0, 1), 2e-3);
  ASSERT_TRUE(experiments::ablateTerm("cross_axis", &s));
  EXPECT_EQ(s.accelerometer.scale_misalignment.norm(), 0.0);
}

TEST(PaperZero, PowerOnZeroIsTheMeanOfTheWindow) {
  experiments::PaperZeroInput z;
  for (int i = 0; i < 30; ++i) {
    z.t.push_back(i);
    z.a.push_back(i < 10 ? 1.0 + 0.1 * (i % 2) : 5.0);
  }
  EXPECT_NEAR(experiments::powerOnZero(z, 10.0), 1.05, 1e-15);
  EXPECT_EQ(experiments::powerOnZero(z, 0.0), 1.0);  // no sample before: the first one
  EXPECT_TRUE(std::isnan(experiments::powerOnZero({}, 10.0)));
}

TEST(PaperZero, ZeroInputRecordIsSeededAndSpansThePowerOnHours) {
  sim::StrutBedScenario s = strut100();
  s.zero_input_duration = 600.0;
  const auto a = experiments::paperZeroInput(s, 7), b = experiments::paperZeroInput(s, 7),
             c = experiments::paperZeroInput(s, 8);
  ASSERT_EQ(a.t.size(), 601u);  // both ends, 1 Hz
  EXPECT_EQ(a.a, b.a);
  EXPECT_NE(a.a, c.a);
  EXPECT_EQ(a.t.front(), 0.0);  // from power-on
  EXPECT_TRUE(std::isfinite(experiments::powerOnZero(a, 10.0)));
}

TEST(PaperTargets, EachTargetFlipsAtItsBound) {
  std::vector<experiments::PaperRow> rows(6);
  const double rms[6] = {10.0, 5.0, 4.0, 2.0, 1.5, 3.0};
  for (int i = 0; i < 6; ++i) rows[i].rms_m = rms[i];
  rows[5].rest_rms_m = 1.0;
  rows[4].high_rms_m = 0.1;
  rows[5].high_rms_m = 1.0;
  auto t = experiments::paperTargets(rows);
  EXPECT_TRUE(t.row2_met && t.row3_met && t.row4_met && t.row5_met && t.high_met);
  EXPECT_DOUBLE_EQ(t.row2_reduction, 0.5);
  EXPECT_DOUBLE_EQ(t.row4_over_row3, 0.5);
  rows[1].rms_m = 5.2;
  rows[2].rms_m = 4.2;
  rows[3].rms_m = 2.2;
  rows[4].rms_m = 1.6;
  rows[4].high_rms_m = 0.11;
  t = experiments::paperTargets(rows);
  EXPECT_FALSE(t.row2_met || t.row3_met || t.row4_met || t.row5_met || t.high_met);
}

// About 1 s in Release: "Slow" in the name labels it slow (the sanitizer pass skips it).
TEST(PaperRunSlow, TwoRunsGiveTheRowsAndAreDeterministic) {
  const sim::StrutBedScenario s = strut100();
  experiments::PaperOptions o;
  o.runs = 2;
  o.seed = 2003;
  const auto zero = experiments::paperZeroInput(s, o.seed);
  const double z0 = experiments::powerOnZero(zero, o.power_on_window_s);
  // The eq. (2) fit is hexapose::imu_fit's (Ceres), which this test program does not link: a
  // constant bias at the record's last level stands in for it (reconstruction removes the rest).
  const imu::BiasModel bias{zero.a.back(), 0.0, 1.0, 0.0};
  const auto r = experiments::runPaper(s, bias, z0, o);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.rows.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(r.rows[i].row, i + 1);
    EXPECT_TRUE(std::isfinite(r.rows[i].rms_m) && r.rows[i].rms_m > 0.0) << i;
  }
  EXPECT_EQ(*r.rows[0].paper_rms_m, 8.3e-3);
  EXPECT_FALSE(r.rows[3].paper_rms_m.has_value());
  const auto t = experiments::paperTargets(r.rows);
  EXPECT_TRUE(t.row2_met && t.row3_met);
  EXPECT_LT(r.rows[4].rms_m, r.rows[5].rms_m);  // fusing beats the encoder alone
  EXPECT_TRUE(t.high_met);
  // run 1's series: one per column, all as long as t.
  const auto series = r.first_run.series();
  ASSERT_EQ(series.size(), r.first_run.columns().size());
  for (const auto* col : series) EXPECT_EQ(col->size(), r.first_run.t.size());
  EXPECT_EQ(r.first_run.x_true.front(), 0.0);
  const auto again = experiments::runPaper(s, bias, z0, o);
  EXPECT_EQ(again.rows[4].rms_m, r.rows[4].rms_m);
}

TEST(PaperRun, BadInputIsAStatusNotAThrow) {
  const sim::StrutBedScenario s = strut100();
  experiments::PaperOptions o;
  o.runs = 0;
  EXPECT_EQ(experiments::runPaper(s, {}, 0.0, o).status, experiments::PaperStatus::InvalidInput);
  o.runs = 1;
  EXPECT_EQ(experiments::runPaper(s, {}, std::nan(""), o).status, experiments::PaperStatus::InvalidInput);
  sim::StrutBedScenario bad = s;
  bad.sample_rate_hz = -1.0;
  EXPECT_EQ(experiments::runPaper(bad, {}, 0.0, o).status, experiments::PaperStatus::InvalidInput);
}

}  // namespace
