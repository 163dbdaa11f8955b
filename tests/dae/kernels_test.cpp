// fivebar's vector operations and dense LU (dae/kernels.hpp) against
// SUNDIALS' own serial vector and dense solver, which are the reference:
// the same quantities in the same order of operations, so the results are
// expected to agree to a few units in the last place (EXPECT_DOUBLE_EQ,
// 4 ulps); the LU is also checked against its defining property A x = b.
#include "dae/kernels.hpp"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "controller/output_feedback.hpp"
#include "dae/dae_plant.hpp"
#include "dae/sundials.hpp"
#include "support/configurations.hpp"

namespace fivebar::dae {
namespace {

constexpr sunindextype kSize = 13;  // the ggl system with the compensator

class KernelsTest : public ::testing::Test {
 protected:
  KernelsTest() {
    SUNContext ctx = nullptr;
    SUNContext_Create(nullptr, &ctx);
    context_.reset(ctx);
    reference_.reset(N_VNew_Serial(kSize, ctx));
    fast_.reset(N_VNew_Serial(kSize, ctx));
    use_fast_vector_ops(fast_.get());
  }

  /// A fresh pair of vectors (reference ops, fivebar ops) with the same random contents.
  std::pair<VectorPtr, VectorPtr> random_pair(double lo = -3.0, double hi = 3.0) {
    VectorPtr a(N_VClone(reference_.get())), b(N_VClone(fast_.get()));
    std::uniform_real_distribution<double> u(lo, hi);
    for (sunindextype i = 0; i < kSize; ++i) NV_Ith_S(a.get(), i) = NV_Ith_S(b.get(), i) = u(rng_);
    return {std::move(a), std::move(b)};
  }

  static void expect_same(N_Vector ref, N_Vector fast) {
    for (sunindextype i = 0; i < kSize; ++i) EXPECT_DOUBLE_EQ(NV_Ith_S(fast, i), NV_Ith_S(ref, i)) << "component " << i;
  }

  std::mt19937 rng_{20261217};
  ContextPtr context_;
  VectorPtr reference_, fast_;
};

TEST_F(KernelsTest, ClonesKeepFivebarsOperationsAndTheSerialLayout) {
  VectorPtr clone(N_VClone(fast_.get()));
  EXPECT_EQ(clone->ops->nvlinearsum, fast_->ops->nvlinearsum);
  EXPECT_NE(clone->ops->nvlinearsum, reference_->ops->nvlinearsum);
  EXPECT_EQ(N_VGetVectorID(clone.get()), SUNDIALS_NVEC_SERIAL);
  EXPECT_EQ(N_VGetLength(clone.get()), kSize);
}

TEST_F(KernelsTest, ElementwiseOperationsMatchTheSerialVector) {
  auto [xr, xf] = random_pair();
  auto [yr, yf] = random_pair(0.5, 2.0);  // away from zero: divisions
  auto [zr, zf] = random_pair();
  N_VLinearSum(0.7, xr.get(), -1.3, yr.get(), zr.get());
  N_VLinearSum(0.7, xf.get(), -1.3, yf.get(), zf.get());
  expect_same(zr.get(), zf.get());
  N_VLinearSum(1.0, xr.get(), 2.5, zr.get(), zr.get());  // in place, z = x + 2.5 z
  N_VLinearSum(1.0, xf.get(), 2.5, zf.get(), zf.get());
  expect_same(zr.get(), zf.get());
  N_VProd(xr.get(), yr.get(), zr.get()), N_VProd(xf.get(), yf.get(), zf.get());
  expect_same(zr.get(), zf.get());
  N_VDiv(xr.get(), yr.get(), zr.get()), N_VDiv(xf.get(), yf.get(), zf.get());
  expect_same(zr.get(), zf.get());
  N_VScale(-4.25, xr.get(), zr.get()), N_VScale(-4.25, xf.get(), zf.get());
  expect_same(zr.get(), zf.get());
  N_VAbs(xr.get(), zr.get()), N_VAbs(xf.get(), zf.get());
  expect_same(zr.get(), zf.get());
  N_VInv(yr.get(), zr.get()), N_VInv(yf.get(), zf.get());
  expect_same(zr.get(), zf.get());
  N_VAddConst(xr.get(), 0.125, zr.get()), N_VAddConst(xf.get(), 0.125, zf.get());
  expect_same(zr.get(), zf.get());
  N_VConst(3.5, zr.get()), N_VConst(3.5, zf.get());
  expect_same(zr.get(), zf.get());
}

TEST_F(KernelsTest, ReductionsMatchTheSerialVector) {
  auto [xr, xf] = random_pair();
  auto [wr, wf] = random_pair(0.1, 10.0);
  auto [idr, idf] = random_pair();
  for (sunindextype i = 0; i < kSize; ++i) NV_Ith_S(idr.get(), i) = NV_Ith_S(idf.get(), i) = i % 3 == 1 ? 0.0 : 1.0;
  EXPECT_DOUBLE_EQ(N_VDotProd(xf.get(), wf.get()), N_VDotProd(xr.get(), wr.get()));
  EXPECT_DOUBLE_EQ(N_VMaxNorm(xf.get()), N_VMaxNorm(xr.get()));
  EXPECT_DOUBLE_EQ(N_VMin(xf.get()), N_VMin(xr.get()));
  EXPECT_DOUBLE_EQ(N_VWrmsNorm(xf.get(), wf.get()), N_VWrmsNorm(xr.get(), wr.get()));
  EXPECT_DOUBLE_EQ(N_VWrmsNormMask(xf.get(), wf.get(), idf.get()), N_VWrmsNormMask(xr.get(), wr.get(), idr.get()));
  // the mask really masks: with every component masked out the norm is 0
  N_VConst(0.0, idf.get());
  EXPECT_EQ(N_VWrmsNormMask(xf.get(), wf.get(), idf.get()), 0.0);
}

TEST_F(KernelsTest, FusedOperationsEqualTheirDefinitionsInTermsOfLinearSums) {
  // The reference vector has no fused operations: SUNDIALS then computes
  // them from N_VScale / N_VLinearSum, which is their definition.
  auto [x0r, x0f] = random_pair();
  auto [x1r, x1f] = random_pair();
  auto [x2r, x2f] = random_pair();
  auto [zr, zf] = random_pair();
  double c[3] = {0.5, -2.0, 1.75};
  N_Vector xr[3] = {x0r.get(), x1r.get(), x2r.get()}, xf[3] = {x0f.get(), x1f.get(), x2f.get()};
  ASSERT_EQ(N_VLinearCombination(3, c, xr, zr.get()), 0);
  ASSERT_EQ(N_VLinearCombination(3, c, xf, zf.get()), 0);
  expect_same(zr.get(), zf.get());
  xr[0] = zr.get(), xf[0] = zf.get();  // in place: z = c0 z + c1 x1 + c2 x2
  ASSERT_EQ(N_VLinearCombination(3, c, xr, zr.get()), 0);
  ASSERT_EQ(N_VLinearCombination(3, c, xf, zf.get()), 0);
  expect_same(zr.get(), zf.get());

  N_Vector yr[2] = {x1r.get(), x2r.get()}, yf[2] = {x1f.get(), x2f.get()};
  ASSERT_EQ(N_VScaleAddMulti(2, c, x0r.get(), yr, yr), 0);  // in place, Y_i = c_i x + Y_i
  ASSERT_EQ(N_VScaleAddMulti(2, c, x0f.get(), yf, yf), 0);
  expect_same(x1r.get(), x1f.get());
  expect_same(x2r.get(), x2f.get());

  N_Vector ar[1] = {x0r.get()}, af[1] = {x0f.get()}, br[1] = {x1r.get()}, bf[1] = {x1f.get()}, outr[1] = {zr.get()},
           outf[1] = {zf.get()};
  ASSERT_EQ(N_VLinearSumVectorArray(1, -0.3, ar, 1.1, br, outr), 0);
  ASSERT_EQ(N_VLinearSumVectorArray(1, -0.3, af, 1.1, bf, outf), 0);
  expect_same(zr.get(), zf.get());
}

/// A random, well-conditioned n x n system with the structure's scale
/// spread (rows of 1 and of 1e6, as the multipliers' rows).
std::vector<double> random_matrix(std::mt19937& rng, sunindextype n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> a(static_cast<std::size_t>(n * n));
  for (sunindextype j = 0; j < n; ++j) {
    for (sunindextype i = 0; i < n; ++i) {
      a[static_cast<std::size_t>(j * n + i)] = (i == j ? 4.0 : 0.0) + u(rng) * (i % 4 == 0 ? 1e6 : 1.0);
    }
  }
  return a;
}

TEST_F(KernelsTest, DenseLuSolvesAsSundialsDenseSolverDoes) {
  SUNContext ctx = context_.get();
  MatrixPtr ar(SUNDenseMatrix(kSize, kSize, ctx)), af(SUNDenseMatrix(kSize, kSize, ctx));
  LinearSolverPtr reference(SUNLinSol_Dense(reference_.get(), ar.get(), ctx));
  LinearSolverPtr fast(make_dense_lu_solver(af.get(), ctx));
  ASSERT_NE(fast, nullptr);
  EXPECT_EQ(SUNLinSolGetType(fast.get()), SUNLINEARSOLVER_DIRECT);
  ASSERT_EQ(SUNLinSolInitialize(fast.get()), SUNLS_SUCCESS);
  ASSERT_EQ(SUNLinSolInitialize(reference.get()), SUNLS_SUCCESS);
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<double> a = random_matrix(rng_, kSize);
    std::copy(a.begin(), a.end(), SUNDenseMatrix_Data(ar.get()));
    std::copy(a.begin(), a.end(), SUNDenseMatrix_Data(af.get()));
    ASSERT_EQ(SUNLinSolSetup(reference.get(), ar.get()), SUNLS_SUCCESS);
    ASSERT_EQ(SUNLinSolSetup(fast.get(), af.get()), SUNLS_SUCCESS);
    auto [br, bf] = random_pair();
    VectorPtr xr(N_VClone(reference_.get())), xf(N_VClone(fast_.get()));
    ASSERT_EQ(SUNLinSolSolve(reference.get(), ar.get(), xr.get(), br.get(), 0.0), SUNLS_SUCCESS);
    ASSERT_EQ(SUNLinSolSolve(fast.get(), af.get(), xf.get(), bf.get(), 0.0), SUNLS_SUCCESS);
    expect_same(xr.get(), xf.get());
    // independent of SUNDIALS: the residual of A x = b, to round-off of
    // the largest row (1e6) times the condition (~1e2 here)
    for (sunindextype i = 0; i < kSize; ++i) {
      double r = -NV_Ith_S(bf.get(), i);
      for (sunindextype j = 0; j < kSize; ++j) r += a[static_cast<std::size_t>(j * kSize + i)] * NV_Ith_S(xf.get(), j);
      EXPECT_LT(std::abs(r), 1e6 * 1e2 * 1e-15) << "row " << i;
    }
  }
}

TEST_F(KernelsTest, ASingularMatrixIsARecoverableSetupFailureNamingTheColumn) {
  SUNContext ctx = context_.get();
  MatrixPtr a(SUNDenseMatrix(kSize, kSize, ctx));
  LinearSolverPtr fast(make_dense_lu_solver(a.get(), ctx));
  std::vector<double> m = random_matrix(rng_, kSize);
  for (sunindextype i = 0; i < kSize; ++i) m[static_cast<std::size_t>(4 * kSize + i)] = 0.0;  // column 4 zero
  std::copy(m.begin(), m.end(), SUNDenseMatrix_Data(a.get()));
  EXPECT_EQ(SUNLinSolSetup(fast.get(), a.get()), SUNLS_LUFACT_FAIL);
  EXPECT_EQ(SUNLinSolLastFlag(fast.get()), 5);  // as SUNDIALS: the 1-based column
}

TEST_F(KernelsTest, RefusesAMatrixThatIsNotSquareDense) {
  MatrixPtr a(SUNDenseMatrix(kSize, kSize + 1, context_.get()));
  EXPECT_EQ(make_dense_lu_solver(a.get(), context_.get()), nullptr);
  EXPECT_EQ(make_dense_lu_solver(nullptr, context_.get()), nullptr);
}

TEST(DaePlantKernels, ThePaperRunTakesTheSameStepsToTheSameStateWithEitherKernels) {
  // Same algorithm, same order of operations: the L = 800 start (the
  // hardest part of the paper's run) must take the same steps and end in
  // the same state. A rounding difference would change IDA's step
  // sequence and move the state by up to the tolerance (1e-8 relative);
  // 1e-12 relative separates the two.
  const model::Parameters p;
  controller::OutputFeedbackGains g;
  g.L = 800.0;
  const Vec2 qd = testing::paper_final();
  plant::Row end[2];
  long steps[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    DaeOptions o;
    o.fivebar_kernels = k == 0;
    DaePlant plant(p, o, std::make_unique<controller::OutputFeedback>(p, qd, g));
    plant.reset(testing::paper_initial(), Vec2::Zero());
    ASSERT_EQ(plant.advance_to(0.02), PlantStatus::ok);
    end[k] = plant.sample();
    steps[k] = plant.stats().steps;
  }
  EXPECT_EQ(steps[0], steps[1]);
  EXPECT_GT(steps[0], 100);  // the stiff start really ran
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(end[0].q(i), end[1].q(i), 1e-12 * std::max(1.0, std::abs(end[1].q(i))));
    EXPECT_NEAR(end[0].dq(i), end[1].dq(i), 1e-12 * std::max(1.0, std::abs(end[1].dq(i))));
  }
}

}  // namespace
}  // namespace fivebar::dae
