#pragma once
/// Andrews' squeezing mechanism, the IVP test set's problem `andrews`
/// (Mazzia, Magherini, Iavernaro, "Test Set for IVP Solvers", Univ. Bari,
/// release 2.4; formerly the CWI test set of Lioen and de Swart): its data,
/// published initial values and reference solution at t = 0.03 s, and the
/// published closed forms of M and f, written out here as the independent
/// route a PlanarLinkage description of it is checked against.
///
/// Coordinates (absolute or relative angles, as the test set has them):
/// q = (beta, Theta, gamma, Phi, delta, Omega, epsilon).

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "model/planar_linkage.hpp"

namespace fivebar::testing::andrews {

inline constexpr double m1 = .04325, m2 = .00365, m3 = .02373, m4 = .00706, m5 = .07050, m6 = .00706, m7 = .05498;
inline constexpr double i1 = 2.194e-6, i2 = 4.410e-7, i3 = 5.255e-6, i4 = 5.667e-7, i5 = 1.169e-5, i6 = 5.667e-7,
                        i7 = 1.912e-5;
inline constexpr double xa = -.06934, ya = -.00227, xb = -.03635, yb = .03273, xc = .014, yc = .072;
inline constexpr double c0 = 4530, l0 = .07785, mom = .033;
inline constexpr double d = .028, da = .0115, e = .02, ea = .01421, rr = .007, ra = .00092, ss = .035, sa = .01874,
                        sb = .01043, sc = .018, sd = .02, ta = .02308, tb = .00916, u = .04, ua = .01228, ub = .00449,
                        zf = .02, zt = .04, fa = .01421;

/// q(0), published to 30 digits (v(0) = 0)
inline const std::array<double, 7> q0{-0.0617138900142764496358948458001, 0.0, 0.455279819163070380255912382449,
                                      0.222668390165885884674473185609,   0.487364979543842550225598953530,
                                      -0.222668390165885884674473185609,  1.23054744454982119249735015568};
/// q''(0) and the test set's lambda(0) (its residual is M w - f + G^T lambda)
inline const std::array<double, 7> w0{14222.4439199541138705911625887, -10666.8329399655854029433719415, 0, 0, 0, 0, 0};
inline const std::array<double, 6> lambda0{98.5668703962410896057654982170, -6.12268834425566265503114393122, 0, 0, 0, 0};

/// The reference at t = 0.03 s: positions and velocities (PSIDE, rtol = atol = 1e-14)
inline const std::array<double, 7> q_ref{0.1581077119629904e+2,  -0.1575637105984298e+2, 0.4082224013073101e-1,
                                         -0.5347301163226948e+0, 0.5244099658805304e+0,  0.5347301163226948e+0,
                                         0.1048080741042263e+1};
inline const std::array<double, 7> v_ref{0.1139920302151208e+4, -0.1424379294994111e+4, 0.1103291221937134e+2,
                                         0.1929337464421385e+2, 0.5735699284790808e+0, -0.1929337464421385e+2,
                                         0.3231791658026955e+0};
/// The invariant T + spring energy - mom (beta - beta0) [J] along the exact solution
inline constexpr double energy = 1.435796399161670;

/// M(q) as the test set writes it (all entries not set are 0)
inline Eigen::MatrixXd published_mass(const Eigen::VectorXd& q) {
  const double th = q(1), ph = q(3), om = q(5);
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(7, 7);
  m(0, 0) = m1 * ra * ra + m2 * (rr * rr - 2 * da * rr * std::cos(th) + da * da) + i1 + i2;
  m(0, 1) = m(1, 0) = m2 * (da * da - da * rr * std::cos(th)) + i2;
  m(1, 1) = m2 * da * da + i2;
  m(2, 2) = m3 * (sa * sa + sb * sb) + i3;
  m(3, 3) = m4 * (e - ea) * (e - ea) + i4;
  m(3, 4) = m(4, 3) = m4 * ((e - ea) * (e - ea) + zt * (e - ea) * std::sin(ph)) + i4;
  m(4, 4) = m4 * (zt * zt + 2 * zt * (e - ea) * std::sin(ph) + (e - ea) * (e - ea)) + m5 * (ta * ta + tb * tb) + i4 + i5;
  m(5, 5) = m6 * (zf - fa) * (zf - fa) + i6;
  m(5, 6) = m(6, 5) = m6 * ((zf - fa) * (zf - fa) - u * (zf - fa) * std::sin(om)) + i6;
  m(6, 6) = m6 * ((zf - fa) * (zf - fa) - 2 * u * (zf - fa) * std::sin(om) + u * u) + m7 * (ua * ua + ub * ub) + i6 + i7;
  return m;
}

/// f(q, v) as the test set writes it: the applied and velocity forces on the right of M w = f - G^T lambda
inline Eigen::VectorXd published_forces(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  const double be = q(0), th = q(1), ga = q(2), ph = q(3), de = q(4), om = q(5), ep = q(6);
  (void)be;
  (void)de;
  (void)ep;
  const double bep = v(0), thp = v(1), php = v(3), dep = v(4), omp = v(5), epp = v(6);
  const double xd = sd * std::cos(ga) + sc * std::sin(ga) + xb;
  const double yd = sd * std::sin(ga) - sc * std::cos(ga) + yb;
  const double lang = std::sqrt((xd - xc) * (xd - xc) + (yd - yc) * (yd - yc));
  const double force = -c0 * (lang - l0) / lang;
  const double fx = force * (xd - xc), fy = force * (yd - yc);
  Eigen::VectorXd f(7);
  f(0) = mom - m2 * da * rr * thp * (thp + 2 * bep) * std::sin(th);
  f(1) = m2 * da * rr * bep * bep * std::sin(th);
  f(2) = fx * (sc * std::cos(ga) - sd * std::sin(ga)) + fy * (sd * std::cos(ga) + sc * std::sin(ga));
  f(3) = m4 * zt * (e - ea) * dep * dep * std::cos(ph);
  f(4) = -m4 * zt * (e - ea) * php * (php + 2 * dep) * std::cos(ph);
  f(5) = -m6 * u * (zf - fa) * epp * epp * std::cos(om);
  f(6) = m6 * u * (zf - fa) * omp * (omp + 2 * epp) * std::cos(om);
  return f;
}

/// g(q), the test set's six constraints
inline Eigen::VectorXd published_constraints(const Eigen::VectorXd& q) {
  const double be = q(0), th = q(1), ga = q(2), ph = q(3), de = q(4), om = q(5), ep = q(6);
  Eigen::VectorXd g(6);
  g(0) = rr * std::cos(be) - d * std::cos(be + th) - ss * std::sin(ga) - xb;
  g(1) = rr * std::sin(be) - d * std::sin(be + th) + ss * std::cos(ga) - yb;
  g(2) = rr * std::cos(be) - d * std::cos(be + th) - e * std::sin(ph + de) - zt * std::cos(de) - xa;
  g(3) = rr * std::sin(be) - d * std::sin(be + th) + e * std::cos(ph + de) - zt * std::sin(de) - ya;
  g(4) = rr * std::cos(be) - d * std::cos(be + th) - zf * std::cos(om + ep) - u * std::sin(ep) - xa;
  g(5) = rr * std::sin(be) - d * std::sin(be + th) - zf * std::sin(om + ep) + u * std::cos(ep) - ya;
  return g;
}

/// The mechanism as a PlanarLinkage: seven bodies, seven revolute tree
/// joints in the test set's coordinate order, three revolute closures at
/// the point E where bodies 2, 3, 4 and 6 meet, the spring from D on body 3
/// to the ground point C, the drive torque on beta, beta free.
inline model::LinkageDescription linkage() {
  using model::kGround;
  using model::LinkageJoint;
  using fivebar::Vec2;
  model::LinkageDescription m;
  m.gravity = 0.0;
  m.bodies = {{"body1", m1, Vec2(ra, 0), i1},  {"body2", m2, Vec2(-da, 0), i2},         {"body3", m3, Vec2(sa, sb), i3},
              {"body4", m4, Vec2(0, -(e - ea)), i4}, {"body5", m5, Vec2(ta, tb), i5}, {"body6", m6, Vec2(zf - fa, 0), i6},
              {"body7", m7, Vec2(ua, ub), i7}};
  auto joint = [](const char* name, int parent, Vec2 at, int child) {
    LinkageJoint j;
    j.name = name;
    j.parent = parent;
    j.parent_point = at;
    j.child = child;
    return j;
  };
  m.joints = {joint("beta", kGround, Vec2(0, 0), 0),   joint("Theta", 0, Vec2(rr, 0), 1),
              joint("gamma", kGround, Vec2(xb, yb), 2), joint("Phi", 4, Vec2(zt, 0), 3),
              joint("delta", kGround, Vec2(xa, ya), 4), joint("Omega", 6, Vec2(0, -u), 5),
              joint("epsilon", kGround, Vec2(xa, ya), 6)};
  auto closure = [](const char* name, int b, Vec2 pb) {
    model::LinkageClosure c;
    c.name = name;
    c.body_a = 1;
    c.point_a = Vec2(-d, 0);
    c.body_b = b;
    c.point_b = pb;
    return c;
  };
  m.closures = {closure("E_3", 2, Vec2(0, -ss)), closure("E_4", 3, Vec2(0, -e)), closure("E_6", 5, Vec2(zf, 0))};
  model::LinkageSpring spring;
  spring.name = "spring";
  spring.body_a = kGround;
  spring.point_a = Vec2(xc, yc);
  spring.body_b = 2;
  spring.point_b = Vec2(sd, -sc);
  spring.stiffness = c0;
  spring.rest_length = l0;
  m.springs = {spring};
  m.torques = {{0, mom}};
  m.free = {0};
  return m;
}


struct ReferenceGap {
  double angles = 0.0;  ///< worst_relative of q, floor 1 rad
  double rates = 0.0;   ///< worst_relative of v, floor 1 rad/s
  double energy = 0.0;  ///< the invariant at (q, v) minus its published value [J]
};

/// The largest relative deviation of x from ref over the seven components,
/// each relative to max(|ref_i|, floor).
inline double worst_relative(const Eigen::VectorXd& x, const std::array<double, 7>& ref, double floor) {
  double worst = 0.0;
  for (int i = 0; i < 7; ++i) {
    const double r = ref[static_cast<std::size_t>(i)];
    worst = std::max(worst, std::abs(x(i) - r) / std::max(std::abs(r), floor));
  }
  return worst;
}

/// How far a plant's (q, v) at t = 0.03 s is from the reference.
/// x with three significant digits, for a test's recorded properties.
inline std::string format(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

inline ReferenceGap reference_gap(const model::Mechanism& m, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  // each component relative to its own size, at least 1 rad and 1 rad/s:
  // gamma ends at 0.04 rad, where a relative measure means nothing
  auto data = m.make_data();
  return {worst_relative(q, q_ref, 1.0), worst_relative(v, v_ref, 1.0),
          m.kinetic_energy(q, v, *data) + m.potential_energy(q, *data) + mom * q0[0] - energy};
}

}  // namespace fivebar::testing::andrews
