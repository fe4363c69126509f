// SPDX-License-Identifier: GPL-2.0-or-later
// hexaposekins against LinuxCNC's genhexkins, both dlopen'ed into this program (fake_hal
// provides the HAL/RTAPI functions they import) and called as LinuxCNC's motion module calls
// them. For each geometry (genhexkins's default, split as config/genhexkins-default.yaml
// says, in inches; hexapose's machine-tool.yaml in mm), genhexkins's pins are set to the
// same joints, then over 10,000 poses of a tracking workload (a 1 kHz servo path, FK seeded
// by the previous FK solution, as motion does) and 10,000 cold starts (FK from the home
// pose; and 10,000 more over twice that spread):
//   IK of both agrees to 1e-12 machine units, FK of the same lengths agrees to 1e-9 (m and
//   rad), and both iteration counts are printed. Exit code 0 when every check holds.
// Usage: hexapose_kins_compare hexaposekins.so genhexkins.so genhexkins-default.yaml machine-tool.yaml
#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fake_hal.hpp"
#include "hexapose/c_api.h"

namespace {

/// The layout of LinuxCNC's EmcPose (emcpos.h): tran {x, y, z}, a, b, c, u, v, w.
struct EmcPose {
  double x, y, z, a, b, c, u, v, w;
};
using ForwardFn = int (*)(const double*, EmcPose*, const unsigned long*, unsigned long*);
using InverseFn = int (*)(const EmcPose*, double*, const unsigned long*, unsigned long*);

int g_failures = 0;
#define CHECK(condition, ...)                                                            \
  do {                                                                                   \
    if (!(condition)) {                                                                  \
      ++g_failures;                                                                      \
      std::fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #condition); \
      std::fprintf(stderr, __VA_ARGS__);                                                 \
      std::fprintf(stderr, "\n");                                                        \
    }                                                                                    \
  } while (0)

struct Module {
  std::string name;
  void* handle = nullptr;
  ForwardFn forward = nullptr;
  InverseFn inverse = nullptr;
  int (*app_main)() = nullptr;
  void (*app_exit)() = nullptr;

  void* symbol(const char* s) const {
    void* p = dlsym(handle, s);
    if (p == nullptr) {
      std::fprintf(stderr, "%s: no symbol %s\n", name.c_str(), s);
      std::exit(2);
    }
    return p;
  }
  /// Sets a string module parameter as rtapi_app does: through rtapi_info_address_<param>.
  void setString(const char* param, const std::string& value) const {
    const std::string s = std::string("rtapi_info_address_") + param;
    char** var = static_cast<char**>(*static_cast<void**>(symbol(s.c_str())));
    *var = strdup(value.c_str());
  }
};

Module load(const std::string& path) {
  Module m;
  m.name = path;
  m.handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (m.handle == nullptr) {
    std::fprintf(stderr, "cannot load %s: %s\n", path.c_str(), dlerror());
    std::exit(2);
  }
  m.forward = reinterpret_cast<ForwardFn>(m.symbol("kinematicsForward"));
  m.inverse = reinterpret_cast<InverseFn>(m.symbol("kinematicsInverse"));
  m.app_main = reinterpret_cast<int (*)()>(m.symbol("rtapi_app_main"));
  m.app_exit = reinterpret_cast<void (*)()>(m.symbol("rtapi_app_exit"));
  return m;
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

/// Pose k of the tracking workload: a 1 kHz servo path (Lissajous in position and the three
/// angles) of amplitude `reach` [machine units] about the home height z0.
EmcPose trackingPose(int k, double z0, double reach) {
  const double t = k * 1e-3;
  EmcPose p{};
  p.x = reach * std::sin(2 * kPi * 0.31 * t);
  p.y = reach * std::sin(2 * kPi * 0.23 * t + 0.5);
  p.z = z0 + 0.6 * reach * std::sin(2 * kPi * 0.17 * t);
  p.a = 6.0 * std::sin(2 * kPi * 0.13 * t);
  p.b = 5.0 * std::sin(2 * kPi * 0.19 * t + 1.0);
  p.c = 8.0 * std::sin(2 * kPi * 0.11 * t + 2.0);
  return p;
}

/// Pose k of a cold-start set: spread over the workspace (`spread` 1: +-15 % of the base
/// radius, +-15..25 degrees; 2: twice that), each solved from home.
EmcPose coldPose(int k, double z0, double reach, double spread) {
  const double s = std::fmod(0.6180339887498949 * k, 1.0) * 2 - 1, r = std::fmod(0.7548776662466927 * k, 1.0) * 2 - 1;
  const double q = std::fmod(0.5698402909980532 * k, 1.0) * 2 - 1;
  EmcPose p{};
  p.x = spread * 1.5 * reach * s;
  p.y = spread * 1.5 * reach * r;
  p.z = z0 + spread * reach * q;
  p.a = spread * 15.0 * r;
  p.b = spread * -15.0 * q;
  p.c = spread * 25.0 * s * r;
  return p;
}

/// Largest position difference [m] and rotation angle [rad] between two world poses.
void poseDifference(const EmcPose& a, const EmcPose& b, double length_scale, double* dp_m, double* dphi_rad) {
  *dp_m = std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)}) / length_scale;
  double pa[7], pb[7];
  const double ra[6] = {0, 0, 0, a.a / kDeg, a.b / kDeg, a.c / kDeg},
               rb[6] = {0, 0, 0, b.a / kDeg, b.b / kDeg, b.c / kDeg};
  hexapose_pose_from_rpy(ra, pa);
  hexapose_pose_from_rpy(rb, pb);
  // angle of conj(qa) * qb from its vector part
  const double w = pa[3] * pb[3] + pa[4] * pb[4] + pa[5] * pb[5] + pa[6] * pb[6];
  const double x = pa[3] * pb[4] - pa[4] * pb[3] - pa[5] * pb[6] + pa[6] * pb[5];
  const double y = pa[3] * pb[5] + pa[4] * pb[6] - pa[5] * pb[3] - pa[6] * pb[4];
  const double z = pa[3] * pb[6] - pa[4] * pb[5] + pa[5] * pb[4] - pa[6] * pb[3];
  *dphi_rad = 2.0 * std::atan2(std::sqrt(x * x + y * y + z * z), std::abs(w));
}

/// genhexkins's FK with its iteration count. Its last-iterations pin does not count iterations in
/// this build (it reads 1 after solves that need many), so the count is measured: the smallest
/// limit-iterations (1..its default 120) at which the same solve from the same seed converges.
int genhexForward(const Module& genhex, const double* joints, EmcPose* world, volatile unsigned* limit,
                  int* iterations) {
  // The same solve from the same seed converges within a limit L exactly when it needs <= L
  // iterations, so: one solve at the default limit, then a bisection for the smallest L.
  const auto solve = [&](unsigned l, EmcPose* out) {
    unsigned long fflags = 0, iflags = 0;
    *out = *world;
    *limit = l;
    return genhex.forward(joints, out, &fflags, &iflags);
  };
  EmcPose solved;
  *iterations = 0;
  const int result = solve(120, &solved);
  if (result == 0) {
    unsigned lo = 1, hi = 120;  // converges at hi
    while (lo < hi) {
      const unsigned mid = (lo + hi) / 2;
      EmcPose trial;
      if (solve(mid, &trial) == 0) {
        hi = mid;
      } else {
        lo = mid + 1;
      }
    }
    *iterations = static_cast<int>(hi);
    // genhexkins keeps state between calls that a failed solve leaves behind (the next solve
    // then fails too), so end on a converging solve, as a real caller would have seen it
    solve(120, &solved);
    *world = solved;
  }
  *limit = 120;
  return result;
}

struct Counts {
  long converged = 0, failed = 0, iterations = 0;
  long other_mode = 0;  ///< converged, but to another assembly mode than the pose the lengths came from
  int max_iterations = 0;
  long found() const { return converged - other_mode; }
  double mean() const { return converged > 0 ? static_cast<double>(iterations) / converged : 0.0; }
};

void compare(const Module& hexa, const Module& genhex, const std::string& geometry_path, double length_scale,
             const char* label) {
  hexa.setString("geometry", geometry_path);
  char scale_text[64];
  std::snprintf(scale_text, sizeof scale_text, "%.17g", length_scale);
  hexa.setString("length_scale", scale_text);
  hexa.app_exit();
  const int loaded = hexa.app_main();
  if (loaded != 0) {
    std::fprintf(stderr, "hexaposekins did not load %s: %s", geometry_path.c_str(), fake_hal::takeMessages().c_str());
    ++g_failures;
    return;
  }
  fake_hal::takeMessages();

  // genhexkins's pins get the same joints, in the same machine units
  hexapose_geometry* g = nullptr;
  if (hexapose_geometry_load(geometry_path.c_str(), &g) != HEXAPOSE_OK) {
    std::fprintf(stderr, "%s\n", hexapose_last_error_message());
    std::exit(2);
  }
  double base[18], platform[18], home[7], home_world[6];
  hexapose_geometry_joints(g, base, platform);
  hexapose_geometry_home(g, home, nullptr, nullptr);
  hexapose_pose_to_rpy(home, home_world);
  const double z0 = home_world[2] * length_scale;
  double max_r = 0.0;
  for (int k = 0; k < 6; ++k) {
    const char* axes = "xyz";
    for (int a = 0; a < 3; ++a) {
      *fake_hal::pinAs<double>("genhexkins.base." + std::to_string(k) + "." + axes[a]) = base[3 * k + a] * length_scale;
      *fake_hal::pinAs<double>("genhexkins.platform." + std::to_string(k) + "." + axes[a]) =
          platform[3 * k + a] * length_scale;
    }
    max_r = std::max(max_r, std::hypot(base[3 * k], base[3 * k + 1]) * length_scale);
  }
  hexapose_geometry_free(g);
  const double reach = 0.1 * max_r;  // +-10 % of the base radius
  volatile unsigned* genhex_last = fake_hal::pinAs<unsigned>("genhexkins.last-iterations");
  volatile unsigned* hexa_last = fake_hal::pinAs<unsigned>("hexaposekins.last-iterations");
  volatile bool* genhex_fail = fake_hal::pinAs<bool>("genhexkins.fwd-kins-fail");
  volatile unsigned* genhex_limit = fake_hal::pinAs<unsigned>("genhexkins.limit-iterations");
  CHECK(genhex_last != nullptr && hexa_last != nullptr && genhex_fail != nullptr && genhex_limit != nullptr,
        "pins missing");
  if (g_failures > 0) return;
  int genhex_iterations = 0;
  long pin_says_one = 0;

  const int n = 10000;
  double max_ik = 0.0, max_dp = 0.0, max_dphi = 0.0, max_dp_truth = 0.0;
  Counts track_hexa, track_genhex, cold_hexa, cold_genhex, wide_hexa, wide_genhex;
  int both_converged = 0;
  int genhex_code = 0, hexa_code = 0;
  for (int pass = 0; pass < 3; ++pass) {
    const bool tracking = pass == 0;
    EmcPose prev_h = trackingPose(0, z0, reach), prev_g = prev_h;
    for (int k = 0; k < n; ++k) {
      const EmcPose truth = tracking ? trackingPose(k, z0, reach) : coldPose(k, z0, reach, pass == 1 ? 1.0 : 2.0);
      double joints_h[9] = {0}, joints_g[9] = {0};
      unsigned long iflags = 0, fflags = 0;
      CHECK(hexa.inverse(&truth, joints_h, &iflags, &fflags) == 0, "hexaposekins IK failed at %d", k);
      CHECK(genhex.inverse(&truth, joints_g, &iflags, &fflags) == 0, "genhexkins IK failed at %d", k);
      for (int j = 0; j < 6; ++j) max_ik = std::max(max_ik, std::abs(joints_h[j] - joints_g[j]));

      EmcPose h = tracking ? prev_h : EmcPose{0, 0, z0, 0, 0, 0, 0, 0, 0};
      EmcPose gk = tracking ? prev_g : EmcPose{0, 0, z0, 0, 0, 0, 0, 0, 0};
      const int rh = hexa.forward(joints_g, &h, &fflags, &iflags);
      const int rg = genhexForward(genhex, joints_g, &gk, genhex_limit, &genhex_iterations);
      Counts& ch = tracking ? track_hexa : (pass == 1 ? cold_hexa : wide_hexa);
      Counts& cg = tracking ? track_genhex : (pass == 1 ? cold_genhex : wide_genhex);
      // A converged solve either found the pose the lengths were made from (within 1e-6 m/rad;
      // a right one is then exact to ~1e-12) or another assembly mode of the same lengths.
      const auto atTruth = [&](const EmcPose& p) {
        double dp, dphi;
        poseDifference(p, truth, length_scale, &dp, &dphi);
        return std::max(dp, dphi) < 1e-6;
      };
      const bool h_true = rh == 0 && atTruth(h);
      const bool g_true = rg == 0 && !*genhex_fail && atTruth(gk);
      if (rh == 0) {
        ++ch.converged;
        ch.other_mode += h_true ? 0 : 1;
        ch.iterations += *hexa_last;
        ch.max_iterations = std::max(ch.max_iterations, static_cast<int>(*hexa_last));
        if (h_true) {
          double dp, dphi;
          poseDifference(h, truth, length_scale, &dp, &dphi);
          max_dp_truth = std::max(max_dp_truth, std::max(dp, dphi));
        }
      } else {
        ++ch.failed;
        hexa_code = rh;
      }
      if (rg == 0 && !*genhex_fail) {
        ++cg.converged;
        cg.other_mode += g_true ? 0 : 1;
        cg.iterations += genhex_iterations;
        cg.max_iterations = std::max(cg.max_iterations, genhex_iterations);
        pin_says_one += *genhex_last == 1u ? 1 : 0;
      } else {
        ++cg.failed;
        genhex_code = rg;
      }
      if (h_true && g_true) {
        double dp, dphi;
        poseDifference(h, gk, length_scale, &dp, &dphi);
        ++both_converged;
        max_dp = std::max(max_dp, dp);
        max_dphi = std::max(max_dphi, dphi);
      }
      if (tracking) {
        if (rh == 0) prev_h = h;
        if (rg == 0) prev_g = gk;
      }
    }
  }
  std::printf("%s (%s, %.6g machine units per metre), %d tracking poses + 2 x %d cold starts:\n", label,
              geometry_path.c_str(), length_scale, n, n);
  std::printf("  IK  max |hexaposekins - genhexkins| = %.3g machine units\n", max_ik);
  std::printf(
      "  FK  max difference where both find the pose: %.3g m, %.3g rad (%d poses); hexaposekins vs that pose %.3g\n",
      max_dp, max_dphi, both_converged, max_dp_truth);
  std::printf(
      "  | workload | module | converged | of which another assembly mode | failed | mean iterations | max "
      "iterations |\n");
  const auto row = [](const char* w, const char* m, const Counts& c) {
    std::printf("  | %s | %s | %ld | %ld | %ld | %.2f | %d |\n", w, m, c.converged, c.other_mode, c.failed, c.mean(),
                c.max_iterations);
  };
  row("tracking (seed: previous)", "genhexkins", track_genhex);
  row("tracking (seed: previous)", "hexaposekins", track_hexa);
  row("cold start (seed: home)", "genhexkins", cold_genhex);
  row("cold start (seed: home)", "hexaposekins", cold_hexa);
  row("wide cold start (seed: home)", "genhexkins", wide_genhex);
  row("wide cold start (seed: home)", "hexaposekins", wide_hexa);
  std::printf(
      "  (genhexkins iterations: the smallest limit-iterations at which it converges; its last-iterations pin "
      "read 1 on %ld of %ld converged solves)\n",
      pin_says_one, track_genhex.converged + cold_genhex.converged);
  if (genhex_code != 0 || hexa_code != 0) {
    std::printf("  non-convergence return codes: genhexkins %d, hexaposekins %d\n", genhex_code, hexa_code);
  }
  CHECK(max_ik <= 1e-12, "%s: IK differs by %g", label, max_ik);
  CHECK(max_dp <= 1e-9 && max_dphi <= 1e-9, "%s: FK differs by %g m, %g rad", label, max_dp, max_dphi);
  CHECK(track_hexa.failed == 0 && track_hexa.other_mode == 0, "%s: hexaposekins failed %ld tracking poses", label,
        track_hexa.failed + track_hexa.other_mode);
  // from home, hexaposekins finds the pose the lengths came from at least as often as genhexkins
  CHECK(cold_hexa.found() >= cold_genhex.found(), "%s: hexaposekins found the pose less often from home (%ld < %ld)",
        label, cold_hexa.found(), cold_genhex.found());
  CHECK(wide_hexa.found() >= wide_genhex.found(), "%s: hexaposekins found the pose less often (wide, %ld < %ld)", label,
        wide_hexa.found(), wide_genhex.found());
  // issue 12's target: on the tracking workload at most a third of genhexkins's mean iterations
  CHECK(track_hexa.mean() <= track_genhex.mean() / 3.0, "%s: mean iterations %.2f vs genhexkins %.2f", label,
        track_hexa.mean(), track_genhex.mean());
  CHECK(max_dp_truth <= 1e-9, "%s: hexaposekins FK off the true pose by %g", label, max_dp_truth);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s hexaposekins.so genhexkins.so genhexkins-default.yaml machine-tool.yaml\n",
                 argv[0]);
    return 2;
  }
  const Module hexa = load(argv[1]);
  const Module genhex = load(argv[2]);
  if (genhex.app_main() != 0) {
    std::fprintf(stderr, "genhexkins rtapi_app_main failed: %s\n", fake_hal::takeMessages().c_str());
    return 2;
  }
  fake_hal::takeMessages();

  // a bad geometry fails at load time, naming the file and the key
  hexa.setString("geometry", "/nonexistent/hexapod.yaml");
  CHECK(hexa.app_main() != 0, "loaded a missing geometry");
  const std::string message = fake_hal::takeMessages();
  std::printf("missing geometry: %s", message.c_str());
  CHECK(message.find("/nonexistent/hexapod.yaml") != std::string::npos, "message does not name the file: %s",
        message.c_str());

  compare(hexa, genhex, argv[3], 1.0 / 0.0254, "genhexkins default geometry (split base pairs), inches");
  compare(hexa, genhex, argv[4], 1000.0, "machine-tool.yaml, mm");
  std::printf("%s: %d failure(s)\n", argv[0], g_failures);
  return g_failures == 0 ? 0 : 1;
}
