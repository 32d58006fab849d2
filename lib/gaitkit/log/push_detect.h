#pragma once
// Pushes in a horizontal force series: the raw external force (24) rebuilt from what a
// robot measures (ankle wrenches and IMU, fit::raw_external_force), one (f_x, f_y) per
// sample, N. The method, in two passes:
//
// 1. Quiet level. The series minus a baseline b is smoothed by a centred moving mean of
//    `smooth` s; its magnitude m_k = |s_k|. The noise of the smoothed series, sigma_s, and
//    the per-sample noise sigma_f (per axis) and b are estimated robustly (median, 1.4826
//    MAD) over the quiet stretches: pass 1 over the whole series, pass 2 over the samples
//    outside the events of pass 1 (each widened by `guard` s).
// 2. Events. An event starts where m rises above T_hi = max(k sigma_s, min_force) and lasts
//    while m stays above T_lo = (k_low / k) T_hi (hysteresis); it is a push when m was above
//    T_hi for at least `min_duration` s. (For white noise, m is Rayleigh distributed and
//    P(m > k sigma_s) = exp(-k^2 / 2) per sample: 3.7e-6 at k = 5.)
// 3. Characterisation on the raw series (no smoothing bias). Direction d of the event's
//    summed force; u_k = d . (f_k - b); onset = the change point tau maximising
//    sum_{k=tau}^{peak} (u_k - nu) (peak: the sample of the largest m, inside the push),
//    end likewise after the peak (a CUSUM with drift nu = sigma_u, the per-sample noise
//    along d: a rectangle's onset within about a sample). A gradual edge (a half-sine's,
//    crossing nu only after it began) is extrapolated back to zero along the line fitted
//    to its first samples. Impulse J = sum (f_k - b) dt_k over [onset, end] (the force
//    held over each period, as the controller samples it); peak = max m over it;
//    direction = atan2(J_y, J_x).
// 4. Uncertainty from the noise: sigma_J per axis = std of the sums of equally long quiet
//    windows (correlated noise counted; white-noise formula sigma_f sqrt(sum dt_k^2) when
//    the log has fewer than 8 such windows), sigma_|J| and sigma_direction by first-order
//    propagation, sigma_peak = sigma_s, sigma_onset = the change point's scatter (one sample
//    at drift sigma_u) with the time the smoothed edge takes to climb sigma_s (at least the
//    sampling's dt / sqrt(12)).
#include <array>
#include <cstddef>
#include <vector>

namespace gaitkit::log {

struct DetectorOptions {
  double smooth = 0.01;        ///< s, centred moving mean for detection and peak
  double k_sigma = 5.0;        ///< T_hi = k sigma_s
  double k_low = 2.5;          ///< T_lo = k_low sigma_s (hysteresis)
  double min_force = 2.0;      ///< N, floor of T_hi (a noise-free log has sigma_s ~ 1e-13 N)
  double min_duration = 0.01;  ///< s above T_hi
  double guard = 0.1;          ///< s around the events of pass 1 left out of the quiet level
};

struct NoiseLevel {
  std::array<double, 2> baseline{};  ///< b, N
  std::array<double, 2> sample_std{};  ///< sigma_f per axis, N
  double smoothed_std = 0;           ///< sigma_s, N (RMS of the two axes)
  double quiet_fraction = 0;         ///< share of the samples in the quiet level
  double threshold_high = 0, threshold_low = 0;  ///< T_hi, T_lo, N
};

struct DetectedPush {
  std::size_t first = 0, last = 0;   ///< sample indices of the onset and the last pushed sample
  double onset = 0, end = 0;         ///< s: t[first], t[last] + its period
  std::array<double, 2> impulse{};   ///< J, N s
  double impulse_norm = 0;           ///< |J|, N s
  double peak = 0;                   ///< N
  double direction = 0;              ///< rad in [0, 2 pi), from +x towards +y
  double onset_std = 0, impulse_std = 0, peak_std = 0, direction_std = 0;  ///< s, N s, N, rad
  std::array<double, 2> impulse_axis_std{};  ///< N s
  bool white_noise_std = false;      ///< sigma_J from the white-noise formula (too few quiet windows)
};

struct Detection {
  NoiseLevel noise;
  std::vector<DetectedPush> pushes;
  int rejected = 0;  ///< events shorter than min_duration
};

/// The pushes of a series: t (n, strictly increasing), f (n x 2 interleaved, or n x stride
/// with the horizontal components first).
Detection detect_pushes(const std::vector<double>& t, const std::vector<double>& f, int stride,
                        const DetectorOptions& opt);

}  // namespace gaitkit::log
