// cpp/src/c_api_design.cpp: *_init of gpiftc/c_api.h, which builds the controller from the observer
// design and discretizes it on the target (the kernel's ZOH: expm in double). A separate object
// from c_api.cpp, so that firmware calling only *_init_discrete does not link it.
#include "c_api_impl.hpp"

using namespace gpiftc_c;

extern "C" {
int gpiftc_pendulum_f32_init(gpiftc_pendulum_f32* c, const gpiftc_pendulum_f32_config* config) {
  return init<Pendulum<float>, false>(c, config);
}
int gpiftc_pendulum_f64_init(gpiftc_pendulum_f64* c, const gpiftc_pendulum_f64_config* config) {
  return init<Pendulum<double>, false>(c, config);
}
int gpiftc_arm_f32_init(gpiftc_arm_f32* c, const gpiftc_arm_f32_config* config) {
  return init<PlanarArm<float>, false>(c, config);
}
int gpiftc_arm_f64_init(gpiftc_arm_f64* c, const gpiftc_arm_f64_config* config) {
  return init<PlanarArm<double>, false>(c, config);
}
}
