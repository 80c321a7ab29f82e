// The -fno-exceptions build (core.hpp: "with -fno-exceptions the caller keeps the status, every
// block has is_valid() and status()"): invalid parameters are reported, never acted upon, and a
// controller built from them says so at every tick (StepStatus::step_invalid_controller) instead of
// computing with an undesigned observer. Compiled with -fno-exceptions (CMakeLists.txt).
#include "check.hpp"

#include <gpiftc/gpiftc.hpp>

#if GPIFTC_HAS_EXCEPTIONS
#error "this test must be compiled with -fno-exceptions"
#endif

namespace {

using gpiftc::Pendulum;
using gpiftc::Vec;

void test_blocks_report() {
  gpiftc::PendulumParameters<double> p;
  p.N = 0;
  const Pendulum<double> bad(p);
  CHECK(!bad.is_valid());
  CHECK_CONTAINS(bad.status().message, "pendulum.N");

  gpiftc::PlanarArmParameters<double> a;
  a.g = std::numeric_limits<double>::quiet_NaN();
  const gpiftc::PlanarArm<double> bad_arm(a);
  CHECK(!bad_arm.is_valid());
  CHECK_CONTAINS(bad_arm.status().message, "planar_arm.g");

  const Pendulum<double> model;
  gpiftc::PdPlusGains<double, 1> pg;
  pg.kp(0) = -1;
  const gpiftc::PdPlus<Pendulum<double>> pd(model, pg);
  CHECK(!pd.is_valid());
  CHECK_CONTAINS(pd.status().message, "pd_plus.kp[0]");

  gpiftc::GpiControllerGains<double, 1> gg;
  gg.observer.order = 9;
  const gpiftc::GpiController<Pendulum<double>> gpi(model, gg, 1e-4);
  CHECK(!gpi.is_valid());
  CHECK_CONTAINS(gpi.status().message, "gpi_controller.observer.order");

  const gpiftc::Saturation<double, 1> sat(Vec<double, 1>::Constant(-1.0));
  CHECK(!sat.is_valid());
  CHECK_CONTAINS(sat.status().message, "saturation.tau_max[0]");

  // An invalid observer design is not "discretely stable": it has no discretization at all.
  gpiftc::ObserverGains<1> og = gpiftc::ObserverGains<1>::paper();
  const gpiftc::GpiObserver<double, 1> obs(og, -1.0);
  CHECK(!obs.is_valid());
  CHECK_CONTAINS(obs.status().message, "observer.dt");
  CHECK(!obs.discrete_stable());
}

/// An FtcController built from an invalid design must not run it: every tick holds a finite
/// (zero) torque and reports step_invalid_controller (core.hpp, StepStatus).
void test_invalid_controller_does_not_run() {
  using Model = Pendulum<double>;
  using Inner = gpiftc::PdPlus<Model>;
  const Model model;
  const Inner pd(model, gpiftc::PdPlusGains<double, 1>());
  gpiftc::FtcGains<double, 1> g;
  g.observer.coeffs(4, 0) = -g.observer.coeffs(4, 0);  // not Hurwitz
  gpiftc::FtcController<Model, Inner> ctl(model, pd, g, gpiftc::Saturation<double, 1>(Vec<double, 1>::Constant(4.48)),
                                          1e-4);
  CHECK(!ctl.law().is_valid());
  CHECK_CONTAINS(ctl.law().status().message, "ftc.observer gains");
  gpiftc::Reference<double, 1> r;
  r.q(0) = 0.5;
  int flagged = 0, finite = 0;
  for (int k = 0; k < 1000; ++k) {
    const auto& o = ctl.step(Vec<double, 1>::Constant(0.4), Vec<double, 1>::Zero(), r);
    if (k == 0 || k == 999)
      std::printf("  invalid FTC design, tick %d: tau_applied = %g, status = %u\n", k, o.tau_applied(0), o.status);
    flagged += (o.status & gpiftc::step_invalid_controller) != 0;
    finite += gpiftc::all_finite(o.tau_applied) && o.tau_applied(0) == 0.0;
  }
  std::printf("  invalid FTC design: %d/1000 ticks flagged step_invalid_controller, %d held a zero torque\n", flagged,
              finite);
  CHECK(flagged == 1000);
  CHECK(finite == 1000);

  // The same for an invalid inner controller.
  gpiftc::PdPlusGains<double, 1> pg;
  pg.kv(0) = 0;
  gpiftc::FtcController<Model, Inner> c2(model, Inner(model, pg), gpiftc::FtcGains<double, 1>(),
                                         gpiftc::Saturation<double, 1>(Vec<double, 1>::Constant(4.48)), 1e-4);
  const auto& o = c2.step(Vec<double, 1>::Constant(0.4), Vec<double, 1>::Zero(), r);
  CHECK((o.status & gpiftc::step_invalid_controller) != 0);

  // Invalid plausibility bounds: the controller's own status.
  gpiftc::Plausibility<double, 1> plaus;
  plaus.max_velocity(0) = 0.0;
  gpiftc::FtcController<Model, Inner> c3(model, pd, gpiftc::FtcGains<double, 1>(),
                                         gpiftc::Saturation<double, 1>(Vec<double, 1>::Constant(4.48)), 1e-4,
                                         gpiftc::Integrator::rk4, true, plaus);
  CHECK(!c3.is_valid());
  CHECK_CONTAINS(c3.status().message, "plausibility.max_velocity[0]");
  CHECK((c3.step(Vec<double, 1>::Constant(0.4), Vec<double, 1>::Zero(), r).status & gpiftc::step_invalid_controller) !=
        0);
}

/// Parameters that overflow the model's derived quantities are reported like invalid fields.
void test_overflowing_model_reports() {
  gpiftc::PendulumParameters<double> p;
  p.L = 1e160;
  const Pendulum<double> bad(p);
  CHECK(!bad.is_valid());
  CHECK_CONTAINS(bad.status().message, "L=1e+160");
}

/// An out-of-range parameter index gives an invalid copy (ModelBase::with_parameter), not an edit
/// of parameter 0.
void test_parameter_index_reports() {
  const Pendulum<double> model;
  const Pendulum<double> bad = model.with_parameter(8, 1.0);
  CHECK(!bad.is_valid() && model.is_valid());
  CHECK_CONTAINS(bad.status().message, "parameter index 8 out of range 0..7");
  CHECK(bad.parameter(0) == model.parameter(0));
  const gpiftc::Chain<double, 3> chain;
  CHECK_CONTAINS(chain.with_parameter(-1, 1.0).status().message, "parameter index -1 out of range 0..13");
}

/// The discretization of an invalid design builds nothing valid: its matrices (zeros) carry a NaN
/// dt, which every observer, prefilter and controller refuses.
void test_invalid_discretization_is_refused() {
  gpiftc::ObserverGains<1, 3> og = gpiftc::ObserverGains<1, 3>::paper();
  og.coeffs(1, 0) = -og.coeffs(1, 0);  // not Hurwitz
  const gpiftc::GpiObserver<double, 1, 3> bad(og, 1e-4);
  CHECK(!bad.is_valid() && std::isnan(bad.discrete().dt));
  const gpiftc::GpiObserver<double, 1, 3> from_bad(og, 1e-4, gpiftc::Discretization::zoh, bad.discrete());
  CHECK(!from_bad.is_valid());
  CHECK_CONTAINS(from_bad.status().message, "not those of this design and dt");
  gpiftc::PrefilterDesign pd;
  pd.order = 1;
  pd.cutoff = -5.0;
  const gpiftc::Prefilter<double, 1> bad_filter(pd, 1e-4);
  const gpiftc::Prefilter<double, 1> from_bad_filter(pd, 1e-4, bad_filter.discrete());
  CHECK(!bad_filter.is_valid() && !from_bad_filter.is_valid());

  using Model = Pendulum<double>;
  using C = gpiftc::FtcController<Model, gpiftc::PdPlus<Model>, 3>;
  gpiftc::FtcGains<double, 1, 3> g;
  g.observer = og;
  const auto d = C::discretize(g, 1e-4);
  const Model model;
  const C c(model, gpiftc::PdPlus<Model>(model, gpiftc::PdPlusGains<double, 1>()), g, d,
            gpiftc::Saturation<double, 1>(Vec<double, 1>::Constant(4.48)), 1e-4);
  CHECK(!c.is_valid());
}

}  // namespace

TEST_CASE("test_blocks_report()") { test_blocks_report(); }

TEST_CASE("test_invalid_controller_does_not_run()") { test_invalid_controller_does_not_run(); }

TEST_CASE("test_overflowing_model_reports()") { test_overflowing_model_reports(); }

TEST_CASE("test_parameter_index_reports()") { test_parameter_index_reports(); }

TEST_CASE("test_invalid_discretization_is_refused()") { test_invalid_discretization_is_refused(); }
