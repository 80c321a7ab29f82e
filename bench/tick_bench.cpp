// bench/tick_bench.cpp: latency of one controller tick and cost of one closed-loop simulation step.
// Built and run by bench/run.py (which records the compiler flags); prints one JSON object.
//
// Tick = FtcController::step: nominal model (PD+ copy + RK4 step of the nominal model), FTC law,
// inner PD+, saturation, outer observer update, detector. The plant (RK4, with friction, the
// disturbance and a step actuator fault at t_f = 10 s) runs in the same loop outside the timed
// region, so the controller sees the data it sees in the paper's scenario.
//
// Per-tick timings use the TSC (lfence; rdtsc ... rdtscp; lfence) converted to ns with a frequency
// calibrated against std::chrono::steady_clock; they include the timer's own overhead, which is
// measured the same way around an empty region and reported as timer_overhead_ns (not subtracted).
// A second figure, batch_mean_ns, is the mean over a replay of the recorded measurements with no
// timer inside the loop.
//
// One program per model (-DBENCH_CASE=1: pendulum double/float, 2: planar arm, 7: 7-link chain), so
// that bench/run.py compiles them in parallel.
//
// --count (BENCH_CASE=1): one simulate() of the n = 1 double case (MaxOrder 6, no trace) and nothing
// else, for counting its instructions (bench/callgrind.py); --trajectory FILE then also writes q of
// every tick (float64) of a traced run, to compare builds bit for bit.
//
//   tick_bench [--quick] [--reps R] [--steps K] [--count [--trajectory FILE]]
#include <gpiftc/gpiftc.hpp>
#include <gpiftc/model/chain.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_timing.hpp"

namespace {

using namespace bench_timing;
constexpr double kPi = 3.14159265358979323846;

/// A sampled reference: joint i follows a_i sin(2π f t + φ_i).
template <class T, int N>
struct RefTable {
  std::vector<double> q, dq, ddq;
  long long rows = 0;
  gpiftc::ReferenceTable table() const { return {q.data(), dq.data(), ddq.data(), rows}; }
  gpiftc::Reference<T, N> at(long long k) const {
    gpiftc::Reference<T, N> r;
    for (int i = 0; i < N; ++i) {
      r.q(i) = T(q[size_t(k * N + i)]);
      r.dq(i) = T(dq[size_t(k * N + i)]);
      r.ddq(i) = T(ddq[size_t(k * N + i)]);
    }
    return r;
  }
};

template <class T, int N>
RefTable<T, N> sinusoid(long long rows, double dt, const double* amp, const double* phase, double f) {
  RefTable<T, N> r;
  r.rows = rows;
  r.q.resize(size_t(rows * N));
  r.dq.resize(r.q.size());
  r.ddq.resize(r.q.size());
  const double w = 2 * kPi * f;
  for (long long k = 0; k < rows; ++k)
    for (int i = 0; i < N; ++i) {
      const double t = double(k) * dt, s = std::sin(w * t + phase[i]), c = std::cos(w * t + phase[i]);
      r.q[size_t(k * N + i)] = amp[i] * s;
      r.dq[size_t(k * N + i)] = amp[i] * w * c;
      r.ddq[size_t(k * N + i)] = -amp[i] * w * w * s;
    }
  return r;
}

/// The paper's §4.4 setting for any model: 10 kHz, 20 s, PD+ (100, 50), FTC (ζ = 10, ωₙ = 60, the
/// §4.3 observer), disturbance 0.02 sin(2π t) N m, actuator step fault at t_f = 10 s.
template <class Model>
struct Setup {
  using T = typename Model::Scalar;
  static constexpr int N = Model::dof;
  Model plant, nominal;
  gpiftc::Saturation<T, N> saturation;
  gpiftc::Scenario<T, N> scenario;
  RefTable<T, N> ref;
};

template <class Model>
Setup<Model> make_setup(const Model& plant, const Model& nominal,
                        const RefTable<typename Model::Scalar, Model::dof>& ref, double tau_max, double fault) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  Setup<Model> s{plant, nominal, gpiftc::Saturation<T, N>(gpiftc::Vec<T, N>::Constant(T(tau_max))), {}, ref};
  auto& sc = s.scenario;
  sc.dt = 1e-4;
  sc.steps = ref.rows;
  for (int i = 0; i < N; ++i) {
    sc.q0(i) = T(ref.q[size_t(i)]);
    sc.dq0(i) = T(ref.dq[size_t(i)]);
  }
  sc.actuator_fault.shape = gpiftc::FaultShape::step;
  sc.actuator_fault.magnitude(0) = T(fault);
  sc.actuator_fault.onset = T(10);
  sc.disturbance.amplitude = gpiftc::Vec<T, N>::Constant(T(0.02));
  sc.disturbance.frequency = T(1);
  sc.torque_limit = gpiftc::Vec<T, N>::Constant(T(tau_max));
  sc.decimation = 0;
  return s;
}

template <class Model, int MaxOrder>
using Controller = gpiftc::FtcController<Model, gpiftc::PdPlus<Model>, MaxOrder>;

template <class Model, int MaxOrder>
Controller<Model, MaxOrder> make_controller(const Setup<Model>& s) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  gpiftc::PdPlus<Model> pd(s.nominal, gpiftc::PdPlusGains<T, N>());
  gpiftc::FtcGains<T, N, MaxOrder> g;
  g.observer = gpiftc::ObserverGains<N, MaxOrder>::paper();
  return Controller<Model, MaxOrder>(s.nominal, pd, g, s.saturation, s.scenario.dt);
}

struct TickResult {
  Stats tick;
  double batch_mean_ns = 0;
  double max_error_deg = 0;  // of the timed closed loop, to show it is the real scenario
};

/// reps × steps timed ticks in closed loop with the plant; then a timer-free replay.
template <class Model, int MaxOrder>
TickResult bench_tick(const Setup<Model>& s, int reps, double per_ns) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  using V = gpiftc::Vec<T, N>;
  auto c = make_controller<Model, MaxOrder>(s);
  const long long K = s.scenario.steps;
  std::vector<unsigned> cycles;
  cycles.reserve(size_t(K) * size_t(reps));
  std::vector<V> rec_q(static_cast<size_t>(K)), rec_qd(static_cast<size_t>(K));
  TickResult res;
  for (int rep = 0; rep < reps; ++rep) {
    c.reset(s.scenario.q0, s.scenario.dq0);
    gpiftc::MechanicalState<T, N> x;
    x.q = s.scenario.q0;
    x.dq = s.scenario.dq0;
    for (long long k = 0; k < K; ++k) {
      const T t = T(double(k) * s.scenario.dt);
      gpiftc::Reference<T, N> r = s.ref.at(k);
      V q = x.q, dq = x.dq;
      if (rep == 0) {
        rec_q[size_t(k)] = q;
        rec_qd[size_t(k)] = dq;
      }
      const unsigned long long t0 = stamp_begin();
      clobber(q);
      clobber(dq);
      clobber(r);
      const auto& u = c.step(q, dq, r);
      use(u);
      const unsigned long long t1 = stamp_end();
      cycles.push_back(unsigned(t1 - t0));
      if (rep == 0)
        res.max_error_deg = std::max(res.max_error_deg, double((x.q - r.q).cwiseAbs().maxCoeff()) * 180.0 / kPi);
      const V tau = u.tau_applied + s.scenario.actuator_fault.value(t) + s.scenario.disturbance.value(t);
      gpiftc::rk4_step(s.plant, x, tau, T(s.scenario.dt));
    }
  }
  res.tick = stats_of(cycles, per_ns);
  // Timer-free replay of the recorded measurements (same data, same branches).
  std::vector<double> means;
  for (int rep = 0; rep < std::max(3, reps); ++rep) {
    c.reset(s.scenario.q0, s.scenario.dq0);
    T sink = T(0);
    const auto t0 = Clock::now();
    for (long long k = 0; k < K; ++k) {
      gpiftc::Reference<T, N> r = s.ref.at(k);
      sink += c.step(rec_q[size_t(k)], rec_qd[size_t(k)], r).tau_applied(0);
    }
    const auto t1 = Clock::now();
    use(sink);
    means.push_back(double(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()) / double(K));
  }
  std::sort(means.begin(), means.end());
  res.batch_mean_ns = means[means.size() / 2];
  return res;
}

struct SimResult {
  double ns_per_step = 0;    // median over reps, simulate() without a trace
  double wall_s = 0;         // median wall time of the whole scenario without a trace
  double wall_traced_s = 0;  // the same with a trace recorded every 10th tick (as Python does)
  double max_error_deg = 0;
  bool tolerant = false;
};

template <class Model, int MaxOrder>
SimResult bench_sim(const Setup<Model>& s, int reps) {
  auto c = make_controller<Model, MaxOrder>(s);
  const auto table = s.ref.table();
  std::vector<double> walls, traced;
  SimResult r;
  for (int rep = 0; rep < reps; ++rep) {
    const auto t0 = Clock::now();
    const gpiftc::Summary sum = gpiftc::simulate(c, s.plant, s.scenario, table);
    const auto t1 = Clock::now();
    walls.push_back(std::chrono::duration<double>(t1 - t0).count());
    r.max_error_deg = sum.max_error_deg;
    r.tolerant = sum.tolerant;
    auto sc = s.scenario;
    sc.decimation = 10;
    gpiftc::Trace trace;
    const auto t2 = Clock::now();
    gpiftc::simulate(c, s.plant, sc, table, &trace);
    const auto t3 = Clock::now();
    traced.push_back(std::chrono::duration<double>(t3 - t2).count());
  }
  std::sort(walls.begin(), walls.end());
  std::sort(traced.begin(), traced.end());
  r.wall_s = walls[walls.size() / 2];
  r.wall_traced_s = traced[traced.size() / 2];
  r.ns_per_step = r.wall_s * 1e9 / double(s.scenario.steps);
  return r;
}

std::string out_tick(const char* name, const TickResult& r) {
  char b[200];
  std::snprintf(b, sizeof b, ", \"batch_mean_ns\": %.1f, \"closed_loop_max_error_deg\": %.5f}", r.batch_mean_ns,
                r.max_error_deg);
  return std::string("    \"") + name + "\": " + json_stats(r.tick) + b;
}
std::string out_sim(const char* name, const SimResult& r) {
  char b[300];
  std::snprintf(
      b, sizeof b,
      "    \"%s\": {\"ns_per_step\": %.1f, \"wall_s\": %.5f, \"wall_traced_s\": %.5f, \"max_error_deg\": %.5f, "
      "\"tolerant\": %s}",
      name, r.ns_per_step, r.wall_s, r.wall_traced_s, r.max_error_deg, r.tolerant ? "true" : "false");
  return b;
}

#if BENCH_CASE == 1
/// --count: simulate() of the paper's pendulum case (double, MaxOrder 6, no trace) once; with a
/// trajectory file, a traced run's q per tick too. Prints the Summary's figures.
int count_sim(long long steps, const char* trajectory) {
  using gpiftc::Pendulum;
  const double a1[1] = {kPi / 2}, ph1[1] = {0.0};
  Pendulum<double> plant;
  const Pendulum<double> nominal = plant.with_parameter(6, 0.0).with_parameter(7, 0.0);
  const auto s = make_setup(plant, nominal, sinusoid<double, 1>(steps, 1e-4, a1, ph1, 0.2), 4.48, 3.4);
  auto c = make_controller<Pendulum<double>, 6>(s);
  const gpiftc::Summary sum = gpiftc::simulate(c, s.plant, s.scenario, s.ref.table());
  if (trajectory) {
    auto sc = s.scenario;
    sc.decimation = 1;
    gpiftc::Trace trace;
    gpiftc::simulate(c, s.plant, sc, s.ref.table(), &trace);
    std::FILE* f = std::fopen(trajectory, "wb");
    if (!f || std::fwrite(trace.q.data(), sizeof(double), trace.q.size(), f) != trace.q.size() || std::fclose(f)) {
      std::fprintf(stderr, "tick_bench: cannot write %s\n", trajectory);
      return 1;
    }
  }
  std::printf(
      "{\"steps\": %lld, \"max_error_deg\": %.17g, \"max_tau_commanded\": %.17g, \"first_alarm_time\": %.17g}\n",
      sum.steps_run, sum.max_error_deg, sum.max_tau_commanded, sum.first_alarm_time);
  return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, count = false;
  const char* trajectory = nullptr;
  int reps = 0;
  long long steps = 0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[i], "--count"))
      count = true;
    else if (!std::strcmp(argv[i], "--trajectory") && i + 1 < argc)
      trajectory = argv[++i];
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--steps") && i + 1 < argc)
      steps = std::atoll(argv[++i]);
  }
  if (reps <= 0) reps = quick ? 2 : 10;
#if BENCH_CASE == 1
  if (count) return count_sim(steps > 0 ? steps : 200000, trajectory);
#else
  if (count) {
    std::fprintf(stderr, "tick_bench: --count needs BENCH_CASE=1\n");
    return 2;
  }
#endif
  const int cpu = pin_to_last_cpu();
  const double per_ns = calibrate();
  const long long K = steps > 0 ? steps : 200000;  // 20 s at 10 kHz
  const double dt = 1e-4;
  const int sim_reps = quick ? 3 : 7;
  std::vector<std::string> ticks, sims;
  const Stats timer = bench_timer(K * reps / 2, per_ns);

#if BENCH_CASE == 1
  // n = 1: the paper's pendulum (§4.4), π/2 sin(2π 0.2 t), τ_max = 4.48 N m, f₁ = 3.4 N m.
  using gpiftc::Pendulum;
  const double a1[1] = {kPi / 2}, ph1[1] = {0.0};
  Pendulum<double> pd_plant;
  Pendulum<double> pd_nom = pd_plant.with_parameter(6, 0.0).with_parameter(7, 0.0);  // without friction
  Pendulum<float> pf_plant;
  Pendulum<float> pf_nom = pf_plant.with_parameter(6, 0.0f).with_parameter(7, 0.0f);
  const auto s1d = make_setup(pd_plant, pd_nom, sinusoid<double, 1>(K, dt, a1, ph1, 0.2), 4.48, 3.4);
  const auto s1f = make_setup(pf_plant, pf_nom, sinusoid<float, 1>(K, dt, a1, ph1, 0.2), 4.48, 3.4);
  ticks.push_back(out_tick("n1_double", bench_tick<Pendulum<double>, 6>(s1d, reps, per_ns)));
  ticks.push_back(out_tick("n1_float", bench_tick<Pendulum<float>, 6>(s1f, reps, per_ns)));
  ticks.push_back(out_tick("n1_double_maxorder3", bench_tick<Pendulum<double>, 3>(s1d, reps, per_ns)));
  ticks.push_back(out_tick("n1_float_maxorder3", bench_tick<Pendulum<float>, 3>(s1f, reps, per_ns)));
  sims.push_back(out_sim("n1_double", bench_sim<Pendulum<double>, 6>(s1d, sim_reps)));
  sims.push_back(out_sim("n1_float", bench_sim<Pendulum<float>, 6>(s1f, sim_reps)));
#elif BENCH_CASE == 2
  // n = 2: the planar arm, joints 0.6 sin, 0.4 sin(· + 0.5), no saturation, 2 N m fault on joint 1.
  using gpiftc::PlanarArm;
  const double a2[2] = {0.6, 0.4}, ph2[2] = {0.0, 0.5};
  PlanarArm<double> arm;
  auto arm_p = arm.parameters();
  arm_p.B1 = arm_p.B2 = arm_p.Fc1 = arm_p.Fc2 = 0.0;
  const auto s2 = make_setup(arm, PlanarArm<double>(arm_p), sinusoid<double, 2>(K, dt, a2, ph2, 0.2),
                             gpiftc::infinity<double>(), 2.0);
  ticks.push_back(out_tick("n2_double", bench_tick<PlanarArm<double>, 6>(s2, reps, per_ns)));
  sims.push_back(out_sim("n2_double", bench_sim<PlanarArm<double>, 6>(s2, sim_reps)));
#elif BENCH_CASE == 7
  // n = 7: the generic chain, joint i 0.5 sin(2π 0.2 t + 0.4 i), τ_max = 4.48, 0.05 N m fault on joint 1.
  using Chain7 = gpiftc::Chain<double, 7>;
  double a7[7], ph7[7];
  for (int i = 0; i < 7; ++i) {
    a7[i] = 0.5;
    ph7[i] = 0.4 * i;
  }
  Chain7 chain;
  auto chain_p = chain.parameters();
  chain_p.B.setZero();
  chain_p.Fc.setZero();
  const auto s7 = make_setup(chain, Chain7(chain_p), sinusoid<double, 7>(K, dt, a7, ph7, 0.2), 4.48, 0.05);
  ticks.push_back(out_tick("n7_double", bench_tick<Chain7, 6>(s7, reps, per_ns)));
  ticks.push_back(out_tick("n7_double_maxorder3", bench_tick<Chain7, 3>(s7, reps, per_ns)));
  sims.push_back(out_sim("n7_double", bench_sim<Chain7, 6>(s7, sim_reps)));
#else
#error "BENCH_CASE must be 1, 2 or 7"
#endif

  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += v[i] + (i + 1 < v.size() ? ",\n" : "\n");
    return s;
  };
  std::printf(
      "{\n  \"case\": %d, \"timer\": \"%s\", \"stamps_per_ns\": %.6f, \"cpu\": %d, \"reps\": %d, \"steps\": %lld,\n",
      BENCH_CASE, BENCH_TSC ? "tsc (lfence; rdtsc .. rdtscp; lfence)" : "steady_clock", per_ns, cpu, reps, K);
  std::printf("  \"timer_overhead_ns\": %s},\n", json_stats(timer).c_str());
  std::printf("  \"tick_ns\": {\n%s  },\n", join(ticks).c_str());
  std::printf("  \"sim\": {\n%s  }\n}\n", join(sims).c_str());
  return 0;
}
