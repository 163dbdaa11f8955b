#include "dae/kernels.hpp"

#include <algorithm>
#include <cmath>
#include <new>
#include <utility>
#include <vector>

#include <sunmatrix/sunmatrix_dense.h>

namespace fivebar::dae {
namespace {

// ---- vector operations: the semantics of SUNDIALS' serial N_Vector ----

double* data(N_Vector v) { return NV_DATA_S(v); }
sunindextype length(N_Vector v) { return NV_LENGTH_S(v); }

void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

void constant(double c, N_Vector z) { std::fill(data(z), data(z) + length(z), c); }

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] * yd[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(double c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = c * xd[i];
}

void abs_values(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = std::abs(xd[i]);
}

void inverse(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = 1.0 / xd[i];
}

void add_const(N_Vector x, double b, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = xd[i] + b;
}

double dot(N_Vector x, N_Vector y) {
  const double *xd = data(x), *yd = data(y);
  double sum = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

double max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}

double min_value(N_Vector x) {
  const double* xd = data(x);
  double m = xd[0];
  for (sunindextype i = 1, n = length(x); i < n; ++i) m = std::min(m, xd[i]);
  return m;
}

double weighted_square_sum(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  double sum = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    const double p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

/// Only the components with id > 0 count (IDA's algebraic mask).
double weighted_square_sum_masked(N_Vector x, N_Vector w, N_Vector id) {
  const double *xd = data(x), *wd = data(w), *idd = data(id);
  double sum = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    if (idd[i] > 0.0) {
      const double p = xd[i] * wd[i];
      sum += p * p;
    }
  }
  return sum;
}

double wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / static_cast<double>(length(x)));
}

double wrms_norm_masked(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(weighted_square_sum_masked(x, w, id) / static_cast<double>(length(x)));
}

/// z = sum_i c_i X_i; X[0] may be z itself.
int linear_combination(int nvec, double* c, N_Vector* x, N_Vector z) {
  double* zd = data(z);
  const sunindextype n = length(z);
  if (x[0] == z) {
    if (c[0] != 1.0) {
      for (sunindextype j = 0; j < n; ++j) zd[j] *= c[0];
    }
  } else {
    const double* x0 = data(x[0]);
    for (sunindextype j = 0; j < n; ++j) zd[j] = c[0] * x0[j];
  }
  for (int i = 1; i < nvec; ++i) {
    const double* xi = data(x[i]);
    const double ci = c[i];
    for (sunindextype j = 0; j < n; ++j) zd[j] += ci * xi[j];
  }
  return 0;
}

/// Z_i = a_i x + Y_i; Y_i may be Z_i.
int scale_add_multi(int nvec, double* a, N_Vector x, N_Vector* y, N_Vector* z) {
  const double* xd = data(x);
  const sunindextype n = length(x);
  for (int i = 0; i < nvec; ++i) {
    const double* yd = data(y[i]);
    double* zd = data(z[i]);
    for (sunindextype j = 0; j < n; ++j) zd[j] = a[i] * xd[j] + yd[j];
  }
  return 0;
}

int linear_sum_array(int nvec, double a, N_Vector* x, double b, N_Vector* y, N_Vector* z) {
  for (int i = 0; i < nvec; ++i) linear_sum(a, x[i], b, y[i], z[i]);
  return 0;
}

int scale_array(int nvec, double* c, N_Vector* x, N_Vector* z) {
  for (int i = 0; i < nvec; ++i) scale(c[i], x[i], z[i]);
  return 0;
}

int const_array(int nvec, double c, N_Vector* z) {
  for (int i = 0; i < nvec; ++i) constant(c, z[i]);
  return 0;
}

int wrms_norm_array(int nvec, N_Vector* x, N_Vector* w, double* norms) {
  for (int i = 0; i < nvec; ++i) norms[i] = wrms_norm(x[i], w[i]);
  return 0;
}

int wrms_norm_masked_array(int nvec, N_Vector* x, N_Vector* w, N_Vector id, double* norms) {
  for (int i = 0; i < nvec; ++i) norms[i] = wrms_norm_masked(x[i], w[i], id);
  return 0;
}

// ---- dense LU linear solver ----
//
// The loops of SUNDIALS' own dense LU (row pivoting by the largest
// magnitude, the multipliers scaled by the pivot's reciprocal, column-
// oriented updates; the triangular solves in the same order), so that an
// integration gives the same numbers with either solver, to the last bit
// on the same compiler flags (tests/dae/kernels_test.cpp). Eigen's LU, a
// blocked and vectorised variant, rounds differently, and IDA's Newton and
// step-size decisions are sensitive enough to that for the step sequence
// of the paper's run to change (1359 -> 1107 steps at L = 20).

struct DenseLu {
  explicit DenseLu(sunindextype size) : n(size), pivots(static_cast<std::size_t>(size)) {}
  sunindextype n;
  std::vector<sunindextype> pivots;
  sunindextype last_flag = SUNLS_SUCCESS;
};

DenseLu& content(SUNLinearSolver s) { return *static_cast<DenseLu*>(s->content); }

/// LU of the column-major n x n matrix a in place; 0, or k + 1 for a zero pivot in column k.
sunindextype factor(double* a, sunindextype n, sunindextype* pivots) {
  for (sunindextype k = 0; k < n; ++k) {
    double* col_k = a + k * n;
    sunindextype l = k;
    for (sunindextype i = k + 1; i < n; ++i) {
      if (std::abs(col_k[i]) > std::abs(col_k[l])) l = i;
    }
    pivots[k] = l;
    if (col_k[l] == 0.0) return k + 1;
    if (l != k) {
      for (sunindextype j = 0; j < n; ++j) std::swap(a[j * n + l], a[j * n + k]);
    }
    const double mult = 1.0 / col_k[k];
    for (sunindextype i = k + 1; i < n; ++i) col_k[i] *= mult;
    for (sunindextype j = k + 1; j < n; ++j) {
      double* col_j = a + j * n;
      const double a_kj = col_j[k];
      if (a_kj != 0.0) {
        for (sunindextype i = k + 1; i < n; ++i) col_j[i] -= a_kj * col_k[i];
      }
    }
  }
  return 0;
}

/// Solves with the factors of factor(), b overwritten by the solution.
void substitute(const double* a, sunindextype n, const sunindextype* pivots, double* b) {
  for (sunindextype k = 0; k < n; ++k) {
    if (pivots[k] != k) std::swap(b[k], b[pivots[k]]);
  }
  for (sunindextype k = 0; k < n - 1; ++k) {
    const double* col_k = a + k * n;
    const double bk = b[k];
    for (sunindextype i = k + 1; i < n; ++i) b[i] -= col_k[i] * bk;
  }
  for (sunindextype k = n - 1; k > 0; --k) {
    const double* col_k = a + k * n;
    b[k] /= col_k[k];
    const double bk = b[k];
    for (sunindextype i = 0; i < k; ++i) b[i] -= col_k[i] * bk;
  }
  b[0] /= a[0];
}

SUNLinearSolver_Type lu_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID lu_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int lu_initialize(SUNLinearSolver s) {
  content(s).last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

int lu_setup(SUNLinearSolver s, SUNMatrix a) {
  DenseLu& c = content(s);
  // in place, as SUNDIALS' dense solver: IDA rebuilds the matrix before every setup
  c.last_flag = factor(SUNDenseMatrix_Data(a), c.n, c.pivots.data());
  return c.last_flag == 0 ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
}

int lu_solve(SUNLinearSolver s, SUNMatrix a, N_Vector x, N_Vector b, double /*tol*/) {
  DenseLu& c = content(s);
  double* xd = N_VGetArrayPointer(x);
  const double* bd = N_VGetArrayPointer(b);
  if (xd != bd) std::copy(bd, bd + c.n, xd);
  substitute(SUNDenseMatrix_Data(a), c.n, c.pivots.data(), xd);
  c.last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

sunindextype lu_last_flag(SUNLinearSolver s) { return content(s).last_flag; }

int lu_space(SUNLinearSolver s, long* real_words, long* int_words) {
  *real_words = 0;  // the factors live in the matrix
  *int_words = static_cast<long>(content(s).n);
  return SUNLS_SUCCESS;
}

int lu_free(SUNLinearSolver s) {
  if (s == nullptr) return SUNLS_SUCCESS;
  delete static_cast<DenseLu*>(s->content);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

}  // namespace

void use_fast_vector_ops(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = prod;
  ops->nvdiv = div;
  ops->nvscale = scale;
  ops->nvabs = abs_values;
  ops->nvinv = inverse;
  ops->nvaddconst = add_const;
  ops->nvdotprod = dot;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwrmsnormmask = wrms_norm_masked;
  ops->nvmin = min_value;
  ops->nvdotprodlocal = dot;
  ops->nvmaxnormlocal = max_norm;
  ops->nvminlocal = min_value;
  ops->nvwsqrsumlocal = weighted_square_sum;
  ops->nvwsqrsummasklocal = weighted_square_sum_masked;
  // the fused and vector-array operations: IDA uses them when present
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
  ops->nvlinearsumvectorarray = linear_sum_array;
  ops->nvscalevectorarray = scale_array;
  ops->nvconstvectorarray = const_array;
  ops->nvwrmsnormvectorarray = wrms_norm_array;
  ops->nvwrmsnormmaskvectorarray = wrms_norm_masked_array;
}

SUNLinearSolver make_dense_lu_solver(SUNMatrix a, SUNContext ctx) {
  if (a == nullptr || SUNMatGetID(a) != SUNMATRIX_DENSE || SUNDenseMatrix_Rows(a) != SUNDenseMatrix_Columns(a)) {
    return nullptr;
  }
  SUNLinearSolver s = SUNLinSolNewEmpty(ctx);
  if (s == nullptr) return nullptr;
  try {
    s->content = new DenseLu(SUNDenseMatrix_Rows(a));
  } catch (const std::bad_alloc&) {
    SUNLinSolFreeEmpty(s);
    return nullptr;
  }
  s->ops->gettype = lu_type;
  s->ops->getid = lu_id;
  s->ops->initialize = lu_initialize;
  s->ops->setup = lu_setup;
  s->ops->solve = lu_solve;
  s->ops->lastflag = lu_last_flag;
  s->ops->space = lu_space;
  s->ops->free = lu_free;
  return s;
}

}  // namespace fivebar::dae
