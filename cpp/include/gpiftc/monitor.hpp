// gpiftc/monitor.hpp: the verdict of Definition 1 in one place. Definition1Monitor watches one
// closed-loop run tick by tick (the true position against q_d and q_n, the commanded and applied
// torque, the controller's status bits, the state after each plant step) and gives the Summary:
// whether the error and the torque stayed within their limits with a bounded state (tolerant), and
// when the detector first alarmed relative to the fault onset, and the fault estimate f̂. Nothing is
// allocated.
#pragma once

#include "detect.hpp"
#include "ftc.hpp"
#include "integrate.hpp"

#include <algorithm>
#include <limits>

namespace gpiftc {

/// Which Definition 1 check broke first. divergence: the state left divergence_bound (or went
/// NaN), or the controller's torque or internal state went non-finite.
enum class StopReason { none = 0, error = 1, torque = 2, divergence = 3 };

/// One value per joint, for up to kMaxDof joints, stored inline (a Summary allocates nothing).
struct JointValues {
  double value[kMaxDof] = {};
  int size = 0;
  const double* begin() const { return value; }
  const double* end() const { return value + size; }
};

struct Summary {
  long long steps_run = 0;
  bool stopped_early = false;
  StopReason first_violation = StopReason::none;  // which Definition 1 limit broke first
  double first_violation_time = std::numeric_limits<double>::quiet_NaN();
  double max_tau_commanded = 0.0, max_tau_applied = 0.0;
  double max_error_deg = 0.0;  // max |q − q_d| [°] over the run
  // max |q − q_d| [°] before the earliest fault onset (the whole run without a fault) and from it
  // on (0 without a fault): the post-fault peak apart from the start-up transient.
  double max_error_deg_before_onset = 0.0, max_error_deg_after_onset = 0.0;
  double max_nominal_error_deg = 0.0;  // max |q − q_n| [°]
  bool bounded = true;                 // the state stayed finite and within divergence_bound, and so did the
                                       // controller's torque and internal state (only that: not "performed well")
  double diverged_time = std::numeric_limits<double>::quiet_NaN();
  bool error_ok = true, torque_ok = true, tolerant = true;
  double first_alarm_time = std::numeric_limits<double>::quiet_NaN();
  double fault_onset = std::numeric_limits<double>::quiet_NaN();
  double alarm_latency = std::numeric_limits<double>::quiet_NaN();
  bool false_alarm = false;         // an alarm before the fault onset (or with no fault at all)
  long long non_finite_ticks = 0;   // ticks held: NaN/inf measurement, torque or controller state
  long long implausible_ticks = 0;  // ticks held: measurement beyond the plausibility bounds
  // The FTC loop's fault estimate f̂ [N·m] (ControlOutput::fault_estimate): max |f̂| over the joints
  // before the fault onset (the whole run without a fault: the detector's margin) and from it on;
  // NaN when the controller cannot form f̂. 0 without FTC.
  double max_fault_estimate_before_onset = 0.0, max_fault_estimate_after_onset = 0.0;
  JointValues fault_estimate;  // f̂ per joint at the last tick run [N·m]
};

/// Definition 1 on one run of `steps` ticks. Per tick: observe() (the controller's output, before
/// the plant moves), then proceed() (after it moved). At the end: summary().
template <class T, int N>
class Definition1Monitor {
 public:
  using VecN = Vec<T, N>;
  static_assert(capacity<N> <= kMaxDof, "the Summary holds f̂ for at most GPIFTC_MAX_DOF joints: define it larger");

  /// error_limit_deg: on max |q − q_d| [°]; torque_limit: on |τ_commanded| per joint (before
  /// saturation); divergence_bound: on |q|, |q̇| (beyond it, or NaN, is divergence);
  /// stop_on_violation: proceed() says stop at the first broken limit; fault_onset: the earliest
  /// fault onset (infinity: no fault), against which alarms are judged.
  Definition1Monitor(double error_limit_deg, const VecN& torque_limit, double divergence_bound, bool stop_on_violation,
                     long long steps, double fault_onset)
      : error_limit_deg_(error_limit_deg),
        torque_limit_(torque_limit),
        divergence_bound_(divergence_bound),
        stop_on_violation_(stop_on_violation),
        steps_(steps) {
    if (fault_onset < std::numeric_limits<double>::infinity()) s_.fault_onset = fault_onset;
  }
  /// The same, with f̂ sized for n joints (a runtime-sized model's).
  Definition1Monitor(double error_limit_deg, const VecN& torque_limit, double divergence_bound, bool stop_on_violation,
                     long long steps, double fault_onset, int n)
      : Definition1Monitor(error_limit_deg, torque_limit, divergence_bound, stop_on_violation, steps, fault_onset) {
    fault_estimate_ = zeros<VecN>(n);
  }

  /// The tick at time t: q the true position (before the plant steps), q_d the reference, u what
  /// the controller produced.
  void observe(double t, const VecN& q, const VecN& q_d, const ControlOutput<T, N>& u) {
    if (u.status & ~unsigned(step_saturated)) count_held(u.status);  // a tick not used as it came
    const double err = double((q - q_d).cwiseAbs().maxCoeff()) * rad2deg;
    const double f_abs = double(u.fault_estimate.cwiseAbs().maxCoeff());
    if (t >= s_.fault_onset) {
      s_.max_error_deg_after_onset = std::max(s_.max_error_deg_after_onset, err);
      s_.max_fault_estimate_after_onset = nan_max(s_.max_fault_estimate_after_onset, f_abs);
    } else {  // before the onset, or the whole run without a fault (NaN onset)
      s_.max_error_deg_before_onset = std::max(s_.max_error_deg_before_onset, err);
      s_.max_fault_estimate_before_onset = nan_max(s_.max_fault_estimate_before_onset, f_abs);
    }
    s_.max_nominal_error_deg =
        std::max(s_.max_nominal_error_deg, double((q - u.q_nominal).cwiseAbs().maxCoeff()) * rad2deg);
    s_.max_tau_commanded = std::max(s_.max_tau_commanded, double(u.tau_commanded.cwiseAbs().maxCoeff()));
    s_.max_tau_applied = std::max(s_.max_tau_applied, double(u.tau_applied.cwiseAbs().maxCoeff()));
    fault_estimate_ = u.fault_estimate;
    const bool torque_over = (u.tau_commanded.cwiseAbs().array() > torque_limit_.array()).any();
    torque_broken_ = torque_broken_ || torque_over;
    StopReason broke = StopReason::none;
    if (u.status & (step_diverged | step_non_finite_state)) {
      broke = StopReason::divergence;
      diverge(t);  // at the first non-finite torque or state
    } else if (err > error_limit_deg_)
      broke = StopReason::error;
    else if (torque_over)
      broke = StopReason::torque;
    if (broke != StopReason::none) violate(broke, t);
  }

  /// After tick k moved the plant to x at t_next = t + dt: whether the run goes on. It stops when
  /// the state diverged, or at a broken limit with stop_on_violation.
  bool proceed(long long k, double t_next, const MechanicalState<T, N>& x) {
    s_.steps_run = k + 1;
    const bool diverged = !all_finite(x.q, x.dq) || x.q.cwiseAbs().maxCoeff() > divergence_bound_ ||
                          x.dq.cwiseAbs().maxCoeff() > divergence_bound_;
    if (diverged) {
      diverge(t_next);
      violate(StopReason::divergence, t_next);
    }
    if (diverged || (stop_on_violation_ && s_.first_violation != StopReason::none)) {
      s_.stopped_early = k + 1 < steps_;
      return false;
    }
    return true;
  }

  /// The Summary so far, with the verdicts and the detector's first alarm against the fault onset.
  Summary summary(const FaultDetector<T, N>& detector) const {
    Summary s = s_;
    s.max_error_deg = std::max(s.max_error_deg_before_onset, s.max_error_deg_after_onset);
    s.fault_estimate.size = int(fault_estimate_.size());
    for (int i = 0; i < s.fault_estimate.size; ++i) s.fault_estimate.value[i] = double(fault_estimate_(i));
    s.error_ok = s.bounded && !(s.max_error_deg > error_limit_deg_);
    s.torque_ok = s.bounded && !torque_broken_;
    s.tolerant = s.error_ok && s.torque_ok;
    if (detector.has_alarmed()) {
      s.first_alarm_time = detector.first_alarm_time();
      s.false_alarm = !(s.first_alarm_time >= s.fault_onset);  // NaN onset (no fault) → false alarm
      if (!s.false_alarm) s.alarm_latency = s.first_alarm_time - s.fault_onset;
    }
    return s;
  }

 private:
  static constexpr double rad2deg = 180.0 / 3.14159265358979323846;

  /// max(a, b), NaN once either is NaN (f̂ unknown stays unknown).
  static double nan_max(double a, double b) {
    return a != a || b != b ? std::numeric_limits<double>::quiet_NaN() : std::max(a, b);
  }
  void count_held(unsigned status) {
    if (status & (step_non_finite_input | step_diverged | step_non_finite_state)) ++s_.non_finite_ticks;
    if (status & step_implausible_measurement) ++s_.implausible_ticks;
  }
  void diverge(double t) {
    s_.bounded = false;
    if (!(s_.diverged_time == s_.diverged_time)) s_.diverged_time = t;  // the first time only
  }
  void violate(StopReason reason, double t) {
    if (s_.first_violation != StopReason::none) return;
    s_.first_violation = reason;
    s_.first_violation_time = t;
  }

  double error_limit_deg_;
  VecN torque_limit_;
  double divergence_bound_;
  bool stop_on_violation_;
  long long steps_;
  bool torque_broken_ = false;
  Summary s_;
  VecN fault_estimate_ = filled<VecN>(T(0));
};

}  // namespace gpiftc
