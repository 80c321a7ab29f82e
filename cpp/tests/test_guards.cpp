// The kernel's guards against silent wrong answers: models whose parameters overflow H(q) or the
// gravity gains are refused; a controller state gone NaN/inf is reported as such (not as a bad
// input) and ends a simulated run as divergence; a finite but implausible measurement is held
// like a NaN one and the loop recovers; a non-finite reset is refused; parallel_for survives
// threads that cannot be started; Trace::bytes_for is the size a trace really takes.
#include "check.hpp"
#include "scenarios.hpp"

#include <gpiftc/batch.hpp>
#include <gpiftc/gpiftc.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace {

using gpiftc::ConfigError;
using gpiftc::Integrator;
using gpiftc::Pendulum;
using gpiftc::PlanarArm;
using gpiftc::Vec;
using M = Pendulum<double>;
using V1 = Vec<double, 1>;
using Pd = gpiftc::PdPlus<M>;
using Ctl = gpiftc::FtcController<M, Pd>;

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

M pendulum_with(double L, double N = 26, double J = 0.0079, double Mb = 0.0883, double m = 0.05) {
  gpiftc::PendulumParameters<double> p;
  p.L = L;
  p.N = N;
  p.J = J;
  p.M = Mb;
  p.m = m;
  return M(p);
}

// ------------------------------------------------------------------ model overflow

void test_overflowing_parameters_are_refused() {
  CHECK_THROWS(pendulum_with(1e160), ConfigError, "L=1e+160");
  CHECK_THROWS(pendulum_with(1e160), ConfigError, "inertia");
  CHECK_THROWS(pendulum_with(1e160, 26, 0.0079, 0.0, 0.0), ConfigError, "inertia");  // inf · 0 = NaN
  // H = J = 1e-320 is positive, but its inverse overflows.
  CHECK_THROWS(pendulum_with(1e-200, 26, 1e-320), ConfigError, "J=");
  {
    gpiftc::PendulumParameters<double> p;
    p.g = 1e308;
    p.L = 100.0;
    CHECK_THROWS(M(p), ConfigError, "gravity gain");
  }
  // A large but representable pendulum is a valid model.
  const M big = pendulum_with(1e20);
  CHECK(big.is_valid() && std::isfinite(big.inertia(V1::Zero())(0, 0)));
  // The float kernel overflows sooner, and says so.
  gpiftc::PendulumParameters<float> pf;
  pf.L = 1e20f;
  CHECK_THROWS(Pendulum<float>(pf), ConfigError, "L=1e+20");
  // A parameter fault is validated the same way (eq. 10).
  CHECK_THROWS(M().with_parameter(0, 1e160), ConfigError, "L=1e+160");

  gpiftc::PlanarArmParameters<double> a;
  a.m1 = 1e300;
  a.lc1 = 1e10;
  CHECK_THROWS(PlanarArm<double>(a), ConfigError, "overflow");
  gpiftc::PlanarArmParameters<double> s;  // no inertia on link 2 and none of link 1 about the base
  s.lc1 = 0.0;
  s.I1 = 0.0;
  s.I2 = 0.0;
  CHECK_THROWS(PlanarArm<double>(s), ConfigError, "singular");
  CHECK(PlanarArm<double>().is_valid());
  // The closed form of min det H(q) used by the check, against det H at q2 = 0 and π.
  const PlanarArm<double> arm;
  const auto& p = arm.parameters();
  const double det_min = (p.m1 * p.lc1 * p.lc1 + p.I1) * (p.m2 * p.lc2 * p.lc2 + p.I2) + p.m2 * p.l1 * p.l1 * p.I2;
  CHECK_NEAR(arm.inertia(Vec<double, 2>(0.3, 0.0)).determinant(), det_min, 1e-12);
  CHECK_NEAR(arm.inertia(Vec<double, 2>(0.3, scenarios::kPi)).determinant(), det_min, 1e-12);
  CHECK(arm.inertia(Vec<double, 2>(0.3, 1.0)).determinant() > det_min);
}

// ------------------------------------------------------------------ non-finite internal state

Ctl paper_controller(double dt = 1e-4, const gpiftc::Plausibility<double, 1>& plaus = {}, bool ftc = true,
                     const M& model = M()) {
  return Ctl(model, Pd(model, gpiftc::PdPlusGains<double, 1>()), gpiftc::FtcGains<double, 1>(),
             gpiftc::Saturation<double, 1>(V1::Constant(4.48)), dt, Integrator::rk4, ftc, plaus);
}

void test_non_finite_nominal_state_is_not_a_bad_input() {
  Ctl c = paper_controller();
  c.reset(V1::Constant(0.0), V1::Zero());
  gpiftc::Reference<double, 1> r;
  const V1 q = V1::Constant(0.01), dq = V1::Zero();
  const auto& ok = c.step_with_nominal(q, dq, r, V1::Zero(), V1::Zero());
  CHECK((ok.status & ~unsigned(gpiftc::step_saturated)) == gpiftc::step_ok);
  const V1 last = ok.tau_applied;
  // Supplied q_n / τ_n are the nominal model's state: a NaN there is a state fault, not an input.
  const auto& bad = c.step_with_nominal(q, dq, r, V1::Constant(kNan), V1::Zero());
  CHECK(bad.status == gpiftc::step_non_finite_state);
  CHECK(bad.tau_applied(0) == last(0));
  CHECK(c.step_with_nominal(q, dq, r, V1::Zero(), V1::Constant(kInf)).status == gpiftc::step_non_finite_state);
  // Both at once: both bits.
  CHECK(c.step_with_nominal(V1::Constant(kNan), dq, r, V1::Constant(kNan), V1::Zero()).status ==
        (gpiftc::step_non_finite_input | gpiftc::step_non_finite_state));
}

/// A designer's model 40 times lighter than the plant, without saturation: the internal nominal
/// closed loop (H ë + K_v ė + K_p e = 0 with K_v dt / H ≈ 25) is sampled-unstable and overflows,
/// while the measurements stay finite and plausible.
M light_model() { return pendulum_with(0.24, 26, 0.0079 / 40, 0.0883 / 40, 0.05 / 40); }

void test_internal_nominal_model_overflow_is_a_state_fault() {
  const M model = light_model();
  Ctl c(model, Pd(model, gpiftc::PdPlusGains<double, 1>()), gpiftc::FtcGains<double, 1>(),
        gpiftc::Saturation<double, 1>(), 1e-4);
  c.reset(V1::Constant(0.1), V1::Zero());
  gpiftc::Reference<double, 1> r;
  long long state_ticks = 0, input_ticks = 0, first_state = -1;
  for (long long k = 0; k < 3000; ++k) {
    const auto& out = c.step(V1::Zero(), V1::Zero(), r);
    if (out.status & gpiftc::step_non_finite_input) ++input_ticks;
    if (out.status & gpiftc::step_non_finite_state) {
      ++state_ticks;
      if (first_state < 0) first_state = k;
    }
    CHECK(std::isfinite(out.tau_applied(0)));
  }
  CHECK(first_state > 0 && state_ticks == 3000 - first_state);  // held from then on, until reset
  CHECK(input_ticks == 0);
  c.reset(V1::Zero(), V1::Zero());
  CHECK(c.step(V1::Zero(), V1::Zero(), r).status == gpiftc::step_ok);
}

void test_simulate_counts_a_dead_controller_as_divergence() {
  const M plant;
  const M model = light_model();
  Ctl c(model, Pd(model, gpiftc::PdPlusGains<double, 1>()), gpiftc::FtcGains<double, 1>(),
        gpiftc::Saturation<double, 1>(), 1e-4);
  const auto ref = scenarios::paper_reference(5000, 1e-4);
  auto sc = scenarios::paper_scenario<double, 1>(ref, 0.0, 0, kInf);
  sc.decimation = 0;
  const gpiftc::Summary s = gpiftc::simulate(c, plant, sc, ref.table());
  CHECK(!s.bounded);
  CHECK(!s.tolerant && !s.error_ok && !s.torque_ok);
  CHECK(s.first_violation != gpiftc::StopReason::none);  // the error limit breaks first here
  CHECK(std::isfinite(s.diverged_time) && s.diverged_time > 0.0);
  CHECK(s.non_finite_ticks > 0);
  std::printf(
      "dead controller: first violation %d at %g s, diverged at %g s, %lld non-finite ticks, %lld implausible\n",
      int(s.first_violation), s.first_violation_time, s.diverged_time, s.non_finite_ticks, s.implausible_ticks);
}

// ------------------------------------------------------------------ plausibility guard

struct GlitchRun {
  std::vector<double> error_deg, zhat1, tau;
  std::vector<unsigned> status;
};

struct Glitch {
  long long at = -1;  // tick (-1: none)
  bool on_q = true;   // replaces the position measurement, else the velocity one
  double value = 0.0;
};

/// FTC(PD+) on the paper's pendulum under the f1 fault (3.4 N m from t = 1 s), closed in the
/// test; at one tick a measurement is replaced by the glitch value.
GlitchRun run_with_glitch(const Glitch& glitch, const gpiftc::Plausibility<double, 1>& plaus = {}) {
  const long long steps = 40000;
  const auto ref = scenarios::paper_reference(steps, 1e-4);
  Ctl c = paper_controller(1e-4, plaus);
  const auto r0 = scenarios::reference_row<double, 1>(ref, 0);
  c.reset(r0.q, r0.dq);
  gpiftc::MechanicalState<double, 1> x;
  x.q = r0.q;
  x.dq = r0.dq;
  const M plant;
  GlitchRun g;
  for (long long k = 0; k < steps; ++k) {
    const auto r = scenarios::reference_row<double, 1>(ref, k);
    V1 q = x.q, dq = x.dq;
    if (k == glitch.at) (glitch.on_q ? q : dq)(0) = glitch.value;
    const auto& out = c.step(q, dq, r);
    g.error_deg.push_back((x.q(0) - r.q(0)) * 180.0 / scenarios::kPi);
    g.zhat1.push_back(out.zhat1(0));
    g.tau.push_back(out.tau_applied(0));
    g.status.push_back(out.status);
    const double fault = k >= 10000 ? 3.4 : 0.0;  // f1 from t = 1 s
    gpiftc::integrate_step(Integrator::rk4, plant, x, V1(out.tau_applied + V1::Constant(fault)), 1e-4);
  }
  return g;
}

void test_a_glitch_is_held_like_a_nan_and_the_loop_recovers() {
  const long long at = 20000;  // t = 2 s, after the fault
  const GlitchRun clean = run_with_glitch(Glitch());
  const GlitchRun glitch = run_with_glitch(Glitch{at, true, 1e6});  // one 1e6 rad encoder sample
  const GlitchRun nan = run_with_glitch(Glitch{at, true, kNan});
  const GlitchRun fast = run_with_glitch(Glitch{at, false, 1e5});  // one 1e5 rad/s velocity sample
  const GlitchRun fast_nan = run_with_glitch(Glitch{at, false, kNan});
  CHECK(glitch.status[size_t(at)] == gpiftc::step_implausible_measurement);
  CHECK(fast.status[size_t(at)] == gpiftc::step_implausible_measurement);
  CHECK(fast.tau == fast_nan.tau && fast.zhat1 == fast_nan.zhat1);
  CHECK(nan.status[size_t(at)] == gpiftc::step_non_finite_input);
  CHECK(glitch.tau[size_t(at)] == glitch.tau[size_t(at - 1)]);  // the last torque held
  long long flagged = 0, differs_from_nan = 0;
  double worst_after = 0.0, worst_clean = 0.0, zmax = 0.0, zmax_clean = 0.0;
  for (size_t k = 0; k < glitch.status.size(); ++k) {
    if (glitch.status[k] & gpiftc::step_implausible_measurement) ++flagged;
    if (glitch.tau[k] != nan.tau[k] || glitch.zhat1[k] != nan.zhat1[k]) ++differs_from_nan;
    if (k > size_t(at)) {
      worst_after = std::max(worst_after, std::fabs(glitch.error_deg[k]));
      worst_clean = std::max(worst_clean, std::fabs(clean.error_deg[k]));
      zmax = std::max(zmax, std::fabs(glitch.zhat1[k]));
      zmax_clean = std::max(zmax_clean, std::fabs(clean.zhat1[k]));
    }
  }
  CHECK(flagged == 1);                              // only the glitch; no tick of the faulty run trips the guard
  CHECK(differs_from_nan == 0);                     // exactly the NaN path: nothing of the glitch reached the loop
  CHECK(worst_after < 0.5);                         // the tracking error stays at its normal size...
  CHECK_NEAR(worst_after, worst_clean, 0.05);       // ...that of the run without the glitch
  CHECK_NEAR(zmax, zmax_clean, 0.05 * zmax_clean);  // ẑ₁ stays at the fault's size (no 4e7)
  CHECK(std::count_if(clean.status.begin(), clean.status.end(),
                      [](unsigned s) { return (s & gpiftc::step_implausible_measurement) != 0; }) == 0);
}

void test_plausibility_bounds_are_validated_and_can_be_disabled() {
  gpiftc::Plausibility<double, 1> p;
  p.max_error(0) = 0.0;
  CHECK_THROWS(paper_controller(1e-4, p), ConfigError, "plausibility.max_error[0]");
  p.max_error(0) = kNan;
  CHECK_THROWS(paper_controller(1e-4, p), ConfigError, "plausibility.max_error[0]");
  p = gpiftc::Plausibility<double, 1>();
  p.max_velocity(0) = -1.0;
  CHECK_THROWS(paper_controller(1e-4, p), ConfigError, "plausibility.max_velocity[0]");
  // Infinite bounds: no guard; the glitch reaches the observer (what the guard prevents).
  p = gpiftc::Plausibility<double, 1>();
  p.max_error(0) = kInf;
  const GlitchRun off = run_with_glitch(Glitch{20000, true, 1e6}, p);
  CHECK(off.status[20000] == gpiftc::step_ok || off.status[20000] == gpiftc::step_saturated);
  double zmax = 0.0;
  for (double z : off.zhat1) zmax = std::max(zmax, std::fabs(z));
  CHECK(zmax > 1e5);
}

// ------------------------------------------------------------------ reset

void test_a_non_finite_reset_is_refused() {
  Ctl c = paper_controller();
  gpiftc::Reference<double, 1> r;
  CHECK(c.reset(V1::Zero(), V1::Zero()));
  CHECK(c.reset_status().ok);
  CHECK(!c.reset(V1::Constant(kNan), V1::Zero()));
  CHECK_CONTAINS(c.reset_status().message, "q0[0]");
  CHECK(!c.is_valid());
  const auto& held = c.step(V1::Zero(), V1::Zero(), r);
  CHECK(held.status == gpiftc::step_invalid_controller && held.tau_applied(0) == 0.0);
  CHECK(!c.reset(V1::Zero(), V1::Constant(-kInf)));
  CHECK_CONTAINS(c.reset_status().message, "dq0[0]");
  CHECK(c.reset(V1::Constant(0.2), V1::Zero()));
  CHECK(c.is_valid() && c.reset_status().ok);
  const auto& ok = c.step(V1::Constant(0.2), V1::Zero(), r);
  CHECK((ok.status & ~unsigned(gpiftc::step_saturated)) == gpiftc::step_ok && std::isfinite(ok.tau_applied(0)));
}

// ------------------------------------------------------------------ parallel_for without threads

/// Starts `allowed` threads, then fails like a pids or virtual-memory limit does.
struct FailingStart {
  int allowed = 0;
  bool bad_alloc = false;
  template <class Work>
  std::thread operator()(Work& work) {
    if (allowed <= 0) {
      if (bad_alloc) throw std::bad_alloc();
      throw std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again));
    }
    --allowed;
    return std::thread(std::ref(work));
  }
};

void test_parallel_for_runs_on_the_threads_that_started() {
  const long long n = 1000;
  for (int allowed : {0, 1, 2}) {
    for (bool bad_alloc : {false, true}) {
      std::vector<long long> out(size_t(n), -1);
      std::atomic<long long> calls{0};
      FailingStart start{allowed, bad_alloc};
      const int ran = gpiftc::parallel_for(
          n, 8,
          [&](long long i) {
            out[size_t(i)] = i * i;
            ++calls;
          },
          7, start);
      CHECK(ran == allowed + 1);
      CHECK(calls.load() == n);
      long long wrong = 0;
      for (long long i = 0; i < n; ++i) wrong += out[size_t(i)] != i * i;
      CHECK(wrong == 0);
    }
  }
  // A job's exception still comes back (lowest index), also without worker threads.
  FailingStart none{0, false};
  CHECK_THROWS(gpiftc::parallel_for(
                   10, 4,
                   [](long long i) {
                     if (i >= 3) throw std::runtime_error("job " + std::to_string(i));
                   },
                   1, none),
               std::runtime_error, "job 3");
  CHECK(gpiftc::parallel_for(0, 4, [](long long) {}) == 0);
}

// ------------------------------------------------------------------ trace size

void test_trace_bytes_is_what_a_trace_takes() {
  for (long long decimation : {1LL, 7LL, 1000LL, 5000LL}) {
    const auto ref = scenarios::paper_reference(3001, 1e-4);
    auto sc = scenarios::paper_scenario<double, 1>(ref, 0.0);
    sc.decimation = decimation;
    Ctl c = paper_controller();
    gpiftc::Trace trace;
    (void)gpiftc::simulate(c, M(), sc, ref.table(), &trace);
    double bytes =
        double(trace.t.size() + trace.q.size() + trace.dq.size() + trace.q_d.size() + trace.q_n.size() +
               trace.tracking_error.size() + trace.tau_cmd.size() + trace.tau_applied.size() + trace.tau_ftc.size() +
               trace.tau_plant.size() + trace.zhat1.size() + trace.fault_estimate.size()) *
            sizeof(double) +
        double(trace.alarm.size());
    CHECK(long(trace.t.size()) == gpiftc::Trace::rows_for(sc.steps, decimation));
    CHECK(bytes == gpiftc::Trace::bytes_for(sc.steps, decimation, 1));
    CHECK(trace.q.capacity() == trace.q.size());  // reserved exactly: no reallocation, no slack
  }
  CHECK(gpiftc::Trace::bytes_for(100000000, 1, 1) > 8e9);  // 10⁴ s at 10 kHz: ~8.1 GB
  CHECK(gpiftc::Trace::bytes_for(100000000, 0, 1) == 0.0);
}

}  // namespace

TEST_CASE("test_overflowing_parameters_are_refused()") { test_overflowing_parameters_are_refused(); }

TEST_CASE("test_non_finite_nominal_state_is_not_a_bad_input()") { test_non_finite_nominal_state_is_not_a_bad_input(); }

TEST_CASE("test_internal_nominal_model_overflow_is_a_state_fault()") {
  test_internal_nominal_model_overflow_is_a_state_fault();
}

TEST_CASE("test_simulate_counts_a_dead_controller_as_divergence()") {
  test_simulate_counts_a_dead_controller_as_divergence();
}

TEST_CASE("test_a_glitch_is_held_like_a_nan_and_the_loop_recovers()") {
  test_a_glitch_is_held_like_a_nan_and_the_loop_recovers();
}

TEST_CASE("test_plausibility_bounds_are_validated_and_can_be_disabled()") {
  test_plausibility_bounds_are_validated_and_can_be_disabled();
}

TEST_CASE("test_a_non_finite_reset_is_refused()") { test_a_non_finite_reset_is_refused(); }

TEST_CASE("test_parallel_for_runs_on_the_threads_that_started()") {
  test_parallel_for_runs_on_the_threads_that_started();
}

TEST_CASE("test_trace_bytes_is_what_a_trace_takes()") { test_trace_bytes_is_what_a_trace_takes(); }
