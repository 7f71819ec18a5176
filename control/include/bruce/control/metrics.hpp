#pragma once
// Push-recovery metrics (docs/theory.md section 6): pure functions over sampled time series.
// t is ascending [s]; e is a scalar error signal of the same length (e.g. the CoM x error or
// |c_xy - c_ref| [m], or the ZMP error). Not for the control loop (they may allocate).
//
//   peak        max |e(t)| for t >= t_from (value, time, index)
//   e_ss        mean of e over t >= t_from (the tail of the record)
//   improvement (peak_1 - peak_J) / (peak_1 - e_ss)      (the paper's 16.85 %)
//   settling    last t with |e - e_ss| > band |e_peak - e_ss| (band 0.05), minus t_from
//   peak RMS    per window of `window` samples, the RMS of its `peaks` largest local maxima of |e|
//               (our reading of the paper's "RMS of every 10 peaks over 1000 samples")
//   margin      signed distance of a point to the edge of the convex hull of the contact points
//               (positive inside)
// Example:
//   const Peak pk = peakAbs(t, ex, t_push);
//   const double ess = steadyState(t, ex, t.back() - 1.0);
//   const double ts = settlingTime(t, ex, pk.value, ess, t_push);
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace bruce::control {

struct Peak {
  double value = 0;         ///< max |e| (>= 0)
  double signed_value = 0;  ///< e at the peak
  double time = 0;          ///< [s]
  long index = -1;          ///< -1 when no sample has t >= t_from
};
Peak peakAbs(const std::vector<double>& t, const std::vector<double>& e, double t_from);

/// Mean of e over samples with t >= t_from (NaN if none).
double steadyState(const std::vector<double>& t, const std::vector<double>& e, double t_from);

/// (peak_first - peak_last) / (peak_first - e_ss).
double improvement(double peak_first, double peak_last, double e_ss);

/// Last t (relative to t_from) with |e - e_ss| > band |e_peak - e_ss| among samples t >= t_from;
/// 0 if none; NaN if the last sample is still outside the band (not settled in the record).
/// e is compared as given (pass |e| with e_peak = Peak::value for a magnitude).
double settlingTime(const std::vector<double>& t, const std::vector<double>& e, double e_peak, double e_ss,
                    double t_from, double band = 0.05);

/// RMS of e over t in [t0, t1] (NaN if empty).
double rmsWindow(const std::vector<double>& t, const std::vector<double>& e, double t0, double t1);
double rms(const std::vector<double>& e);

/// Local maxima of |e| (|e_i| >= |e_{i-1}| and |e_i| > |e_{i+1}|, interior samples only).
std::vector<long> localPeaksAbs(const std::vector<double>& e, long begin, long end);
/// For each complete window of `window` samples: the RMS of its `peaks` largest local maxima of
/// |e| (fewer if the window has fewer; windows with none give 0).
std::vector<double> peakRms(const std::vector<double>& e, long window = 1000, int peaks = 10);
/// Mean of peakRms() over the windows (NaN if there is no complete window).
double meanPeakRms(const std::vector<double>& e, long window = 1000, int peaks = 10);

/// Convex hull (counter-clockwise, no repeated points) of points in the plane.
std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> pts);
/// Signed distance from x to the boundary of the convex hull of pts: positive inside, negative
/// outside. A degenerate hull (segment or point) has no inside: minus the distance to it.
double supportMargin(const Eigen::Vector2d& x, const std::vector<Eigen::Vector2d>& pts);

/// Fell: the CoM dropped more than `drop` below its start (or left the finite numbers).
bool fell(const std::vector<double>& com_z, double drop = 0.05);
/// The first sample at which fell()'s rule holds, or -1 when it never does.
long fallIndex(const std::vector<double>& com_z, double drop = 0.05);

/// The metrics of one push trial.
struct PushRecovery {
  Peak peak;                 ///< of the CoM error after the push [m]
  double e_ss = 0;           ///< steady-state CoM error [m]
  double settling_time = 0;  ///< [s] after the push (NaN: not settled)
  double zmp_rms = 0;        ///< RMS of the ZMP error after the push [m]
  double zmp_peak_rms = 0;   ///< meanPeakRms of the ZMP error after the push [m]
  double min_zmp_margin = std::numeric_limits<double>::quiet_NaN();  ///< [m] (NaN: none given)
  bool fell = false;
};
/// e: CoM error, zmp_e: ZMP error (same t), com_z: CoM height; e_ss from the last ss_window s.
PushRecovery pushRecovery(const std::vector<double>& t, const std::vector<double>& e,
                          const std::vector<double>& zmp_e, const std::vector<double>& com_z, double t_push,
                          double ss_window = 1.0);

}  // namespace bruce::control
