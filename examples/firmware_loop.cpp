// examples/firmware_loop.cpp: what a 10 kHz control task on a microcontroller does with gpiftc,
// against a plant simulated in the same program.
//
// Only the step-by-step controller is used: FtcController (FTC outer loop, eq. 13, with the
// nominal model inside) around the PD+ inner loop (eqs. 20-21). Everything lives on the stack or in
// static storage; no heap, no exceptions, no RTTI. It builds with
//
//   g++ -std=c++17 -O2 -fno-exceptions -fno-rtti -I cpp/include -isystem <eigen3>
//       examples/firmware_loop.cpp -o firmware_loop
// (CI: .ci/run; CMake: -DGPIFTC_BUILD_EXAMPLES=ON builds it as gpiftc_firmware_loop, a CTest test).
//
// The loop runs in logical time (as fast as possible, t_k = k / 10 kHz) by default; with
// --realtime it waits for each 100 µs deadline (clock_nanosleep, absolute) and counts overruns.
// An actuator fault f₁ (the actuator delivers 3.4 N m more than commanded, the paper's case 2) is
// injected at t_f = 10 s; the tracking error before and after is printed, with and without the FTC
// loop. Exit status 0 when every block was valid and the FTC loop kept the error within the paper's
// 2° margin (Definition 1), 1 otherwise.
//
//   firmware_loop [--realtime] [--duration SECONDS]
#include <gpiftc/faults.hpp>
#include <gpiftc/ftc.hpp>
#include <gpiftc/integrate.hpp>
#include <gpiftc/model/pendulum.hpp>
#include <gpiftc/pd_plus.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#if defined(__unix__)
#include <time.h>
#define FIRMWARE_LOOP_HAS_CLOCK 1
#else
#define FIRMWARE_LOOP_HAS_CLOCK 0
#endif

namespace {

using Model = gpiftc::Pendulum<double>;
using Inner = gpiftc::PdPlus<Model>;
using Controller = gpiftc::FtcController<Model, Inner, 3>;  // p = 3: the observer of §4.3
using V = gpiftc::Vec<double, 1>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kRate = 10000.0;  // Hz
constexpr double kDt = 1.0 / kRate;
constexpr double kFaultTime = 10.0;  // t_f [s]

/// Tracking-error statistics over one time window.
struct Window {
  double max_abs = 0.0, sum_sq = 0.0;
  long long n = 0;
  void add(double e) {
    max_abs = std::fabs(e) > max_abs ? std::fabs(e) : max_abs;
    sum_sq += e * e;
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum_sq / double(n)) : 0.0; }
};

struct RunResult {
  Window before, transient, after;  // [0, t_f), [t_f, t_f + 1 s), [t_f + 1 s, end)
  double first_alarm = -1.0;
  long long overruns = 0;
  double worst_lateness_us = 0.0;
  unsigned status_bits = 0;
};

#if FIRMWARE_LOOP_HAS_CLOCK
void add_ns(timespec& t, long ns) {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1000000000L) {
    t.tv_nsec -= 1000000000L;
    ++t.tv_sec;
  }
}
double diff_us(const timespec& a, const timespec& b) {  // a − b
  return double(a.tv_sec - b.tv_sec) * 1e6 + double(a.tv_nsec - b.tv_nsec) * 1e-3;
}
#endif

RunResult run(Controller& ctrl, const Model& plant, double duration, bool realtime) {
  RunResult r;
  // The "hardware": the true plant (with friction), the disturbance and the actuator fault.
  gpiftc::ActuatorFault<double, 1> fault;
  fault.shape = gpiftc::FaultShape::step;
  fault.magnitude(0) = 3.4;
  fault.onset = kFaultTime;
  gpiftc::Disturbance<double, 1> disturbance;
  disturbance.amplitude(0) = 0.02;
  disturbance.frequency = 1.0;

  const double w = 2 * kPi * 0.2;  // reference π/2 sin(2π 0.2 t)
  gpiftc::MechanicalState<double, 1> x;
  x.q(0) = 0.0;
  x.dq(0) = kPi / 2 * w;
  ctrl.reset(x.q, x.dq);
  const long long ticks = (long long)std::llround(duration * kRate);

#if FIRMWARE_LOOP_HAS_CLOCK
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
#endif
  for (long long k = 0; k < ticks; ++k) {
#if FIRMWARE_LOOP_HAS_CLOCK
    if (realtime) {  // wait for this tick's release time (a timer interrupt on the target)
      add_ns(next, long(1e9 / kRate));
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      timespec now;
      clock_gettime(CLOCK_MONOTONIC, &now);
      const double late = diff_us(now, next);
      if (late > r.worst_lateness_us) r.worst_lateness_us = late;
    }
#endif
    const double t = double(k) * kDt;
    // --- the control task: read sensors, one controller tick, write the actuator -------------
    gpiftc::Reference<double, 1> ref;
    ref.q(0) = kPi / 2 * std::sin(w * t);
    ref.dq(0) = kPi / 2 * w * std::cos(w * t);
    ref.ddq(0) = -kPi / 2 * w * w * std::sin(w * t);
    const gpiftc::ControlOutput<double, 1>& u = ctrl.step(x.q, x.dq, ref);
    r.status_bits |= u.status & ~unsigned(gpiftc::step_saturated);
    if (u.alarm && r.first_alarm < 0) r.first_alarm = t;
    // ------------------------------------------------------------------------------------------
#if FIRMWARE_LOOP_HAS_CLOCK
    if (realtime) {
      timespec done;
      clock_gettime(CLOCK_MONOTONIC, &done);
      if (diff_us(done, next) > 1e6 / kRate) ++r.overruns;  // the tick ended after the next release
    }
#endif
    const double e = (x.q(0) - ref.q(0)) * 180.0 / kPi;  // tracking error [°]
    if (t < kFaultTime)
      r.before.add(e);
    else if (t < kFaultTime + 1.0)
      r.transient.add(e);
    else
      r.after.add(e);
    // The plant over [t_k, t_k + dt] with the applied torque held (ZOH), fault and disturbance.
    const V tau = u.tau_applied + fault.value(t) + disturbance.value(t);
    gpiftc::rk4_step(plant, x, tau, kDt);
  }
  return r;
}

void print(const char* name, const RunResult& r) {
  std::printf("%-22s max|e| [deg]  before t_f %8.4f   t_f..t_f+1s %8.4f   after %8.4f\n", name, r.before.max_abs,
              r.transient.max_abs, r.after.max_abs);
  std::printf("%-22s rms  e [deg]  before t_f %8.4f   t_f..t_f+1s %8.4f   after %8.4f\n", "", r.before.rms(),
              r.transient.rms(), r.after.rms());
  if (r.first_alarm >= 0) std::printf("%-22s first alarm (|z1| > 1) at t = %.4f s\n", "", r.first_alarm);
}

}  // namespace

int main(int argc, char** argv) {
  bool realtime = false;
  double duration = 20.0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--realtime"))
      realtime = true;
    else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc)
      duration = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--realtime] [--duration SECONDS]\n", argv[0]);
      return 2;
    }
  }
#if !FIRMWARE_LOOP_HAS_CLOCK
  realtime = false;
#endif

  // Plant: the paper's pendulum (§4.1) with this project's friction; the nominal model (α₀) is the
  // same pendulum without friction. Blocks are built once, before the loop; with -fno-exceptions a
  // bad parameter leaves is_valid() false (checked here) instead of throwing.
  static const Model plant;
  gpiftc::PendulumParameters<double> p0;
  p0.B = 0.0;
  p0.Fc = 0.0;
  static const Model nominal(p0);
  static const Inner pd(nominal, gpiftc::PdPlusGains<double, 1>());  // K_p = 100, K_v = 50 (§4.4)
  gpiftc::FtcGains<double, 1, 3> gains;                              // ζ = 10, ωₙ = 60, §4.3 observer
  gains.observer = gpiftc::ObserverGains<1, 3>::paper();
  const gpiftc::Saturation<double, 1> saturation(V::Constant(4.48));  // τ_max = 4.48 N m
  static Controller ftc(nominal, pd, gains, saturation, kDt);
  static Controller inner_only(nominal, pd, gains, saturation, kDt, gpiftc::Integrator::rk4, false);
  if (!plant.is_valid() || !nominal.is_valid() || !pd.is_valid() || !saturation.is_valid() || !ftc.law().is_valid()) {
    std::printf("invalid configuration: %s%s\n", pd.status().message, ftc.law().status().message);
    return 1;
  }

  std::printf("10 kHz loop, %g s%s, actuator fault +3.4 N m at t_f = %g s, tau_max = 4.48 N m\n", duration,
              realtime ? " (real time)" : " (logical time)", kFaultTime);
  const RunResult with_ftc = run(ftc, plant, duration, realtime);
  print("FTC(PD+)", with_ftc);
  const RunResult without = run(inner_only, plant, duration, false);
  print("PD+ alone", without);
  if (realtime)
    std::printf("real time: %lld overruns of the 100 us period, worst release lateness %.1f us\n", with_ftc.overruns,
                with_ftc.worst_lateness_us);
  const bool ok = with_ftc.status_bits == 0 && with_ftc.before.max_abs <= 2.0 && with_ftc.transient.max_abs <= 2.0 &&
                  with_ftc.after.max_abs <= 2.0;
  std::printf("%s\n", ok ? "OK: the FTC loop kept |e| within 2 deg (Definition 1)" : "FAILED");
  return ok ? 0 : 1;
}
