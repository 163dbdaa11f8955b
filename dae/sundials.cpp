#include "dae/sundials.hpp"

#include "dae/kernels.hpp"

#include <string>

#include <ida/ida_ls.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace fivebar::dae {

void check_ida(int flag, const char* function) {
  if (flag >= 0) return;
  const char* name = IDAGetReturnFlagName(flag);
  std::string text = std::string(function) + " failed: " + (name ? name : "unknown flag") + " (" +
                     std::to_string(flag) + ")";
  // IDAGetReturnFlagName returns memory the caller owns.
  free(const_cast<char*>(name));  // NOLINT: C API contract
  throw SundialsError(text);
}

void check_created(const void* object, const char* what) {
  if (object == nullptr) throw SundialsError(std::string("SUNDIALS could not create ") + what);
}

namespace detail {
void ContextDeleter::operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
void VectorDeleter::operator()(_generic_N_Vector* v) const { N_VDestroy(v); }
void MatrixDeleter::operator()(_generic_SUNMatrix* m) const { SUNMatDestroy(m); }
void LinearSolverDeleter::operator()(_generic_SUNLinearSolver* s) const { SUNLinSolFree(s); }
void IdaDeleter::operator()(void* mem) const { IDAFree(&mem); }
}  // namespace detail

IdaWorkspace::IdaWorkspace(int size, bool fivebar_kernels) {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw SundialsError("SUNContext_Create failed");
  context.reset(ctx);
  const auto n = static_cast<sunindextype>(size);
  y.reset(N_VNew_Serial(n, ctx));
  check_created(y.get(), "N_Vector y");
  if (fivebar_kernels) use_fast_vector_ops(y.get());  // before the clones, which copy the operations
  yp.reset(N_VClone(y.get()));
  check_created(yp.get(), "N_Vector yp");
  id.reset(N_VClone(y.get()));
  check_created(id.get(), "N_Vector id");
  atol.reset(N_VClone(y.get()));
  check_created(atol.get(), "N_Vector atol");
  jacobian.reset(SUNDenseMatrix(n, n, ctx));
  check_created(jacobian.get(), "dense SUNMatrix");
  linear_solver.reset(fivebar_kernels ? make_dense_lu_solver(jacobian.get(), ctx)
                                      : SUNLinSol_Dense(y.get(), jacobian.get(), ctx));
  check_created(linear_solver.get(), "dense SUNLinearSolver");
  ida.reset(IDACreate(ctx));
  check_created(ida.get(), "IDA memory");
}

}  // namespace fivebar::dae
