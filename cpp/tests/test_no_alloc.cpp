// FtcController::step() allocates nothing and throws nothing (ftc.hpp: "step() allocates nothing,
// throws nothing and locks nothing"), also on NaN/inf inputs and on implausible (glitch) samples.
//
// Two independent traps:
//  * every replaceable global operator new / new[] (plain, nothrow, aligned, aligned nothrow) is
//    replaced by a counting version;
//  * Eigen's own heap (which calls malloc directly, not operator new) is trapped with
//    EIGEN_RUNTIME_NO_MALLOC (set by CMakeLists.txt for this target) and
//    Eigen::internal::set_is_malloc_allowed(false); eigen_assert is redefined below so that the
//    trap counts even in an NDEBUG (Release) build.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "build this test with -DEIGEN_RUNTIME_NO_MALLOC (see cpp/tests/CMakeLists.txt)"
#endif

namespace trap {
inline long long eigen_assert_failures = 0;
inline long long news = 0;
inline bool quiet = false;  // the positive control below trips the trap on purpose
inline void eigen_assert_failed(const char* expr, const char* file, int line) {
  ++eigen_assert_failures;
  if (!quiet && eigen_assert_failures <= 3) std::fprintf(stderr, "eigen_assert failed: %s (%s:%d)\n", expr, file, line);
}
}  // namespace trap

// Must precede every Eigen include: active with or without NDEBUG, counts instead of aborting.
#define eigen_assert(x)                                                             \
  do {                                                                              \
    if (!static_cast<bool>(x)) ::trap::eigen_assert_failed(#x, __FILE__, __LINE__); \
  } while (false)

#include "check.hpp"
#include "scenarios.hpp"

#include <gpiftc/gpiftc.hpp>

// ------------------------------------------------------------------ counting operator new

namespace {
void* counted_alloc(std::size_t n) noexcept {
  ++trap::news;
  return std::malloc(n ? n : 1);
}
void* counted_aligned_alloc(std::size_t n, std::align_val_t al) noexcept {
  ++trap::news;
  std::size_t a = static_cast<std::size_t>(al);
  if (a < sizeof(void*)) a = sizeof(void*);
  void* p = nullptr;
  if (posix_memalign(&p, a, n ? n : 1) != 0) return nullptr;
  return p;
}
}  // namespace

void* operator new(std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t al) {
  if (void* p = counted_aligned_alloc(n, al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t al) {
  if (void* p = counted_aligned_alloc(n, al)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  return counted_aligned_alloc(n, al);
}
void* operator new[](std::size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  return counted_aligned_alloc(n, al);
}
// GCC cannot see that the replaced operator new above returns malloc'd memory.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

using gpiftc::Integrator;
using gpiftc::Pendulum;
using gpiftc::PlanarArm;
using gpiftc::Vec;

/// Counts inside [begin(), end()): operator new calls and Eigen heap allocations.
struct Region {
  long long news0 = 0, eigen0 = 0;
  void begin() {
    news0 = trap::news;
    eigen0 = trap::eigen_assert_failures;
    Eigen::internal::set_is_malloc_allowed(false);
  }
  void end(long long& news, long long& eigen) {
    Eigen::internal::set_is_malloc_allowed(true);
    news = trap::news - news0;
    eigen = trap::eigen_assert_failures - eigen0;
  }
};

/// The traps themselves work (otherwise "0 allocations" would prove nothing).
void test_traps_work() {
  Region r;
  long long news = 0, eigen = 0;
  r.begin();
  void* a = ::operator new(24);
  void* b = ::operator new[](24);
  void* c = ::operator new(24, std::nothrow);
  void* d = ::operator new[](24, std::nothrow);
  void* e = ::operator new(256, std::align_val_t(64));
  void* f = ::operator new[](256, std::align_val_t(128));
  void* g = ::operator new(256, std::align_val_t(64), std::nothrow);
  void* h = ::operator new[](256, std::align_val_t(64), std::nothrow);
  r.end(news, eigen);
  CHECK(news == 8);
  CHECK(eigen == 0);
  CHECK(reinterpret_cast<std::uintptr_t>(e) % 64 == 0 && reinterpret_cast<std::uintptr_t>(f) % 128 == 0);
  ::operator delete(a);
  ::operator delete[](b);
  ::operator delete(c, std::nothrow);
  ::operator delete[](d, std::nothrow);
  ::operator delete(e, std::align_val_t(64));
  ::operator delete[](f, std::align_val_t(128));
  ::operator delete(g, std::align_val_t(64), std::nothrow);
  ::operator delete[](h, std::align_val_t(64), std::nothrow);

  trap::quiet = true;
  r.begin();
  double sum = 0.0;
  {
    Eigen::VectorXd v(50);  // Eigen's heap: malloc, not operator new
    v.setOnes();
    sum = v.sum();
  }
  r.end(news, eigen);
  trap::quiet = false;
  CHECK_NEAR(sum, 50.0, 0.0);
  CHECK(eigen >= 1);  // the EIGEN_RUNTIME_NO_MALLOC trap fired
  CHECK(news == 0);
  r.begin();
  {
    std::vector<int> v(10);
    v[3] = 1;
  }
  r.end(news, eigen);
  CHECK(news == 1);
}

struct LoopResult {
  long long news = 0, eigen = 0, throws = 0, non_finite_outputs = 0, flagged = 0, implausible = 0, steps = 0;
};

/// 10000 ticks of controller + plant inside the counted region; every 1000th tick gets a NaN
/// position, every 1000th + 500 an infinite velocity, every 1000th + 250 a 1e6 rad position and
/// every 1000th + 750 a 1e5 rad/s velocity (the plausibility guard).
template <class Model, class Inner>
LoopResult run_loop(gpiftc::FtcController<Model, Inner>& ctl, const Model& plant, const scenarios::ReferenceArrays& ref,
                    bool with_nominal_table, const std::vector<double>& qn, const std::vector<double>& taun) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  using V = Vec<T, N>;
  const int n = plant.size();
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  const long long steps = 10000;
  const auto r0 = scenarios::reference_row<T, N>(ref, 0);
  ctl.reset(r0.q, r0.dq);
  gpiftc::MechanicalState<T, N> x;
  x.q = r0.q;
  x.dq = r0.dq;
  gpiftc::ActuatorFault<T, N> fault;
  fault.shape = gpiftc::FaultShape::step;
  fault.magnitude = V::Constant(n, T(0.3));
  fault.onset = T(0.5);
  // Warm-up outside the counted region (nothing lazily allocated should exist, but be fair).
  {
    auto c2 = ctl;
    c2.step(r0.q, r0.dq, r0);
  }
  LoopResult res;
  Region region;
  region.begin();
  for (long long k = 0; k < steps; ++k) {
    try {
      const auto r = scenarios::reference_row<T, N>(ref, k);
      V qm = x.q, qdm = x.dq;
      if (k % 1000 == 999) qm(0) = nan;
      if (k % 1000 == 499) qdm(n - 1) = inf;
      if (k % 1000 == 249) qm(n - 1) = T(1e6);
      if (k % 1000 == 749) qdm(0) = T(1e5);
      const gpiftc::ControlOutput<T, N>* out;
      if (with_nominal_table) {
        V q_n = x.q, tau_n = x.q;
        for (int i = 0; i < n; ++i) {
          q_n(i) = T(qn[size_t(k * n + i)]);
          tau_n(i) = T(taun[size_t(k * n + i)]);
        }
        out = &ctl.step_with_nominal(qm, qdm, r, q_n, tau_n);
      } else {
        out = &ctl.step(qm, qdm, r);
      }
      if (!gpiftc::all_finite(out->tau_applied)) ++res.non_finite_outputs;
      if (out->status & gpiftc::step_non_finite_input) ++res.flagged;
      if (out->status & gpiftc::step_implausible_measurement) ++res.implausible;
      const T t = T(double(k) * 1e-4);
      gpiftc::integrate_step(Integrator::rk4, plant, x, V(out->tau_applied + fault.value(t)), T(1e-4));
      ++res.steps;
    } catch (...) {
      ++res.throws;
    }
  }
  region.end(res.news, res.eigen);
  return res;
}

template <class Model, class Inner>
void check_no_alloc(const Model& model, const Inner& inner,
                    const gpiftc::FtcGains<typename Model::Scalar, Model::dof>& gains,
                    const gpiftc::Saturation<typename Model::Scalar, Model::dof>& sat, const char* name,
                    Integrator nominal = Integrator::rk4) {
  constexpr int N = Model::dof;
  const int n = model.size();
  const auto ref = n == 1   ? scenarios::paper_reference(10000, 1e-4)
                   : n == 2 ? scenarios::arm_reference(10000, 1e-4)
                            : scenarios::chain_reference(n, 10000, 1e-4);
  gpiftc::FtcController<Model, Inner> ctl(model, inner, gains, sat, 1e-4, nominal);
  std::vector<double> qn, taun;
  gpiftc::Scenario<typename Model::Scalar, N> sc;
  sc.steps = 10000;
  sc.nominal_integrator =
      nominal == Integrator::rk4 ? gpiftc::NominalIntegrator::rk4 : gpiftc::NominalIntegrator::semi_implicit_euler;
  sc.q0 = scenarios::reference_row<typename Model::Scalar, N>(ref, 0).q;
  sc.dq0 = scenarios::reference_row<typename Model::Scalar, N>(ref, 0).dq;
  gpiftc::run_nominal(model, inner, sat, sc, ref.table(), qn, taun);
  for (bool table : {false, true}) {
    const LoopResult r = run_loop(ctl, model, ref, table, qn, taun);
    std::printf(
        "  %-40s %s: %lld steps, operator new x%lld, Eigen heap x%lld, throws %lld, NaN/inf ticks %lld, "
        "implausible ticks %lld\n",
        name, table ? "step_with_nominal" : "step             ", r.steps, r.news, r.eigen, r.throws, r.flagged,
        r.implausible);
    CHECK(r.steps == 10000);
    CHECK(r.news == 0);
    CHECK(r.eigen == 0);
    CHECK(r.throws == 0);
    CHECK(r.non_finite_outputs == 0);
    CHECK(r.flagged == 20);
    CHECK(r.implausible == 20);
  }
}

/// The blocks of simulate() around the controller (FaultyPlant::measure and advance, with every
/// fault, a parameter fault switching the model, and seeded noise; Definition1Monitor::observe and
/// proceed) allocate nothing per tick either.
template <class Model>
void check_loop_blocks_no_alloc(int parameter_index, const char* name) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  using V = Vec<T, N>;
  gpiftc::PlantFaults<T, N> f;
  f.actuator.shape = gpiftc::FaultShape::sinusoid;
  f.actuator.magnitude = V::Constant(T(0.2));
  f.actuator.onset = T(0.3);
  f.sensor.bias = V::Constant(T(0.01));
  f.sensor.drift = V::Constant(T(0.02));
  f.sensor.onset = T(0.4);
  f.parameter.index = parameter_index;
  f.parameter.delta = T(0.05);
  f.parameter.onset = T(0.5);
  f.disturbance.amplitude = V::Constant(T(0.05));
  f.noise_std = V::Constant(T(1e-3));
  f.seed = 7;
  gpiftc::FaultyPlant<Model> plant(Model(), f, 1e-4);
  plant.reset(V::Constant(T(0.1)), V::Zero());
  gpiftc::Definition1Monitor<T, N> monitor(2.0, V::Constant(T(0.5)), 1e4, false, 10000, f.onset());
  gpiftc::ControlOutput<T, N> u;
  long long news = 0, eigen = 0, throws = 0, non_finite = 0, stops = 0;
  Region region;
  region.begin();
  for (long long k = 0; k < 10000; ++k) {
    try {
      const double t = double(k) * 1e-4;
      const auto& m = plant.measure(t);
      u.tau_commanded = V(-T(2) * m.q - T(0.5) * m.dq);
      u.tau_applied = u.tau_commanded;
      monitor.observe(t, plant.state().q, V::Zero(), u);
      if (!gpiftc::all_finite(plant.advance(t, u.tau_applied))) ++non_finite;
      if (!monitor.proceed(k, t + 1e-4, plant.state())) ++stops;
    } catch (...) {
      ++throws;
    }
  }
  region.end(news, eigen);
  std::printf("  %-40s 10000 ticks, operator new x%lld, Eigen heap x%lld, throws %lld\n", name, news, eigen, throws);
  CHECK(news == 0);
  CHECK(eigen == 0);
  CHECK(throws == 0);
  CHECK(non_finite == 0 && stops == 0);
  CHECK(gpiftc::all_finite(plant.state().q));
  CHECK(monitor.summary(gpiftc::FaultDetector<T, N>()).steps_run == 10000);
}

/// simulate() without a trace allocates nothing at all: the faulty plant, the monitor and the
/// controller's tick are fixed-size, and so is its set-up.
void check_simulate_no_alloc() {
  using M = Pendulum<double>;
  const M p;
  const gpiftc::PdPlus<M> pd(p, gpiftc::PdPlusGains<double, 1>());
  gpiftc::FtcController<M, gpiftc::PdPlus<M>> ctl(p, pd, gpiftc::FtcGains<double, 1>(),
                                                  gpiftc::Saturation<double, 1>(Vec<double, 1>::Constant(4.48)), 1e-4);
  const auto ref = scenarios::paper_reference(5000, 1e-4);
  gpiftc::Scenario<double, 1> sc;
  sc.steps = 5000;
  sc.actuator_fault.shape = gpiftc::FaultShape::step;
  sc.actuator_fault.magnitude(0) = 0.5;
  sc.actuator_fault.onset = 0.2;
  sc.parameter_fault.index = 2;
  sc.parameter_fault.delta = 0.1;
  sc.parameter_fault.onset = 0.3;
  sc.noise_std(0) = 1e-4;
  sc.seed = 3;
  long long news = 0, eigen = 0;
  Region region;
  region.begin();
  const gpiftc::Summary s = gpiftc::simulate(ctl, p, sc, ref.table());
  region.end(news, eigen);
  std::printf("  %-40s %lld steps, operator new x%lld, Eigen heap x%lld\n", "simulate(), no trace", s.steps_run, news,
              eigen);
  CHECK(s.steps_run == 5000);
  CHECK(news == 0);
  CHECK(eigen == 0);
}

}  // namespace

TEST_CASE("test_traps_work()") { test_traps_work(); }

TEST_CASE("check_no_alloc: pendulum double (PD+, GPI, GPI applied + torque + prefilter)") {
  using M = Pendulum<double>;
  const M p;
  const gpiftc::Saturation<double, 1> sat(Vec<double, 1>::Constant(4.48));
  gpiftc::FtcGains<double, 1> alt;
  alt.injection = gpiftc::Injection::torque;
  alt.observer_input = gpiftc::FtcObserverInput::applied_torque;
  alt.discretization = gpiftc::Discretization::euler;
  alt.prefilter.order = 2;
  alt.prefilter.cutoff = 300.0;
  gpiftc::GpiControllerGains<double, 1> gg;
  gg.observer_input = gpiftc::ObserverInput::applied;
  check_no_alloc(p, gpiftc::PdPlus<M>(p, gpiftc::PdPlusGains<double, 1>()), gpiftc::FtcGains<double, 1>(), sat,
                 "pendulum double, PD+ inner");
  check_no_alloc(p, gpiftc::GpiController<M>(p, gpiftc::GpiControllerGains<double, 1>(), 1e-4),
                 gpiftc::FtcGains<double, 1>(), sat, "pendulum double, GPI inner");
  check_no_alloc(p, gpiftc::GpiController<M>(p, gg, 1e-4), alt, sat, "pendulum double, GPI appl., torque, prefilt.");
}

TEST_CASE("check_no_alloc: arm double (PD+, GPI)") {
  using M = PlanarArm<double>;
  const M a;
  gpiftc::GpiControllerGains<double, 2> gg;
  gg.zeta = Vec<double, 2>(2, 2), gg.omega_n = Vec<double, 2>(20, 20);
  check_no_alloc(a, gpiftc::PdPlus<M>(a, gpiftc::PdPlusGains<double, 2>()), gpiftc::FtcGains<double, 2>(),
                 gpiftc::Saturation<double, 2>(), "arm double, PD+ inner");
  check_no_alloc(a, gpiftc::GpiController<M>(a, gg, 1e-4), gpiftc::FtcGains<double, 2>(),
                 gpiftc::Saturation<double, 2>(Vec<double, 2>(50, 15)), "arm double, GPI inner");
}

TEST_CASE("check_no_alloc: a runtime-sized model (DynamicChain, 7 links: PD+, GPI)") {
  using M = gpiftc::DynamicChain<double>;
  using V = Vec<double, Eigen::Dynamic>;
  const int n = 7;
  const M chain(n);
  gpiftc::PdPlusGains<double, Eigen::Dynamic> pd;
  pd.kp = V::Constant(n, 100.0), pd.kv = V::Constant(n, 50.0);
  gpiftc::GpiControllerGains<double, Eigen::Dynamic> gg;
  gg.zeta = V::Constant(n, 2.0), gg.omega_n = V::Constant(n, 20.0);
  gg.observer = gpiftc::ObserverGains<Eigen::Dynamic>::paper(n);
  gpiftc::FtcGains<double, Eigen::Dynamic> ftc;
  ftc.zeta = V::Constant(n, 10.0), ftc.omega_n = V::Constant(n, 60.0), ftc.threshold = V::Constant(n, 1.0);
  ftc.observer = gpiftc::ObserverGains<Eigen::Dynamic>::paper(n);
  const gpiftc::Saturation<double, Eigen::Dynamic> sat(n);
  check_no_alloc(chain, gpiftc::PdPlus<M>(chain, pd), ftc, sat, "dynamic chain (7), PD+ inner");
  check_no_alloc(chain, gpiftc::GpiController<M>(chain, gg, 1e-4), ftc, sat, "dynamic chain (7), GPI inner");
  check_no_alloc(chain, gpiftc::PdPlus<M>(chain, pd), ftc, sat, "dynamic chain (7), PD+, nominal SIE",
                 Integrator::semi_implicit_euler);
}

TEST_CASE("check_no_alloc: pendulum float (PD+)") {
  using M = Pendulum<float>;
  const M p;
  check_no_alloc(p, gpiftc::PdPlus<M>(p, gpiftc::PdPlusGains<float, 1>()), gpiftc::FtcGains<float, 1>(),
                 gpiftc::Saturation<float, 1>(Vec<float, 1>::Constant(4.48f)), "pendulum float, PD+ inner");
}

TEST_CASE("check_no_alloc: computed torque (pendulum double and float, arm double)") {
  using gpiftc::ComputedTorque;
  using gpiftc::ComputedTorqueGains;
  const Pendulum<double> p;
  ComputedTorqueGains<double, 1> friction;
  friction.compensate_friction = true;
  check_no_alloc(p, ComputedTorque<Pendulum<double>>(p, friction), gpiftc::FtcGains<double, 1>(),
                 gpiftc::Saturation<double, 1>(Vec<double, 1>::Constant(4.48)), "pendulum double, CT inner");
  const Pendulum<float> pf;
  check_no_alloc(pf, ComputedTorque<Pendulum<float>>(pf, ComputedTorqueGains<float, 1>()), gpiftc::FtcGains<float, 1>(),
                 gpiftc::Saturation<float, 1>(Vec<float, 1>::Constant(4.48f)), "pendulum float, CT inner");
  const PlanarArm<double> a;
  check_no_alloc(a, ComputedTorque<PlanarArm<double>>(a, ComputedTorqueGains<double, 2>()),
                 gpiftc::FtcGains<double, 2>(), gpiftc::Saturation<double, 2>(), "arm double, CT inner");
}

TEST_CASE("check_loop_blocks_no_alloc<Pendulum<double>>(2, \"plant + monitor: pendulum double\")") {
  check_loop_blocks_no_alloc<Pendulum<double>>(2, "plant + monitor: pendulum double");
}

TEST_CASE("check_loop_blocks_no_alloc<PlanarArm<double>>(1, \"plant + monitor: arm double\")") {
  check_loop_blocks_no_alloc<PlanarArm<double>>(1, "plant + monitor: arm double");
}

TEST_CASE("check_loop_blocks_no_alloc<Pendulum<float>>(2, \"plant + monitor: pendulum float\")") {
  check_loop_blocks_no_alloc<Pendulum<float>>(2, "plant + monitor: pendulum float");
}

TEST_CASE("check_simulate_no_alloc()") { check_simulate_no_alloc(); }
