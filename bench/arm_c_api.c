/* bench/arm_c_api.c: the C translation unit bench/arm_size.py links to size the host-to-firmware
 * hand-off: the C API's gpiftc_pendulum_f32 (float, n = 1, p = 3) built by init_discrete() from
 * the generated header (examples/firmware_mcu/gains.h: matrices computed on the host), in static
 * storage, ticked from a bare-metal style main loop.
 *   -DARM_TICK_ONLY: main only ticks, so --gc-sections drops the construction code;
 *   -DARM_BASELINE: the controller left out (the libc/startup floor). */
#include "gains.h"

/* Memory-mapped "sensors" and "actuator" stand-ins; the loop would run from a timer interrupt. */
volatile float sensor[5];
volatile float actuator;

#ifndef ARM_BASELINE
static gpiftc_pendulum_f32 controller;
#endif

int main(void) {
#ifdef ARM_BASELINE
  for (;;) actuator = sensor[0] + sensor[1] + sensor[2] + sensor[3] + sensor[4];
#else
#ifndef ARM_TICK_ONLY
  if (gpiftc_pendulum_f32_init_discrete(&controller, &gpiftc_config) != GPIFTC_OK) return 1;
#endif
  for (;;) {
    const float q = sensor[0], dq = sensor[1], r = sensor[2], dr = sensor[3], ddr = sensor[4];
    float tau;
    gpiftc_pendulum_f32_step(&controller, &q, &dq, &r, &dr, &ddr, &tau);
    actuator = tau;
  }
#endif
}
