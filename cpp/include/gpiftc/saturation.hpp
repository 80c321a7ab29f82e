// gpiftc/saturation.hpp: actuator saturation |τ_i| ≤ τ_max,i (§4.4: 4.48 N m). ∞ disables it.
#pragma once

#include "core.hpp"

namespace gpiftc {

template <class T, int N>
class Saturation {
 public:
  using VecN = Vec<T, N>;
  Saturation() : limit_(filled<VecN>(infinity<T>())) {}
  /// No limit on any of n joints.
  explicit Saturation(int n) : limit_(VecN::Constant(n, infinity<T>())) {}
  explicit Saturation(const VecN& limit) : limit_(limit) {
    for (int i = 0; i < int(limit_.size()); ++i)
      if (!(limit_(i) > T(0)))  // NaN fails too
        status_.fail(GPIFTC_FIELD_MESSAGE("saturation.tau_max", "[%d] must be positive (inf disables it), got %g"), i,
                     double(limit_(i)));
    detail::raise_if_failed(status_);
  }
  const ConfigStatus& status() const { return status_; }
  bool is_valid() const { return status_.ok; }
  const VecN& limit() const { return limit_; }

  VecN apply(const VecN& tau) const { return tau.cwiseMax(-limit_).cwiseMin(limit_); }
  bool saturates(const VecN& tau) const { return (tau.cwiseAbs().array() > limit_.array()).any(); }

 private:
  VecN limit_;
  ConfigStatus status_;
};

}  // namespace gpiftc
