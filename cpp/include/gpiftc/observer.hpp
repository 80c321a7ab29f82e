// gpiftc/observer.hpp: the GPI observer of eqs. (3)/(13), any order p, n channels.
//
// Per channel the state is x̂ = (ê₁, ê₂, ẑ₁, …, ẑ_p) (m = p + 2 entries) and
//   dx̂/dt = A_L x̂ + b u + L y,   A_L = S − L cᵀ,   L = (λ_{p+1}, …, λ₀)ᵀ,
// with y the measured signal (the error e), u the modelled input (H⁻¹τ), S the shift matrix,
// b = e₂, c = e₁. Its characteristic polynomial is eq. (4). It is discretized once, at
// construction, to x̂⁺ = Φ x̂ + Γ_u u + Γ_y y (forward Euler or exact zero-order hold).
//
// Tick order (predictor form): read the estimates (ê₂, ẑ₁, …) for this tick first, compute the
// control with them, then call update(y_k, u_k). docs/discrete-equations.md has the whole contract.
#pragma once

#include "expm.hpp"
#include "gains.hpp"

#ifndef GPIFTC_NO_EIGENSOLVER
#include <Eigen/Eigenvalues>
#endif

namespace gpiftc {

enum class Discretization { euler, zoh };

/// Observer design: order p and, per channel, the p+2 coefficients λ_{p+1} … λ₀ (highest first).
template <int N, int MaxOrder = 6>
struct ObserverGains {
  static constexpr int max_states = MaxOrder + 2;
  int order = 3;
  // One column per channel (a runtime-sized N: as many as the model has joints).
  PerChannel<double, max_states, N> coeffs = PerChannel<double, max_states, N>::Zero(max_states, initial_size<N>);

  int channels() const { return int(coeffs.cols()); }
  /// The same coefficients on every channel (n channels; a fixed N has N).
  static ObserverGains uniform(int order, const double* c, int n = initial_size<N>) {
    ObserverGains g;
    g.order = order;
    g.coeffs = PerChannel<double, max_states, N>::Zero(max_states, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < order + 2 && j < max_states; ++j) g.coeffs(j, i) = c[j];
    return g;
  }
  /// The paper's §4.3 design (p = 3): (s² + 2ζₒωₙₒ s + ωₙₒ²)² (s + pₒ), with ζₒ = 2, ωₙₒ = pₒ = 10.
  static ObserverGains paper(int n = initial_size<N>) { return uniform(3, detail::kPaperObserver.c, n); }
  static ObserverGains paper(double zeta_o, double omega_o = 10.0, double p_o = 10.0, int n = initial_size<N>) {
    double c[5];
    paper_observer_coefficients(zeta_o, omega_o, p_o, c);
    return uniform(3, c, n);
  }
};

/// The discrete observer of one design at one dt: x̂⁺ = Φ x̂ + Γ_u u + Γ_y y per channel, padded to
/// MaxOrder + 2 like GpiObserver's own. GpiObserver::discrete() returns it; computed on a host, it
/// builds the same observer on firmware with no expm and no double-precision arithmetic.
template <class T, int N, int MaxOrder = 6>
struct DiscreteObserver {
  static constexpr int max_states = MaxOrder + 2;
  ObserverGains<N, MaxOrder> gains;  // the design the matrices were computed from
  double dt = 0.0;
  Discretization method = Discretization::zoh;
  double spectral_radius = std::numeric_limits<double>::quiet_NaN();  // ρ(Φ), as computed on the host
  Eigen::Matrix<T, max_states, max_states> phi[capacity<N>];
  PerChannel<T, max_states, N> gamma_u = PerChannel<T, max_states, N>::Zero(max_states, initial_size<N>);
  PerChannel<T, max_states, N> gamma_y = gamma_u;
  DiscreteObserver() {
    for (auto& p : phi) p.setZero();
  }
};

namespace detail {
/// a b + c as Eigen's packet multiply-add computes it: fused where Eigen's products use FMA.
template <class T>
T madd(T a, T b, T c) {
#if defined(EIGEN_VECTORIZE_FMA)
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

/// dst = src entry by entry, for matrices of one size (dst sized already): one short loop (an Eigen assignment of a
/// fixed-size matrix is unrolled, a struct copy a call to memcpy).
template <class M>
void copy_entries(M& dst, const M& src) {
  for (Eigen::Index k = 0; k < src.size(); ++k) dst.data()[k] = src.data()[k];
}

template <int N, int MaxOrder>
bool same_design(const ObserverGains<N, MaxOrder>& a, const ObserverGains<N, MaxOrder>& b) {
  if (a.order != b.order || a.channels() != b.channels()) return false;
  for (int i = 0; i < a.channels(); ++i)
    for (int j = 0; j < MaxOrder + 2; ++j)
      if (!same_bits(a.coeffs(j, i), b.coeffs(j, i))) return false;
  return true;
}
}  // namespace detail

template <class T, int N, int MaxOrder = 6>
class GpiObserver {
 public:
  static constexpr int max_states = MaxOrder + 2;
  using Gains = ObserverGains<N, MaxOrder>;
  using Discrete = DiscreteObserver<T, N, MaxOrder>;
  using State = PerChannel<T, max_states, N>;
  using VecN = Vec<T, N>;

  GpiObserver() { status_.fail("observer: default-constructed, no gains"); }

  /// With raise_on_error = false an invalid design leaves is_valid() false instead of throwing
  /// (for blocks that own an observer and report its message under their own name).
  GpiObserver(const Gains& gains, double dt, Discretization method = Discretization::zoh, bool raise_on_error = true) {
    stamp(gains, dt, method);
    m_.gamma_u = m_.gamma_y = State::Zero(max_states, channels());
    m_.spectral_radius = 0.0;
    validate();
    if (raise_on_error) detail::raise_if_failed(status_);
    if (status_.ok) {
      discretize();
      m_.dt = dt;
    }
  }

  /// The same observer from matrices computed elsewhere (discrete() of one built from the same
  /// gains, dt and method, on a host): no discretization. Matrices made for another design or dt,
  /// non-finite entries or a non-zero padding beyond (p+2)×(p+2) are refused; the design itself is
  /// not re-checked (it was where the matrices were made).
  GpiObserver(const Gains& gains, double dt, Discretization method, const Discrete& d, bool raise_on_error = true) {
    stamp(gains, dt, method);
    for (int i = 0; i < capacity<N>; ++i) detail::copy_entries(m_.phi[i], d.phi[i]);
    m_.gamma_u.resize(max_states, d.gamma_u.cols());
    m_.gamma_y.resize(max_states, d.gamma_y.cols());
    detail::copy_entries(m_.gamma_u, d.gamma_u);
    detail::copy_entries(m_.gamma_y, d.gamma_y);
    m_.spectral_radius = d.spectral_radius;
    validate_matrices();
    if (status_.ok && !(detail::same_bits(d.dt, dt) && d.method == method && detail::same_design(d.gains, gains)))
      status_.fail(GPIFTC_FIELD_MESSAGE("observer: the precomputed matrices", " are not those of this design and dt"));
    if (raise_on_error) detail::raise_if_failed(status_);
    if (status_.ok)
      m_.dt = dt;
    else
      clear_matrices();
  }
  /// The fixed part (design, dt, Φ, Γ_u, Γ_y), to build the same observer, or many, without expm.
  /// An invalid observer's has a NaN dt, so that no observer accepts it.
  const Discrete& discrete() const { return m_; }

  const ConfigStatus& status() const { return status_; }
  bool is_valid() const { return status_.ok; }
  int order() const { return m_.gains.order; }
  int channels() const { return m_.gains.channels(); }
  int states() const { return m_.gains.order + 2; }
  double dt() const { return dt_; }
  Discretization discretization() const { return m_.method; }
  const Gains& gains() const { return m_.gains; }

  /// Largest |eigenvalue| of Φ over the channels: the discrete observer is stable iff < 1.
  double spectral_radius() const { return m_.spectral_radius; }
  /// ZOH is stable by construction; Euler iff ρ(Φ) < 1 (unknown, false, under GPIFTC_NO_EIGENSOLVER).
  bool discrete_stable() const { return status_.ok && (m_.method == Discretization::zoh || m_.spectral_radius < 1.0); }

  void reset() {
    x_.setZero();
    finite_ = padding_finite_ = true;
  }
  void reset(const State& x) {
    x_ = x;
    const int m = states() < max_states ? (states() > 0 ? states() : 0) : max_states;
    padding_finite_ = all_finite(x_.bottomRows(max_states - m));
    finite_ = padding_finite_ && all_finite(x_.topRows(m));
  }
  const State& state() const { return x_; }
  /// Whether every entry of x̂ is finite (kept by reset() and update(), which touches only the
  /// design's rows).
  bool state_finite() const { return finite_; }

  VecN e1() const { return x_.row(0).transpose(); }
  VecN e2() const { return x_.row(1).transpose(); }
  /// ẑ_j, j = 1 … p (ẑ₁ is the estimate of the lumped perturbation, eq. 14).
  VecN z(int j) const { return x_.row(1 + j).transpose(); }

  /// x̂_{k+1} = Φ x̂_k + Γ_u u_k + Γ_y y_k. No allocation, no branches on data. A design of fewer
  /// than max_states states is updated by the kernel of its exact size (chosen once per call by
  /// the order, not by data): the (p+2)×(p+2) block only, the padding rows left at zero. With
  /// GPIFTC_PADDED_OBSERVER (target.h) it is update_padded().
  void update(const VecN& y, const VecN& u) {
#if defined(GPIFTC_PADDED_OBSERVER)
    update_padded(y, u);
#else
    switch (states()) {
      case 3:
        return update_exact<3>(y, u);
      case 4:
        return update_exact<4>(y, u);
      case 5:
        return update_exact<5>(y, u);
      case 6:
        return update_exact<6>(y, u);
      case 7:
        return update_exact<7>(y, u);
      default:
        return update_exact<max_states>(y, u);
    }
#endif
  }
  /// The same update as one product over the whole padded matrices (the padding rows get ±0):
  /// the same values as update() in the design's rows, bit for bit.
  void update_padded(const VecN& y, const VecN& u) { update_exact<max_states>(y, u); }

  /// The continuous error matrix A_L of channel i (m×m block of the padded matrix).
  Eigen::Matrix<double, max_states, max_states> error_matrix(int i) const {
    Eigen::Matrix<double, max_states, max_states> a = Eigen::Matrix<double, max_states, max_states>::Zero();
    const int m = states() < max_states ? (states() > 0 ? states() : 0) : max_states;  // invalid designs stay in bounds
    for (int r = 0; r + 1 < m; ++r) a(r, r + 1) = 1.0;
    for (int r = 0; r < m; ++r) a(r, 0) -= m_.gains.coeffs(r, i);
    return a;
  }
  /// Discrete matrices of channel i (padded to max_states; rows/cols ≥ states() are zero).
  Eigen::Matrix<T, max_states, max_states> phi(int i) const { return m_.phi[i]; }
  Eigen::Matrix<T, max_states, 1> gamma_u(int i) const { return m_.gamma_u.col(i); }
  Eigen::Matrix<T, max_states, 1> gamma_y(int i) const { return m_.gamma_y.col(i); }

 private:
  /// update() for M = p + 2 states. The padded size is Eigen's product as before. A smaller M forms
  /// each row r as that product does in a vectorized build, so that the values are the same: Φ(r, 0) x̂₀,
  /// then Φ(r, j) x̂_j added in column order with Eigen's multiply-add (one rounding where Eigen's
  /// packets have FMA), then + Γ_u u + Γ_y y. The padding only added zero products.
  template <int M>
  void update_exact(const VecN& y, const VecN& u) {
    if constexpr (M > max_states) {
      return;  // not a valid design of this MaxOrder (refused at construction)
    } else if constexpr (M == max_states) {
      for (int i = 0; i < channels(); ++i) {
        const Eigen::Matrix<T, max_states, 1> next =
            m_.phi[i].lazyProduct(x_.col(i)) + m_.gamma_u.col(i) * u(i) + m_.gamma_y.col(i) * y(i);
        x_.col(i) = next;
      }
      finite_ = all_finite(x_);
    } else {
      using Rows = std::make_integer_sequence<int, M>;
      bool finite = padding_finite_;  // the padding rows are left as they are
      for (int i = 0; i < channels(); ++i) {
        T acc[M];
        first_column(acc, m_.phi[i], x_(0, i), Rows());
        add_columns(acc, m_.phi[i], i, Rows());
        finite = finish(acc, i, u(i), y(i), Rows()) && finite;
      }
      finite_ = finite;
    }
  }
  template <int M, int... R>
  static void first_column(T (&acc)[M], const Eigen::Matrix<T, max_states, max_states>& phi, T x0,
                           std::integer_sequence<int, R...>) {
    ((acc[R] = phi(R, 0) * x0), ...);
  }
  template <int M, int... R>
  static void add_column(T (&acc)[M], const Eigen::Matrix<T, max_states, max_states>& phi, int j, T xj,
                         std::integer_sequence<int, R...>) {
    ((acc[R] = detail::madd(phi(R, j), xj, acc[R])), ...);
  }
  template <int M, int... J>
  void add_columns(T (&acc)[M], const Eigen::Matrix<T, max_states, max_states>& phi, int i,
                   std::integer_sequence<int, J...>) const {
    ((J > 0 ? add_column(acc, phi, J, x_(J, i), std::make_integer_sequence<int, M>()) : void()), ...);
  }
  /// Writes channel i's new state; whether it is finite.
  template <int M, int... R>
  bool finish(const T (&acc)[M], int i, T u, T y, std::integer_sequence<int, R...>) {
    ((x_(R, i) = acc[R] + m_.gamma_u(R, i) * u + m_.gamma_y(R, i) * y), ...);
    return all_finite_values(x_(R, i)...);
  }

  /// The design of the fixed part; its dt is set only once the matrices are known to be valid.
  void stamp(const Gains& gains, double dt, Discretization method) {
    m_.gains = gains;
    m_.method = method;
    m_.dt = std::numeric_limits<double>::quiet_NaN();
    dt_ = dt;
    x_ = State::Zero(max_states, gains.channels());  // at rest, as reset() leaves it
    finite_ = padding_finite_ = true;
  }
  void clear_matrices() {
    for (auto& phi : m_.phi) phi.setZero();
    m_.gamma_u.setZero();
    m_.gamma_y.setZero();
  }

  void validate() {
    const int p = m_.gains.order;
    if (p < 1 || p > MaxOrder) {
      status_.fail(GPIFTC_FIELD_MESSAGE("observer.order", " must be in 1..%d, got %d"), MaxOrder, p);
      return;
    }
    if (!(dt_ > 0.0) || !is_finite(dt_))
      status_.fail(GPIFTC_FIELD_MESSAGE("observer.dt", " must be positive and finite, got %g"), dt_);
    if (channels() > capacity<N>) status_.fail("observer: %d channels, at most %d", channels(), capacity<N>);
    for (int i = 0; i < channels() && status_.ok; ++i) {
      double c[max_states];
      for (int j = 0; j < p + 2; ++j) {
        c[j] = m_.gains.coeffs(j, i);
        if (!is_finite(c[j])) {
          status_.fail("observer.lambda[channel %d][%d] must be finite, got %g", i, j, c[j]);
          return;
        }
      }
      if (!is_hurwitz(c, p + 2))
        status_.fail(
            "observer gains of channel %d are not Hurwitz: s^%d + %g s^%d + ... + %g has a root with "
            "non-negative real part",
            i, p + 2, c[0], p + 1, c[p + 1]);
    }
  }

  void validate_matrices() {
    const int p = m_.gains.order;
    if (p < 1 || p > MaxOrder) {
      status_.fail(GPIFTC_FIELD_MESSAGE("observer.order", " must be in 1..%d, got %d"), MaxOrder, p);
      return;
    }
    if (!detail::positive_finite_bits(dt_))
      status_.fail(GPIFTC_FIELD_MESSAGE("observer.dt", " must be positive and finite, got %g"), dt_);
    if (m_.gamma_u.cols() != channels() || m_.gamma_y.cols() != channels())
      status_.fail(GPIFTC_FIELD_MESSAGE("observer: the precomputed matrices", " have %d channels, the design %d"),
                   int(m_.gamma_u.cols()), channels());
    for (int i = 0; i < channels() && status_.ok; ++i)
      for (int r = 0; r < max_states; ++r) {  // row r of [Φ Γ_u Γ_y]
        const bool in_block = r < p + 2;
        bool ok = is_finite(m_.gamma_u(r, i)) && is_finite(m_.gamma_y(r, i)) &&
                  (in_block || (m_.gamma_u(r, i) == T(0) && m_.gamma_y(r, i) == T(0)));
        for (int c = 0; c < max_states; ++c)
          ok = ok && is_finite(m_.phi[i](r, c)) && ((in_block && c < p + 2) || m_.phi[i](r, c) == T(0));
        if (!ok) {
          status_.fail(GPIFTC_FIELD_MESSAGE("observer matrices",
                                            " of channel %d, row %d: entries must be finite, "
                                            "and zero outside the (p+2)x(p+2) block"),
                       i, r);
          return;
        }
      }
  }

  // The chain's coefficients grow like ω^(r+1) (λ₀ ~ ω^m), so A_L is discretized in the scaled
  // coordinates x̃_r = x_r / c^r, c = λ₀^(1/m), where every entry is O(c): the matrix
  // exponential and the eigenvalues are then accurate to rounding (Φ = D Φ̃ D⁻¹, Γ = D Γ̃).
  void discretize() {
    using Sq = Eigen::Matrix<double, max_states, max_states>;
    using Aug = Eigen::Matrix<double, max_states + 2, max_states + 2>;
    const int m = states() < max_states ? states() : max_states;  // only called on valid designs
    m_.spectral_radius = 0.0;
    for (int i = 0; i < channels(); ++i) {
      const Sq a = error_matrix(i);
      const double c = std::pow(m_.gains.coeffs(m - 1, i), 1.0 / m);
      double d[max_states];
      for (int r = 0; r < max_states; ++r) d[r] = r < m ? std::pow(c, r) : 1.0;
      Sq a_s = Sq::Zero();
      for (int r = 0; r < m; ++r)
        for (int j = 0; j < m; ++j) a_s(r, j) = a(r, j) * d[j] / d[r];
      Sq phi_s = Sq::Zero();
      Eigen::Matrix<double, max_states, 1> gu_s = Eigen::Matrix<double, max_states, 1>::Zero();
      Eigen::Matrix<double, max_states, 1> gy_s = Eigen::Matrix<double, max_states, 1>::Zero();
      if (m_.method == Discretization::euler) {
        phi_s = Sq::Identity() + dt_ * a_s;
        for (int r = m; r < max_states; ++r) phi_s(r, r) = 0.0;
        gu_s(1) = dt_ / d[1];
        for (int r = 0; r < m; ++r) gy_s(r) = dt_ * m_.gains.coeffs(r, i) / d[r];
      } else {
        // exp([[Ã, b̃, L̃], [0, 0, 0]] dt) = [[Φ̃, Γ̃_u, Γ̃_y], [0, I]]
        Aug z = Aug::Zero();
        z.template topLeftCorner<max_states, max_states>() = a_s;
        z(1, max_states) = 1.0 / d[1];
        for (int r = 0; r < m; ++r) z(r, max_states + 1) = m_.gains.coeffs(r, i) / d[r];
        const Aug e = expm<max_states + 2>(Aug(z * dt_));
        phi_s.topLeftCorner(m, m) = e.topLeftCorner(m, m);
        gu_s.head(m) = e.col(max_states).head(m);
        gy_s.head(m) = e.col(max_states + 1).head(m);
      }
      Sq phi = Sq::Zero();
      Eigen::Matrix<double, max_states, 1> gu = Eigen::Matrix<double, max_states, 1>::Zero(), gy = gu;
      if (m_.method == Discretization::euler) {  // exact as written: Φ = I + dt A_L, Γ = dt [b L]
        for (int r = 0; r < m; ++r) {
          for (int j = 0; j < m; ++j) phi(r, j) = (r == j ? 1.0 : 0.0) + dt_ * a(r, j);
          gy(r) = dt_ * m_.gains.coeffs(r, i);
        }
        gu(1) = dt_;
      } else {
        for (int r = 0; r < m; ++r) {
          for (int j = 0; j < m; ++j) phi(r, j) = d[r] * phi_s(r, j) / d[j];
          gu(r) = d[r] * gu_s(r);
          gy(r) = d[r] * gy_s(r);
        }
      }
      m_.phi[i] = phi.template cast<T>();
      m_.gamma_u.col(i) = gu.template cast<T>();
      m_.gamma_y.col(i) = gy.template cast<T>();
      // Φ̃ is similar to Φ; its padding rows/columns are zero and add only zero eigenvalues.
#ifndef GPIFTC_NO_EIGENSOLVER
      const double rho = Eigen::EigenSolver<Sq>(phi_s, false).eigenvalues().cwiseAbs().maxCoeff();
#else
      // Small targets: no eigen solver (~7 KiB of Cortex-M4 code); ρ is reported as NaN ("not
      // computed"). ZOH maps the validated Hurwitz poles inside the unit circle (ρ < 1 always);
      // check an Euler design on the host before flashing it.
      const double rho = std::numeric_limits<double>::quiet_NaN();
#endif
      if (!(rho <= m_.spectral_radius)) m_.spectral_radius = rho;
    }
  }

  Discrete m_;  // the model: design, dt, Φ, Γ_u, Γ_y (fixed after construction)
  double dt_ = 0.0;
  ConfigStatus status_;
  State x_;                     // the data: x̂, per channel (sized by stamp())
  bool finite_ = true;          // every entry of x_ is finite
  bool padding_finite_ = true;  // the rows beyond the design's are (update() leaves them as they are)
};

/// The discrete observer of one design at one dt (expm once), to build any number of observers,
/// GPI controllers or FTC controllers from: GpiObserver(gains, dt, method, d) and the constructors
/// that take it. ConfigError on an invalid design (with -fno-exceptions: matrices that every
/// observer refuses).
template <class T, int N, int MaxOrder>
DiscreteObserver<T, N, MaxOrder> discretize_observer(const ObserverGains<N, MaxOrder>& gains, double dt,
                                                     Discretization method = Discretization::zoh) {
  return GpiObserver<T, N, MaxOrder>(gains, dt, method).discrete();
}

}  // namespace gpiftc
