// hexapose excitation: a bad number stops with one line naming its flag, exit 2, where the
// library's check named its own field ("v_max, j_max and lever_arm must be > 0"), an infinite
// speed or jerk limit aborted on a precondition, and an infinite actuator limit was accepted.
#include <gtest/gtest.h>

#include "run_command.hpp"

namespace hexapose {
namespace {

const std::string kExe = HEXAPOSE_EXE;

TEST(ExcitationCli, BadNumbersGiveOneLineNamingTheOption) {
  const std::string dir = test::scratchDir("excitation-bad-numbers");
  struct Case {
    std::string flags, expected;
  };
  const std::string duration = " --duration 60";
  for (const Case& c : {
           Case{" --duration 0", "--duration: expected a duration [s] > 0 and finite, got '0'"},
           Case{" --duration inf", "--duration: expected a duration [s] > 0 and finite, got 'inf'"},
           Case{duration + " --levels 1 nan 6", "--levels: expected an acceleration [m/s^2] > 0 and finite, got 'nan'"},
           Case{duration + " --levels -3", "--levels: expected an acceleration [m/s^2] > 0"},
           Case{duration + " --translation-amplitude inf", "--translation-amplitude: expected an amplitude [m] > 0"},
           Case{duration + " --rotation-amplitude-deg 0",
                "--rotation-amplitude-deg: expected an angle [deg] > 0 and < 28.6479, got '0'"},
           Case{duration + " --rotation-amplitude-deg 30",
                "--rotation-amplitude-deg: expected an angle [deg] > 0 and < 28.6479, got '30'"},
           Case{duration + " --v-max inf", "--v-max: expected a speed [m/s] > 0 and finite, got 'inf'"},
           Case{duration + " --j-max 0", "--j-max: expected a jerk [m/s^3] > 0 and finite, got '0'"},
           Case{duration + " --rest 0", "--rest: expected a duration [s] > 0 and finite, got '0'"},
           Case{duration + " --dwell -0.1", "--dwell: expected a duration [s] >= 0 and finite, got '-0.1'"},
           Case{duration + " --dwell inf", "--dwell: expected a duration [s] >= 0 and finite, got 'inf'"},
           Case{duration + " --strut-speed-max inf",
                "--strut-speed-max: expected a speed [m/s] > 0 and finite, got 'inf'"},
           Case{duration + " --strut-acceleration-max nan",
                "--strut-acceleration-max: expected an acceleration [m/s^2] > 0"},
           Case{duration + " --min-reversals -1", "--min-reversals: expected an integer >= 0, got '-1'"},
           Case{duration + " --min-reversals 2.5", "--min-reversals"},
       }) {
    const auto r = test::runCommand(kExe + " excitation" + c.flags + " --out " + dir + "/moves.yaml");
    EXPECT_EQ(test::oneLineErrorMismatch(r, "excitation", c.expected), "") << c.flags;
  }
  // The documented zeros stay valid: no pause after a stroke, no reversal requirement.
  EXPECT_EQ(test::runCommand(kExe + " excitation" + duration + " --dwell 0 --min-reversals 0 --out " + dir + "/m.yaml")
                .exit_code,
            0);
}

}  // namespace
}  // namespace hexapose
