// A URDF robot (UrdfModel: Pinocchio's CRBA, RNEA, Cholesky behind the kernel's model interface) in the
// real-time loop allocates nothing: FtcController::step() around PD+ (its model terms by the
// bilinear RNEA, UrdfModel::feedforward), GPI and computed torque (its nominal model on RK4 and on
// semi-implicit Euler), the plant's RK4 step, and coriolis(), feedforward() and forward_dynamics() called alone, on a
// 7-joint robot with a continuous joint (nq ≠ nv). Built where Pinocchio is found (GPIFTC_WITH_PINOCCHIO).
//
// The trap is malloc itself, interposed in this executable: every heap allocation of the process
// (operator new, Eigen's aligned_malloc, and Pinocchio's precompiled library code alike) goes
// through it, so nothing can allocate unseen.
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

extern "C" {
void* __libc_malloc(std::size_t) noexcept;
void* __libc_calloc(std::size_t, std::size_t) noexcept;
void* __libc_realloc(void*, std::size_t) noexcept;
void* __libc_memalign(std::size_t, std::size_t) noexcept;
}

namespace trap {
bool active = false;
long long allocations = 0;
}  // namespace trap

extern "C" {
void* malloc(std::size_t n) noexcept {
  if (trap::active) ++trap::allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  if (trap::active) ++trap::allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  if (trap::active) ++trap::allocations;
  return __libc_realloc(p, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  if (trap::active) ++trap::allocations;
  *out = __libc_memalign(alignment, n);
  return *out ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  if (trap::active) ++trap::allocations;
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  if (trap::active) ++trap::allocations;
  return __libc_memalign(alignment, n);
}
}

#include "check.hpp"

#include <gpiftc/gpiftc.hpp>
#include <gpiftc/robots/urdf_model.hpp>

#include "seven_link_urdf.hpp"

namespace {

using namespace gpiftc;
constexpr int D = Eigen::Dynamic;
using V = Vec<double, D>;

UrdfModel robot() {
  const std::string path = "gpiftc_test_seven_link.urdf";
  std::ofstream(path) << seven_link_urdf();
  return UrdfModel(std::make_shared<const UrdfRobot>(load_urdf(path)));
}

template <class Inner>
long long allocations_in_loop(const UrdfModel& model, const Inner& inner, const char* name,
                              Integrator nominal = Integrator::rk4) {
  const int n = model.size();
  FtcGains<double, D> g;
  g.zeta = V::Constant(n, 10.0), g.omega_n = V::Constant(n, 60.0), g.threshold = V::Constant(n, 1.0);
  g.observer = ObserverGains<D>::paper(n);
  FtcController<UrdfModel, Inner> ctl(model, inner, g, Saturation<double, D>(V::Constant(n, 50.0)), 1e-4, nominal);
  const UrdfModel plant = model;
  MechanicalState<double, D> x;
  x.q = V::Constant(n, 0.2), x.dq = V::Zero(n);
  ctl.reset(x.q, x.dq);
  Reference<double, D> r{x.q, V::Zero(n), V::Zero(n)};
  V fault = V::Zero(n);
  fault(3) = 2.0;
  long long steps = 0;
  trap::allocations = 0;
  trap::active = true;
  for (long long k = 0; k < 2000; ++k) {
    r.q(0) = 0.2 + 0.1 * std::sin(1e-3 * double(k));
    const auto& out = ctl.step(x.q, x.dq, r);
    integrate_step(Integrator::rk4, plant, x, V(out.tau_applied + fault), 1e-4);
    ++steps;
  }
  trap::active = false;
  std::printf("  %-28s %lld steps, heap allocations x%lld, max |q| %.4f\n", name, steps, trap::allocations,
              x.q.cwiseAbs().maxCoeff());
  CHECK(all_finite(x.q));
  return trap::allocations;
}

TEST_CASE("the trap counts an allocation") {
  trap::allocations = 0;
  trap::active = true;
  void* volatile p = std::malloc(64);
  trap::active = false;
  std::free(p);
  CHECK(trap::allocations == 1);
}

TEST_CASE("a URDF robot's loop allocates nothing (PD+, GPI, computed torque)") {
  const UrdfModel model = robot();
  const int n = model.size();
  CHECK(n == 7 && model.pinocchio_model().nq == 8);  // the continuous joint: (cos, sin)
  PdPlusGains<double, D> pd;
  pd.kp = V::Constant(n, 100.0), pd.kv = V::Constant(n, 50.0);
  CHECK(allocations_in_loop(model, PdPlus<UrdfModel>(model, pd), "urdf (7), PD+ inner") == 0);
  GpiControllerGains<double, D> gg;
  gg.zeta = V::Constant(n, 2.0), gg.omega_n = V::Constant(n, 20.0), gg.observer = ObserverGains<D>::paper(n);
  CHECK(allocations_in_loop(model, GpiController<UrdfModel>(model, gg, 1e-4), "urdf (7), GPI inner") == 0);
  ComputedTorqueGains<double, D> ct;
  ct.kp = V::Constant(n, 400.0), ct.kv = V::Constant(n, 40.0);
  CHECK(allocations_in_loop(model, ComputedTorque<UrdfModel>(model, ct), "urdf (7), computed torque") == 0);
}

TEST_CASE("a URDF robot's coriolis(), feedforward() (the bilinear RNEA) and forward_dynamics() allocate nothing") {
  const UrdfModel model = robot();
  const int n = model.size();
  V q = V::Constant(n, 0.3), dq = V::LinSpaced(n, -1.0, 1.0), v = V::LinSpaced(n, 0.5, -0.7), a = V::Constant(n, 2.0);
  double sum = 0;
  trap::allocations = 0;
  trap::active = true;
  for (int k = 0; k < 100; ++k) {
    q(2) = 0.01 * k;
    sum += model.coriolis(q, dq, v)(0) + model.feedforward(q, dq, v, a)(0) + model.forward_dynamics(q, dq, a)(0);
  }
  trap::active = false;
  CHECK(std::isfinite(sum));
  CHECK(trap::allocations == 0);
}

TEST_CASE("a URDF robot's loop with its nominal model on semi-implicit Euler allocates nothing") {
  const UrdfModel model = robot();
  const int n = model.size();
  const Integrator sie = Integrator::semi_implicit_euler;
  PdPlusGains<double, D> pd;
  pd.kp = V::Constant(n, 100.0), pd.kv = V::Constant(n, 50.0);
  CHECK(allocations_in_loop(model, PdPlus<UrdfModel>(model, pd), "urdf (7), PD+, nominal SIE", sie) == 0);
  GpiControllerGains<double, D> gg;
  gg.zeta = V::Constant(n, 2.0), gg.omega_n = V::Constant(n, 20.0), gg.observer = ObserverGains<D>::paper(n);
  CHECK(allocations_in_loop(model, GpiController<UrdfModel>(model, gg, 1e-4), "urdf (7), GPI, nominal SIE", sie) == 0);
  ComputedTorqueGains<double, D> ct;
  ct.kp = V::Constant(n, 400.0), ct.kv = V::Constant(n, 40.0);
  CHECK(allocations_in_loop(model, ComputedTorque<UrdfModel>(model, ct), "urdf (7), CT, nominal SIE", sie) == 0);
}

}  // namespace
