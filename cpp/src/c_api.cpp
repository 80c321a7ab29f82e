// cpp/src/c_api.cpp: the C API of gpiftc/c_api.h over the kernel's FtcController<Model,
// PdPlus<Model>, GPIFTC_C_MAX_ORDER>: building from host-computed matrices (*_init_discrete), the
// tick and the accessors. Conversions only: every block, check and message is the kernel's. Builds
// with and without exceptions (a refused init is reported either way, nothing escapes a C call).
// *_init, which discretizes the design on the target, is in c_api_design.cpp.
#include "c_api_impl.hpp"

using namespace gpiftc_c;

#define GPIFTC_C_DEFINE(C, MODEL, T, CFG)                                                                       \
  int C##_init_discrete(C* c, const CFG* config) { return init<MODEL, true>(c, config); }                       \
  const char* C##_message(const C* c) { return message<MODEL>(c); }                                             \
  unsigned C##_step(C* c, const T* q, const T* dq, const T* q_ref, const T* dq_ref, const T* ddq_ref, T* tau) { \
    return step<MODEL>(c, q, dq, q_ref, dq_ref, ddq_ref, tau);                                                  \
  }                                                                                                             \
  void C##_reset(C* c, const T* q0, const T* dq0) { reset<MODEL>(c, q0, dq0); }                                 \
  void C##_engage(C* c, int on, double ramp_time) { engage<MODEL>(c, on, ramp_time); }                          \
  void C##_zhat1(const C* c, T* out) { zhat1<MODEL>(c, out); }

extern "C" {
GPIFTC_C_DEFINE(gpiftc_pendulum_f32, Pendulum<float>, float, gpiftc_pendulum_f32_config)
GPIFTC_C_DEFINE(gpiftc_pendulum_f64, Pendulum<double>, double, gpiftc_pendulum_f64_config)
GPIFTC_C_DEFINE(gpiftc_arm_f32, PlanarArm<float>, float, gpiftc_arm_f32_config)
GPIFTC_C_DEFINE(gpiftc_arm_f64, PlanarArm<double>, double, gpiftc_arm_f64_config)

const char* gpiftc_parameter_name(int plant, int i) {
  return plant == 0 ? Pendulum<double>::parameter_name(i) : plant == 1 ? PlanarArm<double>::parameter_name(i) : "";
}

const char* gpiftc_error_name(int code) {
  return code >= 0 && code < int(sizeof kErrorNames / sizeof kErrorNames[0]) ? kErrorNames[code] : "unknown";
}
}
