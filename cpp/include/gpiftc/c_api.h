/* gpiftc/c_api.h: the cascade FTC controller (FtcController around PD+, eqs. 11-13 and 20-21)
 * for C callers, built by cpp/src/c_api.cpp and c_api_design.cpp (CMake target gpiftc::c_api).
 *
 * One controller type per plant and scalar: gpiftc_pendulum_f32, gpiftc_pendulum_f64 (the paper's
 * pendulum, n = 1) and gpiftc_arm_f32, gpiftc_arm_f64 (the 2-link planar arm, n = 2). The caller
 * owns the object (static or stack storage of a size fixed here; the library never allocates):
 *
 *   static gpiftc_pendulum_f32 ftc;
 *   if (gpiftc_pendulum_f32_init_discrete(&ftc, &config) != GPIFTC_OK) { ... gpiftc_pendulum_f32_message(&ftc) ... }
 *   each tick: status = gpiftc_pendulum_f32_step(&ftc, q, dq, q_ref, dq_ref, ddq_ref, tau);
 *
 * The config is a plain struct (gpiftc_pendulum_f32_config, ...). `gpiftc export-firmware
 * CONFIG.toml --out gains.h` writes one, with the observer's discrete matrices computed on the host:
 * *_init_discrete() takes them as they are (no matrix exponential, no double-precision arithmetic
 * on the target), *_init() discretizes the observer design itself (expm in double).
 *
 * Vectors are arrays of n entries (n = 1 for the pendulum). step(), reset() and engage() allocate,
 * throw and lock nothing; a controller whose init failed holds zero torque and reports
 * GPIFTC_STEP_INVALID_CONTROLLER. */
#ifndef GPIFTC_C_API_H
#define GPIFTC_C_API_H

#include "target.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Observers up to order p = GPIFTC_C_MAX_ORDER (the paper's p = 3); their matrices are
 * GPIFTC_C_STATES x GPIFTC_C_STATES, zero beyond (p+2) x (p+2). */
#define GPIFTC_C_MAX_ORDER 3
#define GPIFTC_C_STATES (GPIFTC_C_MAX_ORDER + 2)

/* Options of the config structs. */
#define GPIFTC_RK4 0 /* the nominal model's integrator (default) */
#define GPIFTC_SEMI_IMPLICIT_EULER 1
#define GPIFTC_ZOH 0 /* the observer's discretization (default) */
#define GPIFTC_EULER 1
#define GPIFTC_INJECT_REFERENCE 0        /* tau_FTC added to the inner loop's reference, eq. (12) */
#define GPIFTC_INJECT_TORQUE 1           /* ... to its torque */
#define GPIFTC_OBSERVER_FTC_OUTPUT 0     /* observer input H^-1 tau_FTC, eq. (13) as written */
#define GPIFTC_OBSERVER_APPLIED_TORQUE 1 /* ... H^-1 (tau_applied - tau_n) */
#define GPIFTC_DETECT_ZHAT1 0            /* the detector compares |zhat1| with threshold (section 4.4) */
#define GPIFTC_DETECT_FAULT_ESTIMATE 1   /* ... the fault estimate |f_hat| [N m] (gpiftc/ftc.hpp) */

/* Return codes of *_init: GPIFTC_OK, or the block that refused its parameters. *_message then names
 * the field: on hosted builds with its value and what is wrong with it ("pd_plus.kp[0] must be
 * positive and finite, got -1"); with GPIFTC_NO_VSNPRINTF (bare metal, target.h) the field's name
 * alone, a string in flash ("pd_plus.kp"; a model parameter by its gpiftc_parameter_name(), "J"),
 * so that the firmware image holds no prose: the code says the block, the message the field. */
#define GPIFTC_OK 0
#define GPIFTC_ERROR_ARGUMENT 1   /* a NULL pointer, or an option out of range */
#define GPIFTC_ERROR_MODEL 2      /* the nominal model's parameters */
#define GPIFTC_ERROR_PD_PLUS 3    /* kp, kv */
#define GPIFTC_ERROR_SATURATION 4 /* tau_max */
#define GPIFTC_ERROR_FTC 5        /* zeta, omega_n, dt, the observer design or its matrices */
#define GPIFTC_ERROR_DETECTOR 6   /* threshold */
#define GPIFTC_ERROR_PREFILTER 7  /* the prefilter design or its matrices */

/* Status bits of *_step (the kernel's StepStatus, gpiftc/core.hpp, in the low 16 bits). */
#define GPIFTC_STEP_OK 0u
#define GPIFTC_STEP_NON_FINITE_INPUT (1u << 0)   /* NaN/inf measurement or reference: last torque held */
#define GPIFTC_STEP_DIVERGED (1u << 1)           /* the computed torque was not finite: last torque held */
#define GPIFTC_STEP_SATURATED (1u << 2)          /* |tau| exceeded tau_max on some joint (informative) */
#define GPIFTC_STEP_INVALID_CONTROLLER (1u << 3) /* init failed: zero torque */
#define GPIFTC_STEP_ALARM (1u << 16)             /* the detector's alarm: |signal| > threshold at this tick */

/* The fields of a config for scalar T, n joints, np model parameters. */
#define GPIFTC_C_CONFIG_FIELDS(T, n, np)                                                            \
  T model[np];           /* the nominal model alpha_0, in the order of gpiftc_parameter_name() */   \
  T kp[n], kv[n];        /* PD+ gains, eqs. (20)-(21) */                                            \
  T zeta[n], omega_n[n]; /* the FTC law, eq. (13) */                                                \
  T threshold[n];        /* fault detector on |zhat1| (section 4.4: 1) or |f_hat| [N m] */          \
  T tau_max[n];          /* actuator saturation; INFINITY disables it */                            \
  double dt;             /* sample time [s] */                                                      \
  int integrator;        /* GPIFTC_RK4 or GPIFTC_SEMI_IMPLICIT_EULER (the nominal model's) */       \
  int injection;         /* GPIFTC_INJECT_REFERENCE or GPIFTC_INJECT_TORQUE */                      \
  int observer_input;    /* GPIFTC_OBSERVER_FTC_OUTPUT or GPIFTC_OBSERVER_APPLIED_TORQUE */         \
  int detection;         /* GPIFTC_DETECT_ZHAT1 (0) or GPIFTC_DETECT_FAULT_ESTIMATE */              \
  int ftc_enabled;       /* 0: the inner loop alone */                                              \
  /* the observer design, eq. (4): order p and per joint lambda_{p+1} ... lambda_0 */               \
  int order;                                                                                        \
  double lambdas[n][GPIFTC_C_STATES];                                                               \
  int discretization; /* GPIFTC_ZOH or GPIFTC_EULER */                                              \
  /* the optional low-pass prefilter on e: order 0 (none), 1 or 2, cutoff [rad/s], damping */       \
  int prefilter_order;                                                                              \
  double prefilter_cutoff, prefilter_damping;                                                       \
  /* the discrete matrices of this design (read by *_init_discrete only), computed for matrices_dt, \
   * which must equal dt */                                                                         \
  double matrices_dt;                                                                               \
  T phi[n][GPIFTC_C_STATES][GPIFTC_C_STATES]; /* row-major, per joint */                            \
  T gamma_u[n][GPIFTC_C_STATES], gamma_y[n][GPIFTC_C_STATES];                                       \
  double spectral_radius; /* of phi, as computed on the host (informative) */                       \
  T prefilter_phi[2][2], prefilter_gamma[2];

typedef struct {
  GPIFTC_C_CONFIG_FIELDS(float, 1, 8)
} gpiftc_pendulum_f32_config;
typedef struct {
  GPIFTC_C_CONFIG_FIELDS(double, 1, 8)
} gpiftc_pendulum_f64_config;
typedef struct {
  GPIFTC_C_CONFIG_FIELDS(float, 2, 12)
} gpiftc_arm_f32_config;
typedef struct {
  GPIFTC_C_CONFIG_FIELDS(double, 2, 12)
} gpiftc_arm_f64_config;

/* The controller objects: opaque storage of a fixed size (c_api.cpp checks that the controller
 * fits). Every block keeps a construction status: 2 pointers each, or a formatted message of
 * GPIFTC_STATUS_MESSAGE_SIZE bytes on hosted builds (target.h). */
#if defined(GPIFTC_NO_VSNPRINTF)
#define GPIFTC_C_STATUS_BYTES (2 * sizeof(void*))
#else
#define GPIFTC_C_STATUS_BYTES (GPIFTC_STATUS_MESSAGE_SIZE + 16)
#endif
#define GPIFTC_C_STATUSES 17
/* The pendulum in float is the firmware case: its fixed part is 872 B on a 32-bit Cortex-M and
 * 880 B on a 64-bit host, 2 pointer sizes apart, so that the object stays within 1 KiB on the MCU
 * (1008 B, a multiple of its 16-byte alignment). The arm in double: 2264 B on a 32-bit target,
 * 2256 B on a 64-bit host (2400 B and 6880 B objects). */
#define GPIFTC_PENDULUM_F32_BYTES (864 + 2 * sizeof(void*) + GPIFTC_C_STATUSES * GPIFTC_C_STATUS_BYTES)
#define GPIFTC_PENDULUM_F64_BYTES (1472 + GPIFTC_C_STATUSES * GPIFTC_C_STATUS_BYTES)
#define GPIFTC_ARM_F32_BYTES (1312 + GPIFTC_C_STATUSES * GPIFTC_C_STATUS_BYTES)
#define GPIFTC_ARM_F64_BYTES (2272 - 2 * sizeof(void*) + GPIFTC_C_STATUSES * GPIFTC_C_STATUS_BYTES)

#if defined(__cplusplus)
#define GPIFTC_C_ALIGNED alignas(16)
#elif defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L
#define GPIFTC_C_ALIGNED _Alignas(16)
#else
#define GPIFTC_C_ALIGNED __attribute__((aligned(16)))
#endif
typedef struct {
  GPIFTC_C_ALIGNED unsigned char opaque[GPIFTC_PENDULUM_F32_BYTES];
} gpiftc_pendulum_f32;
typedef struct {
  GPIFTC_C_ALIGNED unsigned char opaque[GPIFTC_PENDULUM_F64_BYTES];
} gpiftc_pendulum_f64;
typedef struct {
  GPIFTC_C_ALIGNED unsigned char opaque[GPIFTC_ARM_F32_BYTES];
} gpiftc_arm_f32;
typedef struct {
  GPIFTC_C_ALIGNED unsigned char opaque[GPIFTC_ARM_F64_BYTES];
} gpiftc_arm_f64;

/* The functions of one controller type C (scalar T, config CFG):
 *   int  C_init(C*, const CFG*)             build from the design (discretizes the observer: expm)
 *   int  C_init_discrete(C*, const CFG*)    build from the config's phi, gamma_u, gamma_y (no expm);
 *                                           matrices of another design or dt are refused
 *   const char* C_message(const C*)         why init failed: the field (see GPIFTC_OK above; "" after
 *                                           a successful init)
 *   unsigned C_step(C*, q, dq, q_ref, dq_ref, ddq_ref, tau)   one tick: writes the applied torque
 *                                           tau[n], returns GPIFTC_STEP_* bits
 *   void C_reset(C*, q0, dq0)               back to time 0, the nominal model at (q0, dq0)
 *   void C_engage(C*, int on, double ramp_time)  bumpless on/off of the outer loop over ramp_time [s]
 *   void C_zhat1(const C*, T* out)          the lumped-perturbation estimate zhat1 (eq. 14), n entries */
#define GPIFTC_C_DECLARE(C, T, CFG)                                                                            \
  int C##_init(C* c, const CFG* config);                                                                       \
  int C##_init_discrete(C* c, const CFG* config);                                                              \
  const char* C##_message(const C* c);                                                                         \
  unsigned C##_step(C* c, const T* q, const T* dq, const T* q_ref, const T* dq_ref, const T* ddq_ref, T* tau); \
  void C##_reset(C* c, const T* q0, const T* dq0);                                                             \
  void C##_engage(C* c, int on, double ramp_time);                                                             \
  void C##_zhat1(const C* c, T* out);

GPIFTC_C_DECLARE(gpiftc_pendulum_f32, float, gpiftc_pendulum_f32_config)
GPIFTC_C_DECLARE(gpiftc_pendulum_f64, double, gpiftc_pendulum_f64_config)
GPIFTC_C_DECLARE(gpiftc_arm_f32, float, gpiftc_arm_f32_config)
GPIFTC_C_DECLARE(gpiftc_arm_f64, double, gpiftc_arm_f64_config)

/* Name of model parameter i of the pendulum (plant 0: L, M, m, N, J, g, B, Fc) or the arm
 * (plant 1: m1, m2, l1, lc1, lc2, I1, I2, g, B1, B2, Fc1, Fc2); "" out of range. */
const char* gpiftc_parameter_name(int plant, int i);
/* A short name of an init return code ("ok", "model", "pd_plus", ...). */
const char* gpiftc_error_name(int code);

#ifdef __cplusplus
}
#endif

#endif /* GPIFTC_C_API_H */
