/* cpp/tests/test_c_api.c: the C API (gpiftc/c_api.h) from C, compiled as C99.
 *
 * - The controller built from the host-computed matrices of examples/firmware_mcu/gains.h
 *   (init_discrete) runs the paper's f1 loop tick for tick like the one that discretizes the same
 *   design itself (init).
 * - That loop in double reproduces gpiftc.simulate() on the same scenario (tests/test_readme.py:
 *   FTC(PD+) max |e| = 0.332 deg, first alarm at 10.085 s).
 * - Refused configs return the block's code and a message naming the field; a refused controller
 *   holds zero torque; NaN measurements hold the torque; reset, engage and the arm in both scalars. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gpiftc/c_api.h>

#include "gains.h"

static int passed = 0, failed = 0;
#define CHECK(cond)                                             \
  do {                                                          \
    if (cond) {                                                 \
      ++passed;                                                 \
    } else {                                                    \
      ++failed;                                                 \
      printf("%s:%d: FAILED: %s\n", __FILE__, __LINE__, #cond); \
    }                                                           \
  } while (0)

static const double kPi = 3.14159265358979323846;

/* The paper's design in double, as gains.h has it in float (the same numbers). */
static gpiftc_pendulum_f64_config paper_f64(void) {
  gpiftc_pendulum_f64_config c;
  memset(&c, 0, sizeof c);
  const double model[8] = {0.24, 0.0883, 0.05, 26.0, 0.0079, 9.8, 0.0, 0.0};
  memcpy(c.model, model, sizeof model);
  c.kp[0] = 100.0;
  c.kv[0] = 50.0;
  c.zeta[0] = 10.0;
  c.omega_n[0] = 60.0;
  c.threshold[0] = 1.0;
  c.tau_max[0] = 4.48;
  c.dt = 1e-4;
  c.integrator = GPIFTC_RK4;
  c.injection = GPIFTC_INJECT_REFERENCE;
  c.observer_input = GPIFTC_OBSERVER_FTC_OUTPUT;
  c.ftc_enabled = 1;
  c.order = 3;
  for (int j = 0; j < GPIFTC_C_STATES; ++j) c.lambdas[0][j] = gpiftc_config.lambdas[0][j];
  c.discretization = GPIFTC_ZOH;
  c.prefilter_cutoff = 100.0;
  c.prefilter_damping = 0.7071067811865476;
  return c;
}

/* The f1 scenario of gpiftc.Scenario(actuator_fault=ActuatorFault(3.4)) in double: the true
 * pendulum with friction, RK4, disturbance 0.02 sin(2 pi t), the fault from 10 s; q_d = pi/2 sin(2 pi 0.2 t). */
static double plant_acc(double q, double dq, double tau) {
  const double H = 0.0079 + 0.24 * 0.24 / (26.0 * 26.0) * (0.0883 / 3.0 + 0.05);
  const double G = (0.0883 / 2.0 + 0.05) * 9.8 * 0.24 / 26.0;
  return (tau - G * sin(q) - 0.01 * dq - 0.01 * ((dq > 0) - (dq < 0))) / H;
}

typedef struct {
  double max_error_deg;
  long first_alarm;
  unsigned status;
} Run;

static Run run_f1_f64(gpiftc_pendulum_f64* c, long ticks) {
  const double dt = 1e-4, w = 2 * kPi * 0.2, a = kPi / 2;
  double q = 0.0, dq = a * w;
  Run r = {0.0, -1, 0u};
  gpiftc_pendulum_f64_reset(c, &q, &dq);
  for (long k = 0; k < ticks; ++k) {
    const double t = (double)k * dt;
    const double qr = a * sin(w * t), dqr = a * w * cos(w * t), ddqr = -a * w * w * sin(w * t);
    double tau;
    const unsigned s = gpiftc_pendulum_f64_step(c, &q, &dq, &qr, &dqr, &ddqr, &tau);
    r.status |= s & ~(GPIFTC_STEP_SATURATED | GPIFTC_STEP_ALARM);
    if ((s & GPIFTC_STEP_ALARM) && r.first_alarm < 0) r.first_alarm = k;
    const double e = fabs(q - qr) * 180.0 / kPi;
    if (e > r.max_error_deg) r.max_error_deg = e;
    const double tp = tau + (t >= 10.0 ? 3.4 : 0.0) + 0.02 * sin(2 * kPi * t);
    const double h2 = dt / 2;
    const double k1q = dq, k1v = plant_acc(q, dq, tp);
    const double k2q = dq + h2 * k1v, k2v = plant_acc(q + h2 * k1q, k2q, tp);
    const double k3q = dq + h2 * k2v, k3v = plant_acc(q + h2 * k2q, k3q, tp);
    const double k4q = dq + dt * k3v, k4v = plant_acc(q + dt * k3q, k4q, tp);
    q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    dq += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return r;
}

/* init (the target discretizes) and init_discrete (gains.h) give the same controller. */
static void test_discrete_matches_design(void) {
  static gpiftc_pendulum_f32 a, b;
  CHECK(gpiftc_pendulum_f32_init(&a, &gpiftc_config) == GPIFTC_OK);
  CHECK(gpiftc_pendulum_f32_init_discrete(&b, &gpiftc_config) == GPIFTC_OK);
  CHECK(strcmp(gpiftc_pendulum_f32_message(&b), "") == 0);
  float q = 0.3f, dq = 0.0f, max_diff = 0.0f, max_tau = 0.0f;
  for (long k = 0; k < 30000; ++k) {
    const float t = (float)k * 1e-4f;
    const float qr = 0.5f * sinf(t), dqr = 0.5f * cosf(t), ddqr = -qr;
    float ta, tb;
    const unsigned sa = gpiftc_pendulum_f32_step(&a, &q, &dq, &qr, &dqr, &ddqr, &ta);
    const unsigned sb = gpiftc_pendulum_f32_step(&b, &q, &dq, &qr, &dqr, &ddqr, &tb);
    CHECK(sa == sb);
    max_diff = fabsf(ta - tb) > max_diff ? fabsf(ta - tb) : max_diff;
    max_tau = fabsf(ta) > max_tau ? fabsf(ta) : max_tau;
    q += 1e-4f * dq; /* a synthetic measurement that drifts away from the nominal model */
    dq += 1e-4f * (ta - 0.2f * q);
  }
  printf("  init vs init_discrete, float, 30000 ticks: max |tau_a - tau_b| = %g (max |tau| %g)\n", max_diff, max_tau);
  CHECK(max_tau > 0.1f);
  CHECK(max_diff <= 1e-6f * max_tau);
}

/* The double controller in the f1 loop reproduces gpiftc.simulate() (the README's numbers). */
static void test_f1_double_matches_simulate(void) {
  static gpiftc_pendulum_f64 c;
  const gpiftc_pendulum_f64_config cfg = paper_f64();
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_OK);
  const Run r = run_f1_f64(&c, 200000);
  printf("  f1, double: max |e| = %.6f deg, first alarm at tick %ld, status bits %u\n", r.max_error_deg, r.first_alarm,
         r.status);
  CHECK(fabs(r.max_error_deg - 0.332) < 0.0005);
  CHECK(r.first_alarm >= 100849 && r.first_alarm <= 100851); /* 10.085 s, one tick either way */
  CHECK(r.status == 0u);
}

static void test_refused_configs(void) {
  static gpiftc_pendulum_f64 c;
  gpiftc_pendulum_f64_config cfg = paper_f64();
  cfg.kp[0] = -1.0;
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_ERROR_PD_PLUS);
  CHECK(strstr(gpiftc_pendulum_f64_message(&c), "pd_plus.kp") != NULL);
  printf("  kp = -1: %s: %s\n", gpiftc_error_name(GPIFTC_ERROR_PD_PLUS), gpiftc_pendulum_f64_message(&c));
  double q = 0.1, dq = 0.0, r = 0.2, tau = 5.0;
  CHECK(gpiftc_pendulum_f64_step(&c, &q, &dq, &r, &dq, &dq, &tau) == GPIFTC_STEP_INVALID_CONTROLLER);
  CHECK(tau == 0.0);

  cfg = paper_f64();
  cfg.model[4] = 0.0; /* J */
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_ERROR_MODEL);
  CHECK(strstr(gpiftc_pendulum_f64_message(&c), "pendulum.J") != NULL);
  cfg = paper_f64();
  cfg.tau_max[0] = -1.0;
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_ERROR_SATURATION);
  cfg = paper_f64();
  cfg.lambdas[0][4] = -1.0; /* not Hurwitz */
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_ERROR_FTC);
  CHECK(strstr(gpiftc_pendulum_f64_message(&c), "Hurwitz") != NULL);
  cfg = paper_f64();
  cfg.order = 4; /* beyond GPIFTC_C_MAX_ORDER */
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_ERROR_FTC);
  CHECK(strstr(gpiftc_pendulum_f64_message(&c), "observer.order") != NULL);
  cfg = paper_f64();
  cfg.threshold[0] = 0.0;
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_ERROR_DETECTOR);
  CHECK(strstr(gpiftc_pendulum_f64_message(&c), "detector.threshold") != NULL);
  cfg = paper_f64();
  cfg.prefilter_order = 3;
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_ERROR_PREFILTER);
  cfg = paper_f64();
  cfg.integrator = 7;
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_ERROR_ARGUMENT);
  CHECK(strstr(gpiftc_pendulum_f64_message(&c), "integrator") != NULL);
  CHECK(gpiftc_pendulum_f64_init(&c, NULL) == GPIFTC_ERROR_ARGUMENT);
  CHECK(gpiftc_pendulum_f64_init(NULL, &cfg) == GPIFTC_ERROR_ARGUMENT);

  /* Host matrices used with another dt, or a NaN in them, are refused. */
  static gpiftc_pendulum_f32 f;
  gpiftc_pendulum_f32_config fc = gpiftc_config;
  fc.dt = 2e-4;
  CHECK(gpiftc_pendulum_f32_init_discrete(&f, &fc) == GPIFTC_ERROR_FTC);
  printf("  matrices for another dt: %s\n", gpiftc_pendulum_f32_message(&f));
  fc = gpiftc_config;
  fc.phi[0][1][1] = NAN;
  CHECK(gpiftc_pendulum_f32_init_discrete(&f, &fc) == GPIFTC_ERROR_FTC);
  fc = gpiftc_config;
  fc.order = 2; /* p = 3 matrices read as p = 2: their 5th row and column would be padding, and are not zero */
  CHECK(gpiftc_pendulum_f32_init_discrete(&f, &fc) == GPIFTC_ERROR_FTC);
}

static void test_tick_guards_reset_engage(void) {
  static gpiftc_pendulum_f64 c;
  const gpiftc_pendulum_f64_config cfg = paper_f64();
  CHECK(gpiftc_pendulum_f64_init(&c, &cfg) == GPIFTC_OK);
  double q = 0.1, dq = 0.0, r = 0.0, z = 0.0, tau = 0.0, held = 0.0, nan_q = NAN;
  CHECK((gpiftc_pendulum_f64_step(&c, &q, &dq, &r, &z, &z, &held) & GPIFTC_STEP_NON_FINITE_INPUT) == 0u);
  const unsigned s = gpiftc_pendulum_f64_step(&c, &nan_q, &dq, &r, &z, &z, &tau);
  CHECK((s & GPIFTC_STEP_NON_FINITE_INPUT) != 0u);
  CHECK(tau == held); /* the last torque is held */
  CHECK(gpiftc_pendulum_f64_step(&c, NULL, &dq, &r, &z, &z, &tau) == GPIFTC_STEP_INVALID_CONTROLLER);

  /* Disengaged, the FTC correction is gone: the torque is the inner PD+'s alone. */
  static gpiftc_pendulum_f64 inner;
  gpiftc_pendulum_f64_config cfg_inner = cfg;
  cfg_inner.ftc_enabled = 0;
  CHECK(gpiftc_pendulum_f64_init(&inner, &cfg_inner) == GPIFTC_OK);
  double q0 = 0.0, dq0 = 0.0;
  gpiftc_pendulum_f64_reset(&c, &q0, &dq0);
  gpiftc_pendulum_f64_reset(&inner, &q0, &dq0);
  gpiftc_pendulum_f64_engage(&c, 0, 0.0);
  double ta = 0.0, tb = 0.0, diff = 0.0, zhat[1] = {0.0};
  for (int k = 0; k < 2000; ++k) {
    const double qm = 0.05 + 1e-5 * k, rr = 0.0;
    gpiftc_pendulum_f64_step(&c, &qm, &z, &rr, &z, &z, &ta);
    gpiftc_pendulum_f64_step(&inner, &qm, &z, &rr, &z, &z, &tb);
    diff = fabs(ta - tb) > diff ? fabs(ta - tb) : diff;
  }
  gpiftc_pendulum_f64_zhat1(&c, zhat);
  printf("  disengaged vs ftc_enabled = 0: max |tau diff| = %g, zhat1 = %g (the observer keeps running)\n", diff,
         zhat[0]);
  CHECK(diff < 1e-12);
  CHECK(zhat[0] != 0.0);
}

static void test_arm(void) {
  static gpiftc_arm_f32 af;
  static gpiftc_arm_f64 ad;
  gpiftc_arm_f64_config c;
  memset(&c, 0, sizeof c);
  const double model[12] = {6.5225, 2.0458, 0.26, 0.0983, 0.0229, 0.1213, 0.0116, 9.81, 0, 0, 0, 0};
  memcpy(c.model, model, sizeof model);
  for (int i = 0; i < 2; ++i) {
    c.kp[i] = 100.0;
    c.kv[i] = 50.0;
    c.zeta[i] = 10.0;
    c.omega_n[i] = 60.0;
    c.threshold[i] = 1.0;
    c.tau_max[i] = INFINITY;
    for (int j = 0; j < GPIFTC_C_STATES; ++j) c.lambdas[i][j] = gpiftc_config.lambdas[0][j];
  }
  c.dt = 1e-4;
  c.ftc_enabled = 1;
  c.order = 3;
  CHECK(gpiftc_arm_f64_init(&ad, &c) == GPIFTC_OK);
  gpiftc_arm_f32_config cf;
  memset(&cf, 0, sizeof cf);
  for (int i = 0; i < 12; ++i) cf.model[i] = (float)c.model[i];
  for (int i = 0; i < 2; ++i) {
    cf.kp[i] = 100.0f;
    cf.kv[i] = 50.0f;
    cf.zeta[i] = 10.0f;
    cf.omega_n[i] = 60.0f;
    cf.threshold[i] = 1.0f;
    cf.tau_max[i] = INFINITY;
    for (int j = 0; j < GPIFTC_C_STATES; ++j) cf.lambdas[i][j] = c.lambdas[i][j];
  }
  cf.dt = 1e-4;
  cf.ftc_enabled = 1;
  cf.order = 3;
  CHECK(gpiftc_arm_f32_init(&af, &cf) == GPIFTC_OK);
  /* Regulation at rest under gravity: both scalars give the same torque (the gravity term). */
  double dq0[2] = {0.3, -0.2}, z2[2] = {0, 0}, taud[2];
  float qf[2] = {0.3f, -0.2f}, zf[2] = {0, 0}, tauf[2];
  gpiftc_arm_f64_reset(&ad, dq0, z2);
  gpiftc_arm_f32_reset(&af, qf, zf);
  unsigned sd = 0, sf = 0;
  for (int k = 0; k < 100; ++k) {
    sd |= gpiftc_arm_f64_step(&ad, dq0, z2, dq0, z2, z2, taud);
    sf |= gpiftc_arm_f32_step(&af, qf, zf, qf, zf, zf, tauf);
  }
  printf("  arm at rest: tau = (%.6f, %.6f) double, (%.6f, %.6f) float\n", taud[0], taud[1], tauf[0], tauf[1]);
  CHECK(sd == 0u && sf == 0u);
  CHECK(fabs(taud[0] - tauf[0]) < 1e-4 * (1 + fabs(taud[0])) && fabs(taud[1] - tauf[1]) < 1e-4 * (1 + fabs(taud[1])));
  const double gravity1 = (6.5225 * 0.0983 + 2.0458 * 0.26) * 9.81 * sin(0.3) + 2.0458 * 0.0229 * 9.81 * sin(0.1);
  CHECK(fabs(taud[0] - gravity1) < 1e-6);
  CHECK(strcmp(gpiftc_parameter_name(1, 11), "Fc2") == 0 && strcmp(gpiftc_parameter_name(0, 8), "") == 0);
}

int main(void) {
  test_discrete_matches_design();
  test_f1_double_matches_simulate();
  test_refused_configs();
  test_tick_guards_reset_engage();
  test_arm();
  printf("%d passed, %d failed\n", passed, failed);
  return failed ? 1 : 0;
}
