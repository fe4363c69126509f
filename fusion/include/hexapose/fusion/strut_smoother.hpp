#pragma once
/// Rauch-Tung-Striebel smoother over the per-strut filter's own model (StrutEkf,
/// strut_ekf.hpp), for records (`estimate --smooth`, issues 8 and 15).
///
/// Error-state form. The forward filter gives, per cycle k, the prior (x_k^-, P_k^-) before
/// the strut updates, the posterior (x_k, P_k) after them, and the error-state transition
/// Phi_k from cycle k-1 to k (27x27: StrutEkf::lastTransition() for the navigation block,
/// identity for the random-walk parameters, a zero row for a backlash offset re-seeded at a
/// reversal). Backwards from the last cycle of a window, with x_s(N) = x_N:
///   G_k      = P_k Phi_{k+1}^T (P_{k+1}^-)^-1                    (RTS gain)
///   delta    = x_s(k+1) (-) x_{k+1}^-    (rotation: Log(R^-^T R_s), the rest a difference)
///   x_s(k)   = x_k (+) G_k delta          (StrutEkf's retraction: R Exp(dtheta), additive)
/// Only the mean is smoothed (no smoothed covariance is needed for the pose), so the forward
/// pass keeps per cycle just x_k, x_{k+1}^- and G_k (computed as soon as cycle k+1 arrives):
/// one fixed-size record of about 6.3 kB.
///
/// Chains break where the model does not link two cycles: a pose re-seed
/// (CorrectorOutput::filter_reseeds, or a re-seed after a long gap, status TimeGap), a cycle
/// without propagation (BadTimeStep, NonFinite) or an encoder fallback (the filter's
/// innovations are inconsistent). A cycle on either side of a break is not smoothed across it;
/// a "pass-through" cycle (fallback, no propagation) puts out the corrector's published pose.
///
/// And where the play operator's model is not the machine's: a cycle in which a strut's reading
/// went into the update while its backlash offset was shifted by the motor's travel (the
/// reading modelled as frozen inside the dead band). The corrector does that only in the first
/// motion after a reset, where the offset at rest is unknown: the model holds until the true
/// play is taken up, a point known only as well as the play (its prior is as wide as the play),
/// and the readings past it are fitted into the pose. Forward, later cycles correct that; carried
/// back, it would move the whole rest before the move, whose pose and offsets share six
/// directions no reading at rest resolves (measured on hexapod-100mm, seed 2003: that rest's
/// position error 3.20 um filtered, 4.49 um smoothed across the crossing, 3.23 um not).
///
/// Bounded memory (issue 15): fixed-interval RTS over windows. A window closes at the first
/// rest (speed below rest_speed for rest_duration_s, where the state is well determined) once
/// it is min_window_s long, or at max_window_s; it is smoothed from `overlap_s` beyond its
/// close, so the poses it puts out have that much of the future behind them (the RTS gain of
/// the pose decays within a few tens of ms on the shipped machine; the overlap makes the seams
/// invisible), and the overlap's records begin the next window. Records beyond
/// memory_records per window go to a temporary file (std::tmpfile, or spill_directory), so
/// memory is O(memory_records + window poses) whatever the record length. With
/// max_window_s = 0 the whole record is one window (smoothed in finish()).
///
/// Not for the control loop: push() allocates (window buffers) and may write files.
#include <cstddef>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/fusion/strut_ekf.hpp"

namespace hexapose::fusion {

/// What one filter cycle produced, as the smoother needs it.
struct SmootherStep {
  double t = 0.0;                   ///< [s]
  StrutFilterState x_post;          ///< after the strut updates of this cycle
  MatS P_post = MatS::Identity();   ///< its covariance
  StrutFilterState x_prior;         ///< before them (after propagation)
  MatS P_prior = MatS::Identity();  ///< its covariance
  MatS Phi = MatS::Identity();      ///< error-state transition from the previous cycle's x_post
  Vec3 p_p_i = Vec3::Zero();        ///< lever arm of the IMU the filter used [m]; zero: the geometry's
  int filter_reseeds = 0;           ///< CorrectorOutput::filter_reseeds (a change breaks the chain)
  bool chain_break = false;         ///< the model does not link this cycle to the previous one
  bool pass_through = false;        ///< not smoothed: put out T_b_p_published
  /// Strut k's reading went into this cycle's update (finite NIS; not left out, not NaN).
  Eigen::Matrix<bool, 6, 1> strut_in = Eigen::Matrix<bool, 6, 1>::Constant(false);
  Pose T_b_p_published;  ///< the corrector's published pose (for pass-through cycles)
};

/// Fills a SmootherStep from the corrector after its step() returned `out`. The corrector
/// must run with CorrectorOptions::keep_filter_prior = true (else the prior is stale and the
/// step is marked pass-through). A backlash offset the corrector re-seeded at a reversal
/// (its prior row uncorrelated) gets a zero transition row: nothing is smoothed across it.
SmootherStep smootherStep(const PoseCorrector& corrector, const CorrectorOutput& out);

struct SmootherOptions {
  /// Longest window [s]; 0 = the whole record is one window (smoothed in finish()).
  double max_window_s = 20.0;
  /// A window closes at the first rest after this length [s] (<= max_window_s).
  double min_window_s = 2.0;
  /// Future smoothed beyond a window's close [s]; its records start the next window.
  double overlap_s = 0.5;
  /// Rest: the IMU's speed below rest_speed [m/s] for rest_duration_s [s].
  double rest_speed = 2e-3;
  double rest_duration_s = 0.05;
  /// Records of a window kept in memory; beyond, the window spills to a temporary file
  /// (0: every record spills). About 6.3 kB each.
  std::size_t memory_records = 4096;
  /// Folder of the spill file (empty: std::tmpfile()); the file is removed when closed.
  std::string spill_directory;
  bool isValid(std::string* why) const;
};

struct SmootherSummary {
  long cycles = 0;           ///< cycles pushed
  long smoothed = 0;         ///< put out smoothed (the rest: pass-through or a segment's own end)
  long pass_through = 0;     ///< put out as the corrector published them
  long chain_breaks = 0;     ///< segments started after the first
  long play_breaks = 0;      ///< of which at a strut kept in while its offset was shifted (dead band)
  long singular_gains = 0;   ///< prior covariance not positive definite: chain broken there
  long windows = 0;          ///< windows smoothed
  long windows_at_rest = 0;  ///< of which closed at a rest
  long spilled_records = 0;  ///< records written to the spill file
  std::size_t peak_records_in_memory = 0;
  std::size_t record_bytes = 0;  ///< size of one forward record [bytes]
};

class WindowedRtsSmoother {
 public:
  /// `geometry`: the corrector's (its T_p_i maps the IMU pose to the platform; the lever arm
  /// from the steps when nonzero, as the corrector takes it from the machine model).
  /// Throws std::invalid_argument when !options.isValid().
  WindowedRtsSmoother(const Geometry& geometry, const SmootherOptions& options = {});
  ~WindowedRtsSmoother();
  WindowedRtsSmoother(const WindowedRtsSmoother&) = delete;
  WindowedRtsSmoother& operator=(const WindowedRtsSmoother&) = delete;

  /// Where smoothed platform poses go, once each, in time order (t of the cycle [s]).
  void setSink(std::function<void(double t, const Pose& T_b_p_smoothed)> sink);
  /// One filter cycle, in time order. Puts out the poses of a window when it closes.
  /// Throws std::runtime_error (one line, naming the file) when the spill file fails.
  void push(const SmootherStep& step);
  /// Smooths what is left (the last window) and puts it out. push() after finish() starts
  /// a new record.
  void finish();

  const SmootherSummary& summary() const { return summary_; }

  struct Record;  ///< one forward-pass record (fixed size, written raw to the spill file)

 private:
  class Store;
  void append(const SmootherStep& step, bool has_next, const MatS& G, const StrutFilterState& x_prior_next);
  void smoothWindow(std::size_t emit_count, bool final);

  Geometry geometry_;
  SmootherOptions options_;
  std::function<void(double, const Pose&)> sink_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<SmootherStep> pending_;  ///< the last cycle pushed, waiting for its successor
  SmootherSummary summary_;
  double window_start_t_ = 0.0;
  double close_t_ = 0.0;  ///< t of the window's close (NaN while open)
  std::size_t close_index_ = 0;
  double rest_since_ = 0.0;
  bool resting_ = false;
  bool at_rest_close_ = false;
  std::vector<std::pair<double, Pose>> out_;
};

}  // namespace hexapose::fusion
