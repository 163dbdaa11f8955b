#include "model/lu_kernels.hpp"

#include <cmath>
#include <utility>

namespace fivebar::model {

namespace {

// The loops of both kernels with the order n as a template argument: N > 0
// fixes it at compile time (the loops unrolled: at a mechanism's n of 2 to
// 4, the generic loops' bookkeeping cost several times their arithmetic; the
// five-bar ODE has 5 unknowns under a static law and 9 under the paper's
// compensator, where the fixed order takes a quarter off the kernels'
// instructions: docs/benchmarks.md),
// N = 0 takes it from n. The operations and their order are the same for
// every N, so the numbers are too (tests/ode/lu_kernels_test.cpp).
template <std::size_t N>
std::size_t factorize(double* a, std::size_t n_runtime, std::size_t* pivot) {
  const std::size_t n = N > 0 ? N : n_runtime;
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

template <std::size_t N>
void substitute(const double* lu, const std::size_t* pivot, std::size_t n_runtime, double* b) {
  const std::size_t n = N > 0 ? N : n_runtime;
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

}  // namespace

std::size_t lu_factorize_in_place(double* a, std::size_t n, std::size_t* pivot) {
  switch (n) {
    case 1: return factorize<1>(a, n, pivot);
    case 2: return factorize<2>(a, n, pivot);
    case 3: return factorize<3>(a, n, pivot);
    case 4: return factorize<4>(a, n, pivot);
    case 5: return factorize<5>(a, n, pivot);
    case 6: return factorize<6>(a, n, pivot);
    case 7: return factorize<7>(a, n, pivot);
    case 8: return factorize<8>(a, n, pivot);
    case 9: return factorize<9>(a, n, pivot);
    default: return factorize<0>(a, n, pivot);
  }
}

void lu_substitute_in_place(const double* lu, const std::size_t* pivot, std::size_t n, double* b) {
  switch (n) {
    case 1: return substitute<1>(lu, pivot, n, b);
    case 2: return substitute<2>(lu, pivot, n, b);
    case 3: return substitute<3>(lu, pivot, n, b);
    case 4: return substitute<4>(lu, pivot, n, b);
    case 5: return substitute<5>(lu, pivot, n, b);
    case 6: return substitute<6>(lu, pivot, n, b);
    case 7: return substitute<7>(lu, pivot, n, b);
    case 8: return substitute<8>(lu, pivot, n, b);
    case 9: return substitute<9>(lu, pivot, n, b);
    default: return substitute<0>(lu, pivot, n, b);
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
