/// A study, not a plant: would a higher-order Rosenbrock method meet issue
/// 16's target on the paper's L = 800 run (docs/benchmarks.md, "A fifth-order
/// Rosenbrock method, measured")?
///
/// One loop drives two methods on the five-bar ODE system (ode::OdeSystem,
/// its analytic Jacobian) with the step-size control of odeint's
/// rosenbrock4_controller written out (the same error norm, safety factor,
/// bounds and predictive rule, with the exponent 1 / (embedded order + 1)):
///
/// - `rodas4`: the coefficients of odeint's rosenbrock4 (Hairer and
///   Wanner's RODAS, 6 stages, order 4(3)), written out because odeint's
///   header needs uBLAS, which does not build as C++20; d4 = -0.0362 as the
///   plant mends it (docs/ode.md), irrelevant here: the compensator does not
///   depend on t. Driven by this loop it takes the very steps the ODE plant takes
///   (881 accepted and 10 rejected at rtol 1e-8), which checks the loop
///   against odeint;
/// - `rodas5`: Di Marzo's RODAS5 (8 stages, order 5(4); G. A. Di Marzo,
///   RODAS5(4), University of Geneva, 1993; the coefficients as tabulated in
///   OrdinaryDiffEq.jl's Rodas5 tableau).
///
/// The error is the largest |q - q_ref| of the actuated angles over the
/// method's own accepted steps, against RODAS5 at rtol 1e-12 (atol 1e-14)
/// stopped exactly at those instants: no interpolation enters. Both methods'
/// linear algebra is Eigen's dynamic LU, so their wall times compare with
/// each other, not with the plant's.
///
/// `--check` instead runs RODAS through this loop and the ODE plant's
/// rosenbrock4 at each rtol and exits 1 unless both take the same number
/// of accepted steps (a CTest: the loop is odeint's).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Dense>

#include "bench/paper_move.hpp"
#include "controller/output_feedback.hpp"
#include "ode/ode_plant.hpp"
#include "ode/system.hpp"

namespace {

using fivebar::Vec2;
namespace controller = fivebar::controller;
namespace model = fivebar::model;
namespace ode = fivebar::ode;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

using fivebar::bench::kFinal;
using fivebar::bench::kInitial;

/// A Rosenbrock method in Hairer and Wanner's form: stages i < explicit_stages
/// start from x + sum_j a_ij k_j, each later stage from the previous one's
/// point plus its k (a stiffly accurate tail at c = 1); the last k is the
/// error estimate and x_new = last point + last k.
struct Method {
  std::string name;
  int stages = 0;
  int explicit_stages = 0;
  int embedded_order = 0;
  double gamma = 0.0;
  std::vector<double> c, d;  ///< stage times, d_i for df/dt
  Matrix a, C;               ///< a_ij, C_ij (lower triangular)
};

Method make(std::string name, int stages, int explicit_stages, int embedded_order, double gamma, std::vector<double> c,
            std::vector<double> d, const std::vector<double>& a, const std::vector<double>& C) {
  Method m{std::move(name), stages, explicit_stages, embedded_order, gamma, std::move(c), std::move(d), Matrix::Zero(stages, stages),
           Matrix::Zero(stages, stages)};
  std::size_t k = 0;
  for (int i = 1; i < explicit_stages; ++i)
    for (int j = 0; j < i; ++j) m.a(i, j) = a.at(k++);
  k = 0;
  for (int i = 1; i < stages; ++i)
    for (int j = 0; j < i; ++j) m.C(i, j) = C.at(k++);
  return m;
}

Method rodas4() {
  return make("rodas4", 6, 5, 3, 0.25, {0, 0.386, 0.21, 0.63, 1, 1}, {0.25, -0.1043, 0.1035, -0.0362, 0, 0},
              {1.544, 0.9466785280815826, 0.2557011698983284, 3.314825187068521, 2.896124015972201, 0.9986419139977817,
               1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950},
              {-5.6688, -2.430093356833875, -0.2063599157091915, -0.1073529058151375, -9.594562251023355, -20.47028614809616,
               7.496443313967647, -10.24680431464352, -33.99990352819905, 11.70890893206160, 8.083246795921522, -7.981132988064893,
               -31.52159432874371, 16.31930543123136, -6.058818238834054});
}

Method rodas5() {
  return make("rodas5", 8, 6, 4, 0.19, {0, 0.38, 0.3878509998321533, 0.4839718937873840, 0.4570477008819580, 1, 1, 1},
              {0.19, -0.1823079225333714636, -0.319231832186874912, 0.3449828624725343, -0.377417564392089818, 0, 0, 0},
              {2.0, 3.040894194418781, 1.041747909077569, 2.576417536461461, 1.622083060776640, -0.9089668560264532,
               2.760842080225597, 1.446624659844071, -0.3036980084553738, 0.2877498600325443, -14.09640773051259,
               6.925207756232704, -41.47510893210728, 2.343771018586405, 24.13215229196062},
              {-10.31323885133993, -21.04823117650003, -7.234992135176716, 32.22751541853323, -4.943732386540191,
               19.44922031041879, -20.69865579590063, -8.816374604402768, 1.260436877740897, -0.7495647613787146,
               -46.22004352711257, -17.49534862857472, -289.6389582892057, 93.60855400400906, 318.3822534212147,
               34.20013733472935, -14.15535402717690, 57.82335640988400, 25.83362985412365, 1.408950972071624,
               -6.551835421242162, 42.57076742291101, -13.80770672017997, 93.98938432427124, 18.77919633714503,
               -31.58359187223370, -6.685968952921985, -5.810979938412932});
}

struct Run {
  long accepted = 0, rejected = 0, rhs = 0;
  std::vector<double> t;   ///< accepted step ends
  std::vector<Vec2> q;     ///< actuated angles there
  double wall_s = 0.0;
};

/// One integration over [0, t_end] at (rtol, atol = rtol / 100), stopping
/// exactly at each of `stops` (ascending) on the way.
Run integrate(const Method& m, const ode::OdeSystem& sys, double t_end, double rtol, double atol, const std::vector<double>& stops) {
  const ode::Layout& l = sys.layout();
  const auto n = static_cast<Eigen::Index>(l.size);
  Vector x(n), x_new(n), err(n), f(n), dfdt(n), r(n), point(n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jac(n, n);
  std::vector<Vector> k(static_cast<std::size_t>(m.stages), Vector(n));
  sys.initial_state(kInitial, Vec2::Zero(), x.data());
  Run run;
  double t = 0.0, h = 1e-4, err_old = 0.0, h_old = 0.0;
  bool first = true, last_rejected = false;
  const double exponent = 1.0 / (m.embedded_order + 1);
  std::size_t next = 0;
  const auto start = std::chrono::steady_clock::now();
  while (t < t_end) {
    while (next < stops.size() && stops[next] <= t) ++next;
    const double h_free = h;
    const bool clipped = next < stops.size() && t + h >= stops[next];
    if (clipped) h = stops[next] - t;
    sys.jacobian(t, x.data(), jac.data(), dfdt.data());
    const Eigen::PartialPivLU<Matrix> lu(Matrix::Identity(n, n) / (m.gamma * h) - Matrix(jac));
    for (int i = 0; i < m.stages; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (i < m.explicit_stages) {
        point = x;
        for (int j = 0; j < i; ++j) point += m.a(i, j) * k[static_cast<std::size_t>(j)];
      } else {
        point += k[si - 1];
      }
      sys.rhs(t + m.c[si] * h, point.data(), f.data());
      ++run.rhs;
      r = f + h * m.d[si] * dfdt;
      for (int j = 0; j < i; ++j) r += m.C(i, j) / h * k[static_cast<std::size_t>(j)];
      k[si] = lu.solve(r);
    }
    err = k.back();
    x_new = point + err;
    double sum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double sk = atol + rtol * std::max(std::abs(x(i)), std::abs(x_new(i)));
      sum += err(i) * err(i) / (sk * sk);
    }
    const double e = std::sqrt(sum / static_cast<double>(n));
    double fac = std::clamp(std::pow(e, exponent) / 0.9, 1.0 / 6.0, 5.0);
    if (e <= 1.0) {
      if (!first) {
        const double predicted = std::clamp((h_old / h) * std::pow(e * e / err_old, exponent) / 0.9, 1.0 / 6.0, 5.0);
        fac = std::max(fac, predicted);
      }
      first = false;
      double h_next = h / fac;
      h_old = h;
      err_old = std::max(0.01, e);
      if (last_rejected) h_next = std::min(h_next, h);
      t = clipped ? stops[next] : t + h;
      x = x_new;
      ++run.accepted;
      last_rejected = false;
      run.t.push_back(t);
      run.q.emplace_back(x(l.q), x(l.q + 1));
      h = clipped ? std::max(h_next, h_free) : h_next;
    } else {
      h /= fac;
      last_rejected = true;
      ++run.rejected;
    }
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fivebar-rosenbrock-study: RODAS (odeint's rosenbrock4) against RODAS5 on the paper's move"};
  double L = 800.0;
  std::vector<double> rtols{1e-7, 1e-8, 1e-9, 1e-10};
  int repeats = 5;
  bool check = false;
  app.add_option("--L", L, "the compensator's gain L")->check(CLI::PositiveNumber);
  app.add_option("--rtols", rtols, "relative tolerances (atol = rtol / 100)")->delimiter(',');
  app.add_option("--repeats", repeats, "runs per point; the median wall time is printed")->check(CLI::PositiveNumber);
  app.add_flag("--check", check, "compare the RODAS loop's accepted steps with the ODE plant's rosenbrock4 and exit 1 if they differ");
  CLI11_PARSE(app, argc, argv);

  const model::Parameters p;
  controller::OutputFeedbackGains g;
  g.L = L;
  const controller::OutputFeedback c(p, kFinal, g);
  const ode::OdeSystem sys(p, c);
  const double t_end = 1.0;
  if (check) {
    int status = 0;
    for (double rtol : rtols) {
      const Run run = integrate(rodas4(), sys, t_end, rtol, rtol / 100, {});
      ode::OdeOptions o;
      o.stepper = ode::Stepper::rosenbrock4;
      o.rtol = rtol;
      o.atol = rtol / 100;
      ode::OdePlant plant(p, o, std::make_unique<controller::OutputFeedback>(p, kFinal, g));
      plant.reset(kInitial, Vec2::Zero());
      plant.advance_to(t_end);
      const long plant_steps = plant.stats().steps;
      const bool same = plant_steps == run.accepted;
      std::printf("rtol %g: this loop %ld accepted steps, the ODE plant %ld: %s\n", rtol, run.accepted, plant_steps,
                  same ? "the same" : "DIFFERENT");
      if (!same) status = 1;
    }
    return status;
  }
  std::printf("paper's move, L = %g, 1 s; error: max |q - q_ref| over the accepted steps, reference rodas5 at rtol 1e-12\n", L);
  std::printf("%-7s %8s %9s %9s %8s %12s %10s\n", "method", "rtol", "accepted", "rejected", "rhs", "error [rad]", "wall [ms]");
  for (const Method& m : {rodas4(), rodas5()}) {
    for (double rtol : rtols) {
      std::vector<double> walls;
      Run run;
      for (int i = 0; i < repeats; ++i) {
        run = integrate(m, sys, t_end, rtol, rtol / 100, {});
        walls.push_back(run.wall_s);
      }
      std::nth_element(walls.begin(), walls.begin() + static_cast<long>(walls.size() / 2), walls.end());
      std::vector<double> stops;
      std::vector<Vec2> q;
      for (std::size_t i = 0; i < run.t.size(); ++i) {
        if (run.t[i] < t_end) stops.push_back(run.t[i]), q.push_back(run.q[i]);
      }
      const Run ref = integrate(rodas5(), sys, t_end, 1e-12, 1e-14, stops);
      double error = 0.0;
      std::size_t j = 0;
      for (std::size_t i = 0; i < stops.size(); ++i) {
        while (j < ref.t.size() && ref.t[j] != stops[i]) ++j;  // the reference stopped at every one of them
        if (j == ref.t.size()) {
          std::fprintf(stderr, "the reference missed t = %.17g\n", stops[i]);
          return 1;
        }
        error = std::max(error, (q[i] - ref.q[j]).cwiseAbs().maxCoeff());
      }
      std::printf("%-7s %8.0e %9ld %9ld %8ld %12.3g %10.3f\n", m.name.c_str(), rtol, run.accepted, run.rejected, run.rhs, error,
                  walls[walls.size() / 2] * 1e3);
    }
  }
  return 0;
}
