#include "model/lu_kernels.hpp"

#include <cmath>
#include <utility>

namespace fivebar::model {

std::size_t lu_factorize_in_place(double* a, std::size_t n, std::size_t* pivot) {
  std::size_t singular = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t p = i;
    double largest = std::abs(a[i * n + i]);
    for (std::size_t r = i + 1; r < n; ++r) {
      const double v = std::abs(a[r * n + i]);
      if (v > largest) {
        largest = v;
        p = r;
      }
    }
    if (a[p * n + i] != 0.0) {
      if (p != i) {
        pivot[i] = p;
        for (std::size_t k = 0; k < n; ++k) std::swap(a[p * n + k], a[i * n + k]);
      }
      const double reciprocal = 1.0 / a[i * n + i];
      for (std::size_t r = i + 1; r < n; ++r) a[r * n + i] *= reciprocal;
    } else if (singular == 0) {
      singular = i + 1;
    }
    const double* row_i = a + i * n;
    for (std::size_t r = i + 1; r < n; ++r) {
      double* row_r = a + r * n;
      const double l = row_r[i];
      for (std::size_t k = i + 1; k < n; ++k) row_r[k] -= l * row_i[k];
    }
  }
  return singular;
}

void lu_substitute_in_place(const double* lu, const std::size_t* pivot, std::size_t n, double* b) {
  for (std::size_t i = 0; i < n; ++i) {
    if (pivot[i] != i) std::swap(b[i], b[pivot[i]]);
  }
  for (std::size_t i = 0; i < n; ++i) {  // unit lower: L y = P b
    const double* row = lu + i * n;
    double t = b[i];
    for (std::size_t k = 0; k < i; ++k) t -= row[k] * b[k];
    b[i] = t;
  }
  for (std::size_t i = n; i-- > 0;) {  // upper: U x = y
    const double* row = lu + i * n;
    double t = b[i];
    for (std::size_t k = i + 1; k < n; ++k) t -= row[k] * b[k];
    b[i] = t / row[i];
  }
}

void add_scaled_identity_in_place(double* a, std::size_t n, double c) {
  // c I_ij is c * 1 on the diagonal and c * 0 off it (+0 for c > 0, which
  // turns a -0 entry into +0, as uBLAS's sum does)
  const double on = c * 1.0, off = c * 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double* row = a + i * n;
    for (std::size_t j = 0; j < i; ++j) row[j] += off;
    row[i] += on;
    for (std::size_t j = i + 1; j < n; ++j) row[j] += off;
  }
}

}  // namespace fivebar::model
