#pragma once
/// The vector kernels and the dense linear solver IDA runs on, compiled with
/// fivebar's own flags.
///
/// Why: Debian 12's libsundials 6.4.1 is built without optimisation (its
/// functions keep every local on the stack; `gdb -batch -ex "disassemble
/// SUNDlsMat_denseGETRS"` shows it). On the paper's L = 800 run, callgrind
/// found 24 % of all instructions in the dense back-substitution and about
/// 35 % in the serial N_Vector operations (docs/benchmarks.md). The IDA
/// integrator itself is kept; only these two leaf parts are replaced:
///
/// - use_fast_vector_ops() swaps the hot operations of a serial N_Vector
///   (linear sums, scalings, weighted norms, the fused and vector-array
///   operations) for loops over the same data. The vector stays a serial
///   N_Vector (N_VGetArrayPointer, N_VClone and everything else unchanged),
///   and clones inherit the operations.
/// - make_dense_lu_solver() is a direct SUNLinearSolver for a SUNDenseMatrix:
///   LU with row pivoting in place and two triangular solves, in the loop
///   order of SUNDIALS' dense solver, so that the numbers are the same.
///
/// Both compute the same quantities as SUNDIALS' serial versions, up to the
/// order of floating-point operations (tests/dae/kernels_test.cpp compares
/// them operation by operation).

#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

namespace fivebar::dae {

/// Replaces the hot operations of the serial N_Vector v (made by
/// N_VNew_Serial) by fivebar's. Call before cloning v.
void use_fast_vector_ops(N_Vector v);

/// A dense LU linear solver of matrix type SUNDenseMatrix (n x n) for IDA's
/// matrix-based interface; SUNLinSolFree releases it. A zero pivot makes
/// setup return SUNLS_LUFACT_FAIL (recoverable: IDA retries with a smaller
/// step), as SUNDIALS' dense solver does. Null if it cannot be created.
SUNLinearSolver make_dense_lu_solver(SUNMatrix a, SUNContext ctx);

}  // namespace fivebar::dae
