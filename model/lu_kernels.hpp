#pragma once
/// LU kernels compiled as plain loops over a row-major array: odeint's
/// rosenbrock4 runs on them, and so does model::SmallLu, the factors of a
/// mechanism's dependent block and reduced mass matrix (at their sizes,
/// 2 x 2 to 12 x 12, Eigen's dynamic-size LU and triangular solves spent
/// more on dispatch than on arithmetic: docs/benchmarks.md).
///
/// Why: rosenbrock4 factors I / (gamma h) - J and solves with it six times
/// per step through uBLAS's lu_factorize and lu_substitute, whose generic
/// expression code took 20 % of the instructions of the paper's L = 800 run
/// on the ODE plant (callgrind, docs/benchmarks.md). dense_stepper.cpp
/// specialises those two uBLAS functions for the exact matrix, permutation
/// and vector types rosenbrock4 uses, and the specialisations call these.
/// The operations are uBLAS's, in its order (pivot: the first row of the
/// largest magnitude; the column below the pivot scaled by its reciprocal;
/// the rank-one update; the permutation applied as uBLAS's successive row
/// swaps; both triangular solves as inner products in increasing column
/// order), so the numbers are the same to the bit
/// (tests/ode/lu_kernels_test.cpp compares them with uBLAS's own).

#include <cstddef>

namespace fivebar::model {

/// LU with partial pivoting of the n x n row-major matrix a, in place (unit
/// lower factor below the diagonal, upper on and above it). pivot must hold
/// the identity on entry (as uBLAS's permutation_matrix); pivot[i] becomes
/// the row swapped with row i at step i (left as it is when row i stays). Returns
/// 0, or 1 + the first column without a non-zero pivot (uBLAS's convention).
std::size_t lu_factorize_in_place(double* a, std::size_t n, std::size_t* pivot);

/// Solves A x = b in place in b, from the factors and pivots of lu_factorize_in_place.
void lu_substitute_in_place(const double* lu, const std::size_t* pivot, std::size_t n, double* b);

/// a += c I for the n x n row-major matrix a: every entry a_ij + c I_ij, as
/// uBLAS evaluates `m += c * identity_matrix(n)` (rosenbrock4's forming of
/// I / (gamma h) - J once per step). Why: uBLAS evaluates that expression
/// through a temporary matrix and sparse-style iterators whose index
/// arithmetic (an integer division per entry) was 9 % of a basin-L sweep's
/// time (perf, docs/benchmarks.md); the entries are the same to the bit
/// (tests/ode/lu_kernels_test.cpp).
void add_scaled_identity_in_place(double* a, std::size_t n, double c);

}  // namespace fivebar::model
