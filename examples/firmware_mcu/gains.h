/* Written by gpiftc export-firmware from f1.toml: every constant of the scenario's controller
 * (FTC around PD+ on the pendulum, float, dt = 0.0001 s), with the observer's
 * discrete matrices computed on the host. Build it with
 *   gpiftc_pendulum_f32_init_discrete(&controller, &gpiftc_config);
 * (C99; regenerate rather than edit: phi, gamma_u, gamma_y belong to lambdas and dt). */
#ifndef GPIFTC_CONFIG_H
#define GPIFTC_CONFIG_H

#include <math.h>

#include <gpiftc/c_api.h>

static const gpiftc_pendulum_f32_config gpiftc_config = {
    .model = {0.24, 0.0883, 0.05, 26.0, 0.0079, 9.8, 0.0, 0.0},  /* nominal model alpha_0: L, M, m, N, J, g, B, Fc */
    .kp = {100.0}, .kv = {50.0},  /* PD+, eqs. (20)-(21) */
    .zeta = {10.0}, .omega_n = {60.0},  /* FTC law, eq. (13) */
    .threshold = {1.0},  /* detector on |zhat1| */
    .tau_max = {4.48},  /* saturation [N m] */
    .dt = 0.0001,  /* [s] */
    .integrator = GPIFTC_RK4,
    .injection = GPIFTC_INJECT_REFERENCE,
    .observer_input = GPIFTC_OBSERVER_FTC_OUTPUT,
    .detection = GPIFTC_DETECT_ZHAT1,
    .ftc_enabled = 1,
    .order = 3,  /* observer order p */
    .lambdas = {{90.0, 2600.0, 26000.0, 90000.0, 100000.0}},  /* lambda_{p+1} ... lambda_0 per joint, eq. (4) */
    .discretization = GPIFTC_ZOH,
    .prefilter_order = 0, .prefilter_cutoff = 100.0, .prefilter_damping = 0.7071067811865476,
    .matrices_dt = 0.0001,
    .phi = {{{0.9910274522240309, 9.955091547198081e-05, 4.985022892769126e-09, 1.6629212460166218e-13, 4.159174299864527e-18}, {-0.2589620057890692, 0.9999870346165093, 9.999956753232999e-05, 4.999989183983275e-09, 1.6666645028865e-13}, {-2.5887724709610618, -0.00012962556191912887, 0.9999999956760304, 9.999999989185398e-05, 4.999999997836455e-09}, {-8.960080894767549, -0.0004486686895616816, -1.496670713157958e-08, 0.9999999999996256, 9.999999999999252e-05}, {-9.955091547198082, -0.0004985022892769126, -1.6629212460166217e-08, -4.1591742998645273e-13, 1.0}}},
    .gamma_u = {{4.9850228927691266e-09, 9.999956753232999e-05, -4.323969573651047e-09, -1.4966707131579577e-08, -1.6629212460166217e-08}},
    .gamma_y = {{0.008972547775969047, 0.2589620057890692, 2.5887724709610618, 8.960080894767549, 9.955091547198082}},
    .spectral_radius = 0.999732086948414,
    .prefilter_phi = {{0.0, 0.0}, {0.0, 0.0}}, .prefilter_gamma = {0.0, 0.0},
};

#endif /* GPIFTC_CONFIG_H */
