// `hexapose paper` end to end on a few simulated strut-100mm runs: the table's shape, the
// JSON keys, the targets of issue 5 and the ablation switch.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "run_command.hpp"

namespace hexapose {
namespace {

const std::string kExe = HEXAPOSE_EXE;

std::vector<double> jsonValues(const std::string& json, const std::string& key) {
  std::vector<double> out;
  const std::regex re("\"" + key + "\": ([-0-9.e+]+|null)");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[1];
    out.push_back(v == "null" ? -1.0 : std::stod(v));
  }
  return out;
}

TEST(PaperCli, RowsMeetTheTargetsOnAFewRuns) {
  const std::string dir = test::scratchDir("paper");
  const auto r = test::runCommand(kExe + " paper --runs 3 --json " + dir + "/rows.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("8.3"), std::string::npos);
  const std::string json = test::readFile(dir + "/rows.json");
  const auto row = jsonValues(json, "row"), rms = jsonValues(json, "rms_m"), end = jsonValues(json, "end_rms_m"),
             paper = jsonValues(json, "paper_rms_m");
  ASSERT_EQ(row.size(), 6u) << json;
  ASSERT_EQ(rms.size(), 6u);
  ASSERT_EQ(end.size(), 6u);
  EXPECT_NE(json.find("\"method\": "), std::string::npos);
  EXPECT_DOUBLE_EQ(paper[0], 0.0083);
  EXPECT_DOUBLE_EQ(paper[1], 0.0042);
  EXPECT_DOUBLE_EQ(paper[2], 0.0034);
  EXPECT_EQ(paper[3], -1.0);  // null: no paper number
  EXPECT_LE(rms[1], 0.51 * rms[0]);
  EXPECT_LE(rms[2], 0.41 * rms[0]);
  EXPECT_LE(rms[4], rms[5]);  // fusing beats the encoder alone
  EXPECT_NE(r.output.find("row 5 rms"), std::string::npos);
}

TEST(PaperCli, AblationSwitchesATermOffAndRejectsUnknownTerms) {
  const std::string dir = test::scratchDir("paper-ablate");
  const auto r = test::runCommand(kExe + " paper --runs 2 --ablate scale_factor --json " + dir + "/rows.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rms = jsonValues(test::readFile(dir + "/rows.json"), "rms_m");
  ASSERT_EQ(rms.size(), 6u);
  EXPECT_LE(rms[3], 0.5 * rms[2]) << "row 4 / row 3 with the scale factor off";
  const auto bad = test::runCommand(kExe + " paper --runs 1 --ablate gremlins");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("gremlins"), std::string::npos) << bad.output;
}

TEST(PaperCli, PlotsAreWritten) {
  const std::string dir = test::scratchDir("paper-plots");
  const auto r = test::runCommand(kExe + " paper --runs 1 --plots " + dir + "/fig");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"fig6-velocity-uncorrected.png", "fig7-velocity-corrected.png", "fig8-displacement.png",
                        "fig9-rms.png", "run1.csv", "rms.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/fig/" + f)) << f;
  }
}

}  // namespace
}  // namespace hexapose
