// gpiftc/detect.hpp: fault detection (Fig. 5): an alarm while |s_i| > threshold_i on any channel,
// the first alarm time latched. The signal s is the FTC observer's lumped-perturbation estimate ẑ₁
// (the paper's ±1 of §4.4, in the units of the observer's input) or the fault estimate f̂ in
// N·m per joint derived from it (FtcController, ftc.hpp).
#pragma once

#include "core.hpp"

namespace gpiftc {

/// What the detector compares with its threshold: ẑ₁ (§4.4, default; tuned to the pendulum) or
/// the fault estimate f̂ [N·m per joint] (ControlOutput::fault_estimate).
enum class Detection { zhat1, fault_estimate };

template <class T, int N>
class FaultDetector {
 public:
  using VecN = Vec<T, N>;
  explicit FaultDetector(const VecN& threshold = filled<Vec<T, N>>(T(1))) : threshold_(threshold) {
    for (int i = 0; i < int(threshold_.size()); ++i)
      if (!(threshold_(i) > T(0)))
        status_.fail(GPIFTC_FIELD_MESSAGE("detector.threshold", "[%d] must be positive, got %g"), i,
                     double(threshold_(i)));
    detail::raise_if_failed(status_);
  }
  const ConfigStatus& status() const { return status_; }
  const VecN& threshold() const { return threshold_; }

  /// Checks the signal (ẑ₁ or f̂) at tick `tick` (time tick·dt); returns whether the alarm is raised at this tick.
  /// The time is formed only when first_alarm_time() is asked: no double arithmetic per tick
  /// (single-precision FPUs, e.g. the Cortex-M4F's, do double in software).
  bool check(const VecN& signal, long long tick, double dt) {
    alarm_ = (signal.cwiseAbs().array() > threshold_.array()).any();
    if (alarm_ && !has_alarmed_) {
      has_alarmed_ = true;
      first_alarm_tick_ = tick;
      tick_dt_ = dt;
    }
    return alarm_;
  }
  bool alarm() const { return alarm_; }
  bool has_alarmed() const { return has_alarmed_; }
  /// NaN until the first alarm.
  double first_alarm_time() const {
    if (!has_alarmed_) return std::numeric_limits<double>::quiet_NaN();
    return double(first_alarm_tick_) * tick_dt_;
  }
  void reset() {
    alarm_ = has_alarmed_ = false;
    first_alarm_tick_ = -1;
  }

 private:
  VecN threshold_;
  ConfigStatus status_;
  bool alarm_ = false, has_alarmed_ = false;
  long long first_alarm_tick_ = -1;  // latched by check()
  double tick_dt_ = 0.0;
};

}  // namespace gpiftc
