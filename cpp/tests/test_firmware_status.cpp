// The bare-metal build of the kernel on the host: GPIFTC_NO_VSNPRINTF (a block's message is the
// name of its field, core.hpp) and -fno-exceptions (CMakeLists.txt), as bench/arm_size.py and the
// C API build it for a Cortex-M. Construction there keeps every check: the first failure is kept,
// later ones are ignored, and the observer built from host matrices holds them bit for bit (fixed
// and runtime joint counts); a new controller is at rest as reset(0, 0) leaves it. Also the layout
// the C API's one-piece parameter copy relies on, and the C API's refusals: the block's code and
// the field's name.
#include "check.hpp"

#include <gpiftc/gpiftc.hpp>

#include <cstring>
#include <string>

// The C API as firmware builds it (c_api.cpp over the headers above, in this build's mode), with
// the generated header of examples/firmware_mcu.
#include "../../examples/firmware_mcu/gains.h"
#include "../src/c_api.cpp"

#if !defined(GPIFTC_NO_VSNPRINTF) || GPIFTC_HAS_EXCEPTIONS
#error "this test must be compiled with -DGPIFTC_NO_VSNPRINTF and -fno-exceptions"
#endif

namespace {

using namespace gpiftc;

template <class A, class B>
bool same_bits(const A& a, const B& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(*a.data()) * size_t(a.size())) == 0;
}

/// Every matrix of b's observer and prefilter equals a's, bit for bit (b built from a's discretization()).
template <class C>
void check_same_matrices(const C& a, const C& b) {
  const auto &da = a.law().observer().discrete(), &db = b.law().observer().discrete();
  for (int i = 0; i < a.law().observer().channels(); ++i) CHECK(same_bits(da.phi[i], db.phi[i]));
  CHECK(same_bits(da.gamma_u, db.gamma_u));
  CHECK(same_bits(da.gamma_y, db.gamma_y));
  CHECK(same_bits(a.prefilter().discrete().phi, b.prefilter().discrete().phi));
  CHECK(same_bits(a.prefilter().discrete().gamma, b.prefilter().discrete().gamma));
}

TEST_CASE("the first failure's template is kept, later failures are ignored") {
  ConfigStatus s;
  CHECK(s.ok);
  CHECK(std::strcmp(s.message, "") == 0);
  const char* first = "pd_plus.kp[%d] must be positive and finite, got %g";
  s.fail(first, 0, -1.0);
  s.fail("pd_plus.kv[%d] must be positive and finite, got %g", 0, -2.0);
  CHECK(!s.ok);
  CHECK(s.message == first);
}

/// The firmware controller's blocks: the float pendulum, PD+ and a 4.48 N m saturation.
struct PendulumBlocks {
  using Model = Pendulum<float>;
  using Controller = FtcController<Model, PdPlus<Model>, 3>;
  const Model model;
  const PdPlus<Model> pd{model, PdPlusGains<float, 1>()};
  const Saturation<float, 1> sat{Vec<float, 1>::Constant(4.48f)};
};

TEST_CASE("each block's refusal is the name of its field, without the prose") {
  const PendulumBlocks b;
  using Controller = PendulumBlocks::Controller;
  FtcGains<float, 1, 3> g;
  g.zeta(0) = -1.0f;
  const Controller bad_zeta(b.model, b.pd, g, b.sat, 1e-4);
  CHECK(!bad_zeta.is_valid());
  CHECK(std::strcmp(bad_zeta.law().status().message, "zeta") == 0);

  FtcGains<float, 1, 3> ok;
  const Controller host(b.model, b.pd, ok, b.sat, 1e-4);
  CHECK(host.is_valid());
  FtcDiscretization<float, 1, 3> d = host.discretization();
  d.observer.phi[0](2, 3) = std::numeric_limits<float>::quiet_NaN();
  const Controller not_finite(b.model, b.pd, ok, d, b.sat, 1e-4);
  CHECK(!not_finite.is_valid());
  CHECK(std::strcmp(not_finite.law().observer().status().message, "observer matrices") == 0);
  CHECK(not_finite.law().status().message == not_finite.law().observer().status().message);  // the law passes it on

  FtcGains<float, 1, 3> bad_threshold;
  bad_threshold.threshold(0) = 0.0f;
  const Controller no_threshold(b.model, b.pd, bad_threshold, host.discretization(), b.sat, 1e-4);
  CHECK(!no_threshold.is_valid());
  CHECK(std::strcmp(no_threshold.detector().status().message, "detector.threshold") == 0);

  Pendulum<float>::Parameters p;
  p.J = -1.0f;
  CHECK(std::strcmp(Pendulum<float>(p).status().message, "J") == 0);  // a parameter named at run time
}

TEST_CASE("a controller built from host matrices holds them bit for bit and starts at rest") {
  const PendulumBlocks b;
  using Controller = PendulumBlocks::Controller;
  FtcGains<float, 1, 3> g;
  g.prefilter.order = 2;
  g.prefilter.cutoff = 300.0;
  const Controller host(b.model, b.pd, g, b.sat, 1e-4);
  const Controller target(b.model, b.pd, g, host.discretization(), b.sat, 1e-4);
  CHECK(host.is_valid());
  CHECK(target.is_valid());
  CHECK(target.reset_status().ok);
  check_same_matrices(host, target);
  CHECK(target.law().observer().state().isZero());
  CHECK(target.time() == 0.0);
}

TEST_CASE("the same for a runtime joint count") {
  using Model = DynamicChain<double>;
  constexpr int n = 3;
  using V = Vec<double, Eigen::Dynamic>;
  const Model model(n);
  PdPlusGains<double, Eigen::Dynamic> pg;
  pg.kp = V::Constant(n, 100.0), pg.kv = V::Constant(n, 50.0);
  const PdPlus<Model> pd(model, pg);
  const Saturation<double, Eigen::Dynamic> sat(V::Constant(n, 5.0));
  FtcGains<double, Eigen::Dynamic> g;
  g.zeta = V::Constant(n, 10.0), g.omega_n = V::Constant(n, 60.0), g.threshold = V::Constant(n, 1.0);
  g.observer = ObserverGains<Eigen::Dynamic>::paper(n);
  const FtcController<Model, PdPlus<Model>> host(model, pd, g, sat, 1e-4);
  const FtcController<Model, PdPlus<Model>> target(model, pd, g, host.discretization(), sat, 1e-4);
  CHECK(host.is_valid());
  CHECK(target.is_valid());
  CHECK(target.law().observer().discrete().gamma_u.cols() == n);
  check_same_matrices(host, target);
}

/// The C API copies config.model over a model's Parameters in one piece (c_api_impl.hpp,
/// model_parameters): the struct is its num_parameters scalars in the order of parameter_field().
template <class Model>
void check_parameter_layout() {
  typename Model::Parameters p;
  auto* first = reinterpret_cast<typename Model::Scalar*>(&p);
  CHECK(sizeof p == Model::num_parameters * sizeof(typename Model::Scalar));
  for (int i = 0; i < Model::num_parameters; ++i) CHECK(Model::parameter_field(p, i) == first + i);
}

TEST_CASE("the models' parameters are their scalars in the order of parameter_name()") {
  check_parameter_layout<Pendulum<float>>();
  check_parameter_layout<Pendulum<double>>();
  check_parameter_layout<PlanarArm<float>>();
  check_parameter_layout<PlanarArm<double>>();
}

/// One invalid field of the generated config: init_discrete refuses it with this code and this message.
struct Refusal {
  void (*spoil)(gpiftc_pendulum_f32_config&);
  int code;
  const char* field;
};

TEST_CASE("the C API refuses every invalid config with the block's code and the field's name") {
  const Refusal refusals[] = {
      {[](gpiftc_pendulum_f32_config& c) { c.model[4] = -1.0f; }, GPIFTC_ERROR_MODEL, "J"},
      {[](gpiftc_pendulum_f32_config& c) { c.model[0] = 1e30f; }, GPIFTC_ERROR_MODEL,
       "pendulum: the parameters overflow the inertia"},
      {[](gpiftc_pendulum_f32_config& c) { c.kp[0] = 0.0f; }, GPIFTC_ERROR_PD_PLUS, "pd_plus.kp"},
      {[](gpiftc_pendulum_f32_config& c) { c.kv[0] = NAN; }, GPIFTC_ERROR_PD_PLUS, "pd_plus.kv"},
      {[](gpiftc_pendulum_f32_config& c) { c.tau_max[0] = -1.0f; }, GPIFTC_ERROR_SATURATION, "saturation.tau_max"},
      {[](gpiftc_pendulum_f32_config& c) { c.zeta[0] = 0.0f; }, GPIFTC_ERROR_FTC, "zeta"},
      {[](gpiftc_pendulum_f32_config& c) { c.omega_n[0] = INFINITY; }, GPIFTC_ERROR_FTC, "omega_n"},
      {[](gpiftc_pendulum_f32_config& c) { c.order = 4; }, GPIFTC_ERROR_FTC, "observer.order"},
      {[](gpiftc_pendulum_f32_config& c) { c.dt = c.matrices_dt = -1e-4; }, GPIFTC_ERROR_FTC, "observer.dt"},
      {[](gpiftc_pendulum_f32_config& c) { c.dt = 2e-4; }, GPIFTC_ERROR_FTC, "observer: the precomputed matrices"},
      {[](gpiftc_pendulum_f32_config& c) { c.phi[0][1][1] = NAN; }, GPIFTC_ERROR_FTC, "observer matrices"},
      {[](gpiftc_pendulum_f32_config& c) { c.gamma_u[0][4] = INFINITY; }, GPIFTC_ERROR_FTC, "observer matrices"},
      {[](gpiftc_pendulum_f32_config& c) { c.threshold[0] = 0.0f; }, GPIFTC_ERROR_DETECTOR, "detector.threshold"},
      {[](gpiftc_pendulum_f32_config& c) { c.prefilter_order = 3; }, GPIFTC_ERROR_PREFILTER, "prefilter.order"},
      {[](gpiftc_pendulum_f32_config& c) { c.prefilter_order = 2, c.prefilter_phi[1][0] = NAN; },
       GPIFTC_ERROR_PREFILTER, "prefilter matrices"},
      {[](gpiftc_pendulum_f32_config& c) { c.integrator = 2; }, GPIFTC_ERROR_ARGUMENT, "integrator"},
      {[](gpiftc_pendulum_f32_config& c) { c.injection = -1; }, GPIFTC_ERROR_ARGUMENT, "injection"},
      {[](gpiftc_pendulum_f32_config& c) { c.observer_input = 2; }, GPIFTC_ERROR_ARGUMENT, "observer_input"},
      {[](gpiftc_pendulum_f32_config& c) { c.detection = 2; }, GPIFTC_ERROR_ARGUMENT, "detection"},
      {[](gpiftc_pendulum_f32_config& c) { c.discretization = 2; }, GPIFTC_ERROR_ARGUMENT, "discretization"},
  };
  static gpiftc_pendulum_f32 c;
  CHECK(gpiftc_pendulum_f32_init_discrete(&c, &gpiftc_config) == GPIFTC_OK);
  CHECK(std::strcmp(gpiftc_pendulum_f32_message(&c), "") == 0);
  for (const Refusal& r : refusals) {
    gpiftc_pendulum_f32_config cfg = gpiftc_config;
    r.spoil(cfg);
    DOCTEST_INFO(std::string(r.field));
    CHECK(gpiftc_pendulum_f32_init_discrete(&c, &cfg) == r.code);
    CHECK(std::strcmp(gpiftc_pendulum_f32_message(&c), r.field) == 0);
    float q = 0.1f, tau = 1.0f;
    CHECK(gpiftc_pendulum_f32_step(&c, &q, &q, &q, &q, &q, &tau) == GPIFTC_STEP_INVALID_CONTROLLER);
    CHECK(tau == 0.0f);
  }
  CHECK(gpiftc_pendulum_f32_init_discrete(&c, nullptr) == GPIFTC_ERROR_ARGUMENT);
  CHECK(std::strcmp(gpiftc_pendulum_f32_message(&c), "config must not be NULL") == 0);
}

/// Ticks a and b alike (a NaN sample first, so that a held torque shows too) and checks that their
/// torques and estimates agree bit for bit.
template <class C>
void check_same_run(C& a, C& b, int n) {
  using V = typename C::VecN;
  typename C::Ref ref;
  ref.q = V::Constant(n, 0.3), ref.dq = V::Zero(n), ref.ddq = V::Zero(n);
  for (int k = 0; k < 200; ++k) {
    const V q = V::Constant(n, k == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.001 * k), dq = V::Zero(n);
    const auto oa = a.step(q, dq, ref);
    const auto ob = b.step(q, dq, ref);
    CHECK(same_bits(oa.tau_applied, ob.tau_applied));
    CHECK(same_bits(oa.zhat1, ob.zhat1));
    CHECK(oa.status == ob.status);
  }
}

TEST_CASE("a new controller is at rest at zero, as reset(0, 0) leaves it, around an inner controller that has run") {
  using Model = Pendulum<double>;
  using Inner = GpiController<Model, 3>;
  const Model model;
  GpiControllerGains<double, 1, 3> ig;
  ig.zeta(0) = 1.0, ig.omega_n(0) = 20.0;
  Inner inner(model, ig, 1e-3);
  Reference<double, 1> r;
  r.q(0) = 1.0;
  for (int k = 0; k < 50; ++k) inner.update(inner.output(Vec<double, 1>::Zero(), Vec<double, 1>::Zero(), r));
  CHECK(!inner.observer().state().isZero());  // the caller's inner controller has run
  using Controller = FtcController<Model, Inner, 3>;
  const Saturation<double, 1> sat(Vec<double, 1>::Constant(4.48));
  FtcGains<double, 1, 3> g;
  g.prefilter.order = 2;
  Controller fresh(model, inner, g, sat, 1e-3), reset(model, inner, g, sat, 1e-3);
  CHECK(reset.reset(Vec<double, 1>::Zero(), Vec<double, 1>::Zero()));
  check_same_run(fresh, reset, 1);

  using Chain = DynamicChain<double>;  // a runtime size: the held values and the prefilter sized at construction
  constexpr int n = 2;
  using V = Vec<double, Eigen::Dynamic>;
  const Chain chain(n);
  PdPlusGains<double, Eigen::Dynamic> pg;
  pg.kp = V::Constant(n, 100.0), pg.kv = V::Constant(n, 50.0);
  FtcGains<double, Eigen::Dynamic> cg;
  cg.zeta = V::Constant(n, 10.0), cg.omega_n = V::Constant(n, 60.0), cg.threshold = V::Constant(n, 1.0);
  cg.observer = ObserverGains<Eigen::Dynamic>::paper(n);
  cg.prefilter.order = 1;
  using ChainController = FtcController<Chain, PdPlus<Chain>>;
  const PdPlus<Chain> pd(chain, pg);
  const Saturation<double, Eigen::Dynamic> csat(V::Constant(n, 5.0));
  ChainController cfresh(chain, pd, cg, csat, 1e-3), creset(chain, pd, cg, csat, 1e-3);
  CHECK(creset.reset(V::Zero(n), V::Zero(n)));
  check_same_run(cfresh, creset, n);
}

}  // namespace
