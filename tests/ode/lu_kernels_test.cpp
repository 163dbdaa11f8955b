// Compiled as C++17, like ode/dense_stepper.cpp: it includes Boost 1.74's
// uBLAS, which does not compile as C++20 (tests/CMakeLists.txt).
//
// fivebar's LU kernels against uBLAS's own lu_factorize and lu_substitute,
// bit for bit. uBLAS runs here on storage types other than rosenbrock4's
// (std::vector storage), so these calls reach uBLAS's generic templates,
// not the specialisations of dense_stepper.cpp.
#include "model/lu_kernels.hpp"

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <boost/numeric/ublas/lu.hpp>
#include <boost/numeric/ublas/matrix.hpp>
#include <boost/numeric/ublas/vector.hpp>
#include <gtest/gtest.h>

namespace fivebar::model {
namespace {

namespace ublas = boost::numeric::ublas;
using Matrix = ublas::matrix<double, ublas::row_major, std::vector<double>>;
using Vector = ublas::vector<double, std::vector<double>>;
using Permutation = ublas::permutation_matrix<std::size_t, std::vector<std::size_t>>;

struct Case {
  std::vector<double> a;  // row-major n x n
  std::vector<double> b;
};

/// uBLAS's factors, pivots, singular index and solution for one case.
void ublas_solve(const Case& c, std::size_t n, std::vector<double>* lu, std::vector<std::size_t>* pivot,
                 std::size_t* singular, std::vector<double>* x) {
  Matrix m(n, n);
  std::copy(c.a.begin(), c.a.end(), m.data().begin());
  Permutation pm(n);  // the identity
  *singular = ublas::lu_factorize(m, pm);
  Vector v(n);
  std::copy(c.b.begin(), c.b.end(), v.begin());
  if (*singular == 0) ublas::lu_substitute(m, pm, v);
  lu->assign(m.data().begin(), m.data().end());
  pivot->resize(n);
  for (std::size_t i = 0; i < n; ++i) (*pivot)[i] = pm(i);
  x->assign(v.begin(), v.end());
}

void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0) << what;
}

void check(const Case& c, std::size_t n) {
  std::vector<double> lu_ref, x_ref;
  std::vector<std::size_t> pivot_ref;
  std::size_t singular_ref = 0;
  ublas_solve(c, n, &lu_ref, &pivot_ref, &singular_ref, &x_ref);
  std::vector<double> lu = c.a, x = c.b;
  std::vector<std::size_t> pivot(n);
  for (std::size_t i = 0; i < n; ++i) pivot[i] = i;
  const std::size_t singular = lu_factorize_in_place(lu.data(), n, pivot.data());
  EXPECT_EQ(singular, singular_ref);
  EXPECT_EQ(pivot, pivot_ref);
  expect_same_bits(lu, lu_ref, "factors");
  if (singular == 0) {
    lu_substitute_in_place(lu.data(), pivot.data(), n, x.data());
    expect_same_bits(x, x_ref, "solution");
  }
}

TEST(LuKernels, SameBitsAsUblasOnRandomSystems) {
  // the sizes rosenbrock4 meets (5 + controller states: 5 to 13), those of
  // a mechanism's dependent block (1 to 4), every order the kernels fix at
  // compile time (1 to 9) and beyond it;
  // entries over twelve decades, as in I / (gamma h) - J of the L = 800 run
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-6, 6);
  for (std::size_t n : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u, 9u, 10u, 13u, 20u}) {
    for (int trial = 0; trial < 200; ++trial) {
      Case c;
      for (std::size_t k = 0; k < n * n; ++k) c.a.push_back(mantissa(rng) * std::pow(10.0, decade(rng)));
      for (std::size_t k = 0; k < n; ++k) c.b.push_back(mantissa(rng));
      check(c, n);
    }
  }
}

TEST(LuKernels, SameBitsAsUblasOnTiesZerosAndSingularMatrices) {
  const std::size_t n = 4;
  // equal magnitudes in a column: the first such row is the pivot
  check({{1, 2, 3, 4, -1, 5, 6, 7, 1, 8, 9, 1, -1, 2, 3, 5}, {1, 2, 3, 4}}, n);
  // a zero column: singular at column 2, the update goes on regardless
  check({{1, 0, 3, 4, 2, 0, 6, 7, 3, 0, 9, 1, 4, 0, 3, 5}, {1, 2, 3, 4}}, n);
  // already triangular, no swap
  check({{4, 1, 2, 3, 0, 3, 1, 2, 0, 0, 2, 1, 0, 0, 0, 1}, {1, -2, 3, -4}}, n);
  // the W row of the ODE plant's matrix: a column with one entry
  check({{5, 0, 0, 0, 1e8, 1, 0, 0, -3e8, 2, 7, 0, 0, 0, 0, 1e4}, {1, 2, 3, 4}}, n);
}

TEST(LuKernels, ScaledIdentitySameBitsAsUblas) {
  // rosenbrock4's m += c * identity_matrix(n) after m *= -1: entries of
  // either sign (negative zeros among them, which uBLAS's sum with +0 turns
  // positive), c over the step sizes of the L = 800 run
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-6, 8);
  for (std::size_t n : {1u, 2u, 5u, 9u, 13u}) {
    for (int trial = 0; trial < 100; ++trial) {
      std::vector<double> a;
      for (std::size_t k = 0; k < n * n; ++k) a.push_back(k % 7 == 3 ? -0.0 : mantissa(rng) * std::pow(10.0, decade(rng)));
      const double c = std::abs(mantissa(rng)) * std::pow(10.0, decade(rng));
      Matrix m(n, n);
      std::copy(a.begin(), a.end(), m.data().begin());
      m += c * ublas::identity_matrix<double>(n);
      add_scaled_identity_in_place(a.data(), n, c);
      expect_same_bits(a, std::vector<double>(m.data().begin(), m.data().end()), "I c - J");
    }
  }
}

}  // namespace
}  // namespace fivebar::model
