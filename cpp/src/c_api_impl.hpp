// cpp/src/c_api_impl.hpp: what the two translation units of the C API share (c_api.cpp: building
// from host-computed matrices and the tick; c_api_design.cpp: building from the design, which
// links the discretization). Two objects, so that firmware calling only *_init_discrete links
// neither expm nor, through Eigen's product kernels, the heap.
#pragma once

#include <gpiftc/c_api.h>

#include <gpiftc/ftc.hpp>
#include <gpiftc/model/pendulum.hpp>
#include <gpiftc/model/planar_arm.hpp>
#include <gpiftc/pd_plus.hpp>

#include <cstring>
#include <new>

namespace gpiftc_c {

using namespace gpiftc;

using namespace gpiftc;

template <class Model>
using Controller = FtcController<Model, PdPlus<Model>, GPIFTC_C_MAX_ORDER>;

/// What a C controller object holds: the controller (once built) and why init refused.
template <class Model>
struct Slot {
  alignas(Controller<Model>) unsigned char storage[sizeof(Controller<Model>)];
  ConfigStatus status;
  bool built = false;
  Controller<Model>& controller() { return *std::launder(reinterpret_cast<Controller<Model>*>(storage)); }
  const Controller<Model>& controller() const {
    return *std::launder(reinterpret_cast<const Controller<Model>*>(storage));
  }
};

inline const char* const kErrorNames[] = {"ok",         "argument", "model",    "pd_plus",
                                          "saturation", "ftc",      "detector", "prefilter"};

/// Records a refused init. `lasting`: the message outlives this call (a block's message in flash).
inline int refuse(ConfigStatus& status, int code, const char* message, bool lasting) {
  status.ok = false;
#if defined(GPIFTC_NO_VSNPRINTF)
  status.message = lasting ? message : kErrorNames[code];
#else
  (void)lasting;
  std::strncpy(status.message, message, sizeof status.message - 1);
  status.message[sizeof status.message - 1] = '\0';
#endif
  return code;
}

#if GPIFTC_HAS_EXCEPTIONS
/// Whether s begins with prefix.
inline bool starts_with(const char* s, const char* prefix) {
  for (; *prefix; ++s, ++prefix)
    if (*s != *prefix) return false;
  return true;
}

/// The block a kernel message thrown by the controller's constructor comes from, by the field it
/// names first.
inline int code_of_message(const char* message) {
  if (starts_with(message, "detector.")) return GPIFTC_ERROR_DETECTOR;
  if (starts_with(message, "prefilter")) return GPIFTC_ERROR_PREFILTER;
  return GPIFTC_ERROR_FTC;  // "ftc.…" and "nominal_model.dt"
}
#endif

/// The model's parameters from config.model, in the order of parameter_name(): a model's
/// Parameters are its num_parameters scalars in that order (parameter_field(p, i) is the i-th,
/// cpp/tests/test_firmware_status.cpp), so one copy overwrites every default (no default values
/// linked, which the compiler cannot drop under a loop of parameter_field() calls).
template <class Model>
typename Model::Parameters model_parameters(const typename Model::Scalar* values) {
  using Parameters = typename Model::Parameters;
  static_assert(std::is_trivially_copyable_v<Parameters> &&
                    sizeof(Parameters) == Model::num_parameters * sizeof(typename Model::Scalar),
                "c_api_impl.hpp: a model's parameters are its num_parameters scalars");
  Parameters p;
  std::memcpy(static_cast<void*>(&p), values, sizeof p);  // a plain copy of trivially copyable scalars
  return p;
}

template <class T, int N>
Vec<T, N> vec(const T* v) {
  Vec<T, N> out;
  for (int i = 0; i < N; ++i) out(i) = v[i];
  return out;
}

/// Precomputed: the observer's and prefilter's matrices from the config (no expm linked); otherwise
/// the kernel discretizes the design (a compile-time choice, so that firmware links one path only).
template <bool Precomputed, class Model, class Config>
int build(Slot<Model>& s, const Config& cfg) {
  using T = typename Model::Scalar;
  constexpr int N = Model::dof;
  constexpr int S = GPIFTC_C_STATES;
  if (cfg.integrator != GPIFTC_RK4 && cfg.integrator != GPIFTC_SEMI_IMPLICIT_EULER)
    return refuse(s.status, GPIFTC_ERROR_ARGUMENT,
                  GPIFTC_FIELD_MESSAGE("integrator", " must be GPIFTC_RK4 or GPIFTC_SEMI_IMPLICIT_EULER"), true);
  if (cfg.injection != GPIFTC_INJECT_REFERENCE && cfg.injection != GPIFTC_INJECT_TORQUE)
    return refuse(s.status, GPIFTC_ERROR_ARGUMENT,
                  GPIFTC_FIELD_MESSAGE("injection", " must be GPIFTC_INJECT_REFERENCE or GPIFTC_INJECT_TORQUE"), true);
  if (cfg.observer_input != GPIFTC_OBSERVER_FTC_OUTPUT && cfg.observer_input != GPIFTC_OBSERVER_APPLIED_TORQUE)
    return refuse(
        s.status, GPIFTC_ERROR_ARGUMENT,
        GPIFTC_FIELD_MESSAGE("observer_input", " must be GPIFTC_OBSERVER_FTC_OUTPUT or GPIFTC_OBSERVER_APPLIED_TORQUE"),
        true);
  if (cfg.detection != GPIFTC_DETECT_ZHAT1 && cfg.detection != GPIFTC_DETECT_FAULT_ESTIMATE)
    return refuse(s.status, GPIFTC_ERROR_ARGUMENT,
                  GPIFTC_FIELD_MESSAGE("detection", " must be GPIFTC_DETECT_ZHAT1 or GPIFTC_DETECT_FAULT_ESTIMATE"),
                  true);
  if (cfg.discretization != GPIFTC_ZOH && cfg.discretization != GPIFTC_EULER)
    return refuse(s.status, GPIFTC_ERROR_ARGUMENT,
                  GPIFTC_FIELD_MESSAGE("discretization", " must be GPIFTC_ZOH or GPIFTC_EULER"), true);

  // Every block's parameters by aggregate initialization from the config: no default is formed
  // only to be overwritten (and linked for that).
  const typename Model::Parameters parameters = model_parameters<Model>(cfg.model);
  const PdPlusGains<T, N> pd_gains{vec<T, N>(cfg.kp), vec<T, N>(cfg.kv)};
  PerChannel<double, S, N> lambdas;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < S; ++j) lambdas(j, i) = cfg.lambdas[i][j];
  const FtcGains<T, N, GPIFTC_C_MAX_ORDER> gains{
      {vec<T, N>(cfg.zeta), vec<T, N>(cfg.omega_n), ObserverGains<N, GPIFTC_C_MAX_ORDER>{cfg.order, lambdas},
       cfg.discretization == GPIFTC_ZOH ? Discretization::zoh : Discretization::euler,
       cfg.observer_input == GPIFTC_OBSERVER_FTC_OUTPUT ? ObserverInput::law_output : ObserverInput::applied},
      cfg.injection == GPIFTC_INJECT_REFERENCE ? Injection::reference : Injection::torque,
      cfg.detection == GPIFTC_DETECT_ZHAT1 ? Detection::zhat1 : Detection::fault_estimate,
      vec<T, N>(cfg.threshold),
      PrefilterDesign{cfg.prefilter_order, cfg.prefilter_cutoff, cfg.prefilter_damping}};
  const Integrator integrator = cfg.integrator == GPIFTC_RK4 ? Integrator::rk4 : Integrator::semi_implicit_euler;

  int code = GPIFTC_ERROR_MODEL;
#if GPIFTC_HAS_EXCEPTIONS
  try {
#endif
    const Model model(parameters);
    if (!model.is_valid()) return refuse(s.status, code, model.status().message, true);
    code = GPIFTC_ERROR_PD_PLUS;
    const PdPlus<Model> pd(model, pd_gains);
    if (!pd.is_valid()) return refuse(s.status, code, pd.status().message, true);
    code = GPIFTC_ERROR_SATURATION;
    const Saturation<T, N> saturation(vec<T, N>(cfg.tau_max));
    if (!saturation.is_valid()) return refuse(s.status, code, saturation.status().message, true);
    code = GPIFTC_ERROR_FTC;
    Controller<Model>* c;
    if constexpr (Precomputed) {
      Eigen::Matrix<T, 2, 2> prefilter_phi;
      for (int r = 0; r < 2; ++r)
        for (int k = 0; k < 2; ++k) prefilter_phi(r, k) = cfg.prefilter_phi[r][k];
      FtcDiscretization<T, N, GPIFTC_C_MAX_ORDER> d{
          {},
          DiscretePrefilter<T>{gains.prefilter, cfg.matrices_dt, prefilter_phi,
                               Eigen::Matrix<T, 2, 1>(cfg.prefilter_gamma[0], cfg.prefilter_gamma[1])}};
      d.observer.gains = gains.observer;
      d.observer.dt = cfg.matrices_dt;
      d.observer.method = gains.discretization;
      d.observer.spectral_radius = cfg.spectral_radius;
      for (int i = 0; i < N; ++i)
        for (int r = 0; r < S; ++r) {
          for (int k = 0; k < S; ++k) d.observer.phi[i](r, k) = cfg.phi[i][r][k];
          d.observer.gamma_u(r, i) = cfg.gamma_u[i][r];
          d.observer.gamma_y(r, i) = cfg.gamma_y[i][r];
        }
      c = new (s.storage) Controller<Model>(model, pd, gains, d, saturation, cfg.dt, integrator, cfg.ftc_enabled != 0);
    } else {
      c = new (s.storage) Controller<Model>(model, pd, gains, saturation, cfg.dt, integrator, cfg.ftc_enabled != 0);
    }
    // Without exceptions every block was built; report the first that refused, in build order.
    const ConfigStatus* refused = &c->law().status();
    if (refused->ok) {
      code = GPIFTC_ERROR_DETECTOR;
      refused = &c->detector().status();
    }
    if (refused->ok) {
      code = GPIFTC_ERROR_PREFILTER;
      refused = &c->prefilter().status();
    }
    if (refused->ok) {
      code = GPIFTC_ERROR_FTC;
      refused = c->is_valid() ? nullptr : &c->status();
    }
    if (refused) {
      const int result = refuse(s.status, code, refused->ok ? "ftc: invalid controller" : refused->message, true);
      c->~Controller<Model>();
      return result;
    }
    s.built = true;
    return GPIFTC_OK;
#if GPIFTC_HAS_EXCEPTIONS
  } catch (const ConfigError& e) {
    return refuse(s.status, code == GPIFTC_ERROR_FTC ? code_of_message(e.what()) : code, e.what(), false);
  }
#endif
}

template <class Model, bool Precomputed, class C, class Config>
int init(C* c, const Config* cfg) {
  if (!c) return GPIFTC_ERROR_ARGUMENT;
  static_assert(sizeof(Slot<Model>) <= sizeof(C::opaque), "c_api.h: the object size is too small for this target");
  static_assert(alignof(Slot<Model>) <= 16, "c_api.h: the object alignment is too small for this target");
  auto* s = new (c->opaque) Slot<Model>;  // default-initialized: the storage is left as it is until built
  if (!cfg) return refuse(s->status, GPIFTC_ERROR_ARGUMENT, "config must not be NULL", true);
  return build<Precomputed>(*s, *cfg);
}

template <class Model, class C>
Slot<Model>* slot(C* c) {
  return c ? std::launder(reinterpret_cast<Slot<Model>*>(c->opaque)) : nullptr;
}
template <class Model, class C>
const Slot<Model>* slot(const C* c) {
  return c ? std::launder(reinterpret_cast<const Slot<Model>*>(c->opaque)) : nullptr;
}

template <class Model, class C, class T>
unsigned step(C* c, const T* q, const T* dq, const T* q_ref, const T* dq_ref, const T* ddq_ref, T* tau) {
  constexpr int N = Model::dof;
  Slot<Model>* s = slot<Model>(c);
  if (!s || !s->built || !q || !dq || !q_ref || !dq_ref || !ddq_ref || !tau) {
    if (tau)
      for (int i = 0; i < N; ++i) tau[i] = T(0);
    return GPIFTC_STEP_INVALID_CONTROLLER;
  }
  const Reference<T, N> ref{vec<T, N>(q_ref), vec<T, N>(dq_ref), vec<T, N>(ddq_ref)};
  const ControlOutput<T, N>& out = s->controller().step(vec<T, N>(q), vec<T, N>(dq), ref);
  for (int i = 0; i < N; ++i) tau[i] = out.tau_applied(i);
  return out.status | (out.alarm ? GPIFTC_STEP_ALARM : 0u);
}

template <class Model, class C, class T>
void reset(C* c, const T* q0, const T* dq0) {
  Slot<Model>* s = slot<Model>(c);
  if (s && s->built && q0 && dq0) s->controller().reset(vec<T, Model::dof>(q0), vec<T, Model::dof>(dq0));
}

template <class Model, class C>
void engage(C* c, int on, double ramp_time) {
  Slot<Model>* s = slot<Model>(c);
  if (s && s->built && ramp_time >= 0.0 && is_finite(ramp_time)) s->controller().set_engaged(on != 0, ramp_time);
}

template <class Model, class C, class T>
void zhat1(const C* c, T* out) {
  const Slot<Model>* s = slot<Model>(c);
  if (!out) return;
  for (int i = 0; i < Model::dof; ++i) out[i] = s && s->built ? s->controller().law().zhat1()(i) : T(0);
}

template <class Model, class C>
const char* message(const C* c) {
  const Slot<Model>* s = slot<Model>(c);
  return s ? s->status.message : "controller must not be NULL";
}

}  // namespace gpiftc_c
