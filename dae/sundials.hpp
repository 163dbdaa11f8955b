#pragma once
/// RAII ownership of the SUNDIALS objects one IDA integration needs, and the
/// single checker every IDA call goes through.
///
/// Declaration order in IdaWorkspace is destruction order reversed: the
/// SUNContext is declared first, so it is destroyed last, after everything
/// created from it. All types are movable, not copyable.

#include <memory>
#include <stdexcept>
#include <string>

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

// The same gate as cmake/sundials_version.cmake, for a build that bypasses
// the CMake package: the calls here are SUNDIALS 6's.
#if !defined(SUNDIALS_VERSION_MAJOR) || SUNDIALS_VERSION_MAJOR != 6
#error "fivebar is written for the SUNDIALS 6 API (6.4 or a later 6.x)"
#endif

namespace fivebar::dae {

/// A SUNDIALS call failed for a reason that is not a numerical outcome of the
/// run (bad argument, memory): names the function and the flag.
class SundialsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws SundialsError("<function> failed: <IDA flag name> (<flag>)") when flag < 0.
void check_ida(int flag, const char* function);

/// Throws SundialsError when a SUNDIALS constructor returned null.
void check_created(const void* object, const char* what);

namespace detail {
struct ContextDeleter {
  void operator()(SUNContext ctx) const;
};
struct VectorDeleter {
  void operator()(_generic_N_Vector* v) const;
};
struct MatrixDeleter {
  void operator()(_generic_SUNMatrix* m) const;
};
struct LinearSolverDeleter {
  void operator()(_generic_SUNLinearSolver* s) const;
};
struct IdaDeleter {
  void operator()(void* mem) const;
};
}  // namespace detail

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, detail::ContextDeleter>;
using VectorPtr = std::unique_ptr<_generic_N_Vector, detail::VectorDeleter>;
using MatrixPtr = std::unique_ptr<_generic_SUNMatrix, detail::MatrixDeleter>;
using LinearSolverPtr = std::unique_ptr<_generic_SUNLinearSolver, detail::LinearSolverDeleter>;
using IdaPtr = std::unique_ptr<void, detail::IdaDeleter>;

/// Everything one dense-matrix IDA integration of `size` unknowns owns.
/// With fivebar_kernels the vectors run fivebar's vector operations and the
/// linear solver is fivebar's dense LU (dae/kernels.hpp); otherwise
/// SUNDIALS' serial vector and dense solver as built.
struct IdaWorkspace {
  IdaWorkspace(int size, bool fivebar_kernels);

  ContextPtr context;          ///< declared first: destroyed last
  VectorPtr y;                 ///< unknowns
  VectorPtr yp;                ///< their time derivatives
  VectorPtr id;                ///< 1 differential, 0 algebraic (IDASetId)
  VectorPtr atol;              ///< per-component absolute tolerances
  MatrixPtr jacobian;          ///< dense size x size
  LinearSolverPtr linear_solver;
  IdaPtr ida;                  ///< declared last: destroyed first
};

}  // namespace fivebar::dae
