// bench/arm_controller.cpp: the translation unit bench/arm_size.py builds for a Cortex-M4F to size the
// controller: FtcController<Pendulum<float>, PdPlus<Pendulum<float>>, 3> (n = 1, p = 3, float), built
// once into static storage (no heap) and ticked from a bare-metal style main loop.
//   -DARM_MAIN: add a main loop (for a linked image); -DARM_TICK_ONLY: main calls only gpiftc_tick, so
//   --gc-sections drops the construction code (as if the built object came from a flash image):
//   what remains is the tick path; -DARM_BASELINE: the controller left out (the libc/startup floor).
#include <gpiftc/ftc.hpp>
#include <gpiftc/model/pendulum.hpp>
#include <gpiftc/pd_plus.hpp>

#include <new>

#ifndef ARM_BASELINE
namespace {
using Model = gpiftc::Pendulum<float>;
using Inner = gpiftc::PdPlus<Model>;
using Controller = gpiftc::FtcController<Model, Inner, 3>;
alignas(Controller) unsigned char storage[sizeof(Controller)];
Controller* controller = nullptr;
}  // namespace

/// Build the controller (the paper's §4.3-4.4 design at 10 kHz); 1 when every block is valid.
extern "C" int gpiftc_init(void) {
  gpiftc::PendulumParameters<float> p;
  p.B = 0.0f;  // the nominal model has no friction
  p.Fc = 0.0f;
  const Model nominal(p);
  const Inner pd(nominal, gpiftc::PdPlusGains<float, 1>());
  gpiftc::FtcGains<float, 1, 3> gains;
  gains.observer = gpiftc::ObserverGains<1, 3>::paper();
  const gpiftc::Saturation<float, 1> saturation(gpiftc::Vec<float, 1>::Constant(4.48f));
  controller = new (storage) Controller(nominal, pd, gains, saturation, 1e-4);
  return nominal.is_valid() && pd.is_valid() && saturation.is_valid() && controller->law().is_valid();
}

/// One 10 kHz tick: measurement and reference in, applied torque out.
extern "C" float gpiftc_tick(float q, float dq, float r, float rd, float rdd) {
  gpiftc::Reference<float, 1> ref;
  ref.q(0) = r;
  ref.dq(0) = rd;
  ref.ddq(0) = rdd;
  return controller->step(gpiftc::Vec<float, 1>(q), gpiftc::Vec<float, 1>(dq), ref).tau_applied(0);
}
#else
extern "C" int gpiftc_init(void) { return 1; }
extern "C" float gpiftc_tick(float q, float, float, float, float) { return q; }
#endif

#ifdef ARM_MAIN
// Memory-mapped "sensors" and "actuator" stand-ins; the loop would run from a timer interrupt.
volatile float sensor[5];
volatile float actuator;
int main() {
#ifndef ARM_TICK_ONLY
  if (!gpiftc_init()) return 1;
#endif
  for (;;) actuator = gpiftc_tick(sensor[0], sensor[1], sensor[2], sensor[3], sensor[4]);
}
#endif
