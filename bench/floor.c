/* bench/floor.c: the paper's closed loop written as plain folded scalar C, the "floor" that
 * bench/run.py compares gpiftc's C++ simulate() with (same scenario, same equations, same order of
 * operations; constants folded once; no guards, no status bits, no trace).
 *
 * Per tick, as gpiftc::simulate() and FtcController::step() (docs/discrete-equations.md): the
 * nominal closed loop (PD+ on the frictionless nominal pendulum, saturated, RK4), e = q - q_n, the
 * FTC law w = -2 zeta w_n e2 - w_n^2 e - z1 and tau_FTC = H w (eq. 13), the inner PD+ on q_d +
 * tau_FTC (eq. 12), saturation, the ZOH observer update x+ = Phi x + Gu w + Gy e, the detector;
 * then the true pendulum (friction, disturbance 0.02 sin(2 pi t), f1 = 3.4 N m from 10 s) by RK4.
 * Observer matrices and gains come from a double header of `gpiftc export-firmware` (GAINS).
 *
 *   floor [--reps R] [--trajectory FILE]   prints {"ns_per_step": ..., ...}; FILE gets q (float64) per tick */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include GAINS

#define STEPS 200000L
#define M 5 /* p + 2 observer states (p = 3) */

static const double kPi = 3.14159265358979323846;

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef struct {
  double max_error_deg;
  long first_alarm;
} Result;

static Result run(const double* qd_ref, const double* vd_ref, const double* ad_ref, double* q_out) {
  const gpiftc_pendulum_f64_config* c = &gpiftc_config;
  const double L = c->model[0], Mb = c->model[1], m = c->model[2], N = c->model[3], J = c->model[4], g = c->model[5];
  const double H = J + L * L / (N * N) * (Mb / 3.0 + m), invH = 1.0 / H, G = (Mb / 2.0 + m) * g * L / N;
  const double B = 0.01, Fc = 0.01; /* the true plant's friction (the nominal model has none) */
  const double kp = c->kp[0], kv = c->kv[0], tmax = c->tau_max[0], thr = c->threshold[0];
  const double c2 = 2.0 * c->zeta[0] * c->omega_n[0], c1 = c->omega_n[0] * c->omega_n[0];
  const double dt = c->dt, h2 = dt / 2.0, h6 = dt / 6.0, onset = 10.0, fault = 3.4, d_amp = 0.02, d_w = 2.0 * kPi;
  double phi[M][M], gu[M], gy[M], x[M] = {0};
  memcpy(phi, c->phi[0], sizeof phi);
  memcpy(gu, c->gamma_u[0], sizeof gu);
  memcpy(gy, c->gamma_y[0], sizeof gy);
  double q = qd_ref[0], v = vd_ref[0], qn = q, vn = v;
  Result r = {0.0, -1};
  for (long k = 0; k < STEPS; ++k) {
    const double t = (double)k * dt, qr = qd_ref[k], vr = vd_ref[k], ar = ad_ref[k];
    /* nominal closed loop: PD+ on the nominal model, saturated, then one RK4 step */
    double tn = kp * (qr - qn) + kv * (vr - vn) + H * ar + G * sin(qn);
    tn = tn > tmax ? tmax : (tn < -tmax ? -tmax : tn);
    const double qn_k = qn;
    {
      const double k1q = vn, k1v = (tn - G * sin(qn)) * invH;
      const double k2q = vn + h2 * k1v, k2v = (tn - G * sin(qn + h2 * k1q)) * invH;
      const double k3q = vn + h2 * k2v, k3v = (tn - G * sin(qn + h2 * k2q)) * invH;
      const double k4q = vn + dt * k3v, k4v = (tn - G * sin(qn + dt * k3q)) * invH;
      qn += h6 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
      vn += h6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    /* FTC law (eq. 13) from the prior estimates, inner PD+ on the shifted reference (eq. 12) */
    const double e = q - qn_k;
    const double w = -c2 * x[1] - c1 * e - x[2];
    const double tau_ftc = H * w;
    double tau = kp * (qr + tau_ftc - q) + kv * (vr - v) + H * ar + G * sin(q);
    tau = tau > tmax ? tmax : (tau < -tmax ? -tmax : tau);
    /* observer update; the detector checks the prior estimate zhat1 */
    if (r.first_alarm < 0 && fabs(x[2]) > thr) r.first_alarm = k;
    double xn[M];
    for (int i = 0; i < M; ++i) {
      double s = 0.0;
      for (int j = 0; j < M; ++j) s += phi[i][j] * x[j];
      xn[i] = s + gu[i] * w + gy[i] * e;
    }
    memcpy(x, xn, sizeof x);
    const double err = fabs(q - qr) * (180.0 / kPi);
    r.max_error_deg = err > r.max_error_deg ? err : r.max_error_deg;
    if (q_out) q_out[k] = q;
    /* the true plant: actuator fault, disturbance, friction, RK4 */
    const double tp = tau + (t < onset ? 0.0 : fault) + d_amp * sin(d_w * t);
    {
#define ACC(qq, vv) ((tp - G * sin(qq) - (B * (vv) + Fc * ((double)((vv) > 0.0) - (double)((vv) < 0.0)))) * invH)
      const double k1q = v, k1v = ACC(q, v);
      const double k2q = v + h2 * k1v, k2v = ACC(q + h2 * k1q, k2q);
      const double k3q = v + h2 * k2v, k3v = ACC(q + h2 * k2q, k3q);
      const double k4q = v + dt * k3v, k4v = ACC(q + dt * k3q, k4q);
#undef ACC
      q += h6 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
      v += h6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
  }
  return r;
}

static int compare(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

int main(int argc, char** argv) {
  int reps = 7;
  const char* trajectory = NULL;
  for (int i = 1; i < argc; ++i) {
    if (!strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--trajectory") && i + 1 < argc)
      trajectory = argv[++i];
    else {
      fprintf(stderr, "usage: %s [--reps R] [--trajectory FILE]\n", argv[0]);
      return 2;
    }
  }
  if (reps < 1 || reps > 1000) {
    fprintf(stderr, "floor: --reps must be in 1..1000, got %d\n", reps);
    return 2;
  }
  static double qr[STEPS], vr[STEPS], ar[STEPS], qs[STEPS];
  const double a = kPi / 2.0, w = 2.0 * kPi * 0.2;
  for (long k = 0; k < STEPS; ++k) { /* the sampled reference, as gpiftc.simulate() is given it */
    const double t = (double)k * gpiftc_config.dt;
    qr[k] = a * sin(w * t);
    vr[k] = a * w * cos(w * t);
    ar[k] = -a * w * w * sin(w * t);
  }
  double walls[1000];
  Result r = run(qr, vr, ar, qs);
  for (int i = 0; i < reps; ++i) {
    const double t0 = now_s();
    r = run(qr, vr, ar, NULL);
    walls[i] = now_s() - t0;
  }
  qsort(walls, (size_t)reps, sizeof walls[0], compare);
  if (trajectory) {
    FILE* f = fopen(trajectory, "wb");
    if (!f || fwrite(qs, sizeof qs[0], STEPS, f) != (size_t)STEPS || fclose(f) != 0) {
      fprintf(stderr, "floor: cannot write %s\n", trajectory);
      return 1;
    }
  }
  printf(
      "{\"ns_per_step\": %.2f, \"ns_per_step_min\": %.2f, \"reps\": %d, \"steps\": %ld, \"max_error_deg\": %.9f, "
      "\"first_alarm_tick\": %ld}\n",
      walls[reps / 2] * 1e9 / STEPS, walls[0] * 1e9 / STEPS, reps, STEPS, r.max_error_deg, r.first_alarm);
  return 0;
}
