/* examples/firmware_mcu/main.c: the paper's f1 case on the C API, with the plant simulated in the
 * same program: float, n = 1, p = 3, 10 kHz, 20 s (200 000 ticks), PD+ inner loop and FTC outer
 * loop (gains.h, written by `gpiftc export-firmware f1.toml --out gains.h`), actuator fault
 * f1 = +3.4 N m from t_f = 10 s, disturbance 0.02 sin(2 pi t) N m, tau_max = 4.48 N m.
 *
 * One C source for two boards (board.h): the emulated Cortex-M4F (board_mps2.c, QEMU mps2-an386)
 * and the host (board_host.c), whose float run is the reference. bench/mcu_run.py builds and runs
 * both and compares them. The results are printed one "key value" per line; floats as their bit
 * patterns (0x...), so that the comparison reads exactly what was computed. Exit status 0 when
 * the controller was built, no tick held its torque and max |e| stayed within 2 degrees. */
#include <math.h>
#include <stdint.h>

#include "board.h"
#include "gains.h"

#define TICKS 200000L
#define FAULT_TICK 100000L        /* t_f = 10 s */
#define REFERENCE_PERIOD 50000L   /* 5 s: q_d = pi/2 sin(2 pi 0.2 t) */
#define DISTURBANCE_PERIOD 10000L /* 1 s: 0.02 sin(2 pi t) */
#define HISTOGRAM_BINS 4096

static const float kPi = 3.14159265358979f;

/* The true plant: the pendulum of eq. (19) with friction (the nominal model in gains.h has none). */
static const float kL = 0.24f, kM = 0.0883f, km = 0.05f, kN = 26.0f, kJ = 0.0079f, kg = 9.8f;
static const float kB = 0.01f, kFc = 0.01f;

static float plant_acceleration(float q, float dq, float tau, float inertia, float gravity) {
  const float sign = (dq > 0.0f) - (dq < 0.0f);
  return (tau - gravity * sinf(q) - kB * dq - kFc * sign) / inertia;
}

/* One RK4 step of the plant over dt with tau held (as gpiftc::rk4_step). */
static void plant_step(float* q, float* dq, float tau, float dt, float inertia, float gravity) {
  const float h2 = dt / 2.0f;
  const float k1q = *dq, k1v = plant_acceleration(*q, *dq, tau, inertia, gravity);
  const float k2q = *dq + h2 * k1v, k2v = plant_acceleration(*q + h2 * k1q, k2q, tau, inertia, gravity);
  const float k3q = *dq + h2 * k2v, k3v = plant_acceleration(*q + h2 * k2q, k3q, tau, inertia, gravity);
  const float k4q = *dq + dt * k3v, k4v = plant_acceleration(*q + dt * k3q, k4q, tau, inertia, gravity);
  *q += dt / 6.0f * (k1q + 2.0f * k2q + 2.0f * k3q + k4q);
  *dq += dt / 6.0f * (k1v + 2.0f * k2v + 2.0f * k3v + k4v);
}

static uint32_t histogram[HISTOGRAM_BINS]; /* board counter units per tick */
static gpiftc_pendulum_f32 controller;     /* the caller owns it: static storage, no heap */

static uint32_t percentile(uint64_t samples, double q) {
  const uint64_t rank = (uint64_t)(q * (double)(samples - 1));
  uint64_t seen = 0;
  for (uint32_t b = 0; b < HISTOGRAM_BINS; ++b) {
    seen += histogram[b];
    if (seen > rank) return b;
  }
  return HISTOGRAM_BINS - 1;
}

int main(void) {
  board_init();
  const int code = gpiftc_pendulum_f32_init_discrete(&controller, &gpiftc_config);
  if (code != GPIFTC_OK) {
    board_print_line("init_error", gpiftc_error_name(code));
    board_print_line("init_message", gpiftc_pendulum_f32_message(&controller));
    board_exit(1);
  }
  const float dt = (float)gpiftc_config.dt;
  const float inertia = kJ + kL * kL / (kN * kN) * (kM / 3.0f + km);
  const float gravity = (kM / 2.0f + km) * kg * kL / kN;
  const float amplitude = kPi / 2.0f, w = 2.0f * kPi * 0.2f, wd = 2.0f * kPi;

  float q = 0.0f, dq = amplitude * w; /* the plant starts on the reference */
  gpiftc_pendulum_f32_reset(&controller, &q, &dq);
  float max_before = 0.0f, max_after = 0.0f;
  long first_alarm = -1;
  unsigned status_bits = 0;
  uint32_t worst = 0, overflow = 0;
  uint64_t total = 0;
  for (long k = 0; k < TICKS; ++k) {
    const float t_ref = (float)(k % REFERENCE_PERIOD) * dt;
    const float q_ref = amplitude * sinf(w * t_ref);
    const float dq_ref = amplitude * w * cosf(w * t_ref);
    const float ddq_ref = -amplitude * w * w * sinf(w * t_ref);
    float tau;
    const uint32_t c0 = board_counter();
    const unsigned status = gpiftc_pendulum_f32_step(&controller, &q, &dq, &q_ref, &dq_ref, &ddq_ref, &tau);
    const uint32_t elapsed = board_counter_elapsed(c0, board_counter());
    total += elapsed;
    worst = elapsed > worst ? elapsed : worst;
    if (elapsed < HISTOGRAM_BINS)
      ++histogram[elapsed];
    else
      ++overflow;
    status_bits |= status & ~(GPIFTC_STEP_SATURATED | GPIFTC_STEP_ALARM);
    if ((status & GPIFTC_STEP_ALARM) && first_alarm < 0) first_alarm = k;

    const float e = fabsf(q - q_ref) * (180.0f / kPi);
    if (k < FAULT_TICK)
      max_before = e > max_before ? e : max_before;
    else
      max_after = e > max_after ? e : max_after;
    const float t_dist = (float)(k % DISTURBANCE_PERIOD) * dt;
    const float tau_plant = tau + (k >= FAULT_TICK ? 3.4f : 0.0f) + 0.02f * sinf(wd * t_dist);
    plant_step(&q, &dq, tau_plant, dt, inertia, gravity);
  }

  board_print_float("max_error_deg_before", max_before);
  board_print_float("max_error_deg_after", max_after);
  board_print_int("alarm_tick", first_alarm);
  board_print_int("ticks", TICKS);
  board_print_int("status_bits", (long)status_bits);
  board_print_int("counter_p50", (long)percentile(TICKS, 0.5));
  board_print_int("counter_p99", (long)percentile(TICKS, 0.99));
  board_print_int("counter_max", (long)worst);
  board_print_int("counter_overflow", (long)overflow);
  board_print_int("counter_total_lo", (long)(total & 0x7fffffffu));
  board_print_int("counter_total_hi", (long)(total >> 31));
  board_report_counter();
  const int ok = status_bits == 0 && max_before <= 2.0f && max_after <= 2.0f;
  board_print_line("result", ok ? "ok" : "failed");
  board_exit(ok ? 0 : 1);
  return 0;
}
