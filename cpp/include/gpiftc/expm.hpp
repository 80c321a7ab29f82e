// gpiftc/expm.hpp: matrix exponential of a small fixed-size matrix (scaling and squaring with a
// Taylor series), used once at construction for the exact zero-order-hold discretization.
#pragma once

#include <Eigen/Dense>

namespace gpiftc {

template <int M>
Eigen::Matrix<double, M, M> expm(const Eigen::Matrix<double, M, M>& a) {
  using Matrix = Eigen::Matrix<double, M, M>;
  const double norm = a.cwiseAbs().rowwise().sum().maxCoeff();  // ∞-norm
  int squarings = 0;
  double scale = 1.0;
  while (norm * scale > 0.25 && squarings < 64) {
    scale *= 0.5;
    ++squarings;
  }
  const Matrix x = a * scale;
  Matrix term = Matrix::Identity();
  Matrix sum = Matrix::Identity();
  for (int k = 1; k <= 20; ++k) {  // ‖x‖ ≤ 1/4: the remainder is below 1e-25
    term = (term * x) / double(k);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = (sum * sum).eval();
  return sum;
}

}  // namespace gpiftc
