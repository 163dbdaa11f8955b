#pragma once
/// A planar closed-chain mechanism as both plants see it (docs/mechanisms.md):
///
///     M(q) a + h(q, v) = B(q) u + Phi_q(q)^T lambda,     phi(q) = 0,
///
/// with nq coordinates q (joint angles and slider displacements), nc
/// constraints phi, nu actuator inputs u, and the constraint bias
/// gamma(q, v) = (d/dt Phi_q) v, so that d^2 phi / dt^2 = Phi_q a + gamma.
/// h collects everything but the actuators and the constraints: Coriolis and
/// centrifugal terms, gravity, springs, dampers and constant applied torques
/// (Pinocchio's "non-linear effects" with the applied forces moved left).
///
/// The coordinates split into nq - nc independent ones (the actuated joints
/// and any free ones) and nc dependent ones, found from the independent ones
/// by assemble().
///
/// Model and data are apart, in the manner of Pinocchio: a Mechanism is
/// immutable and shared; every evaluation writes into a MechanismData made by
/// make_data() and owned by the caller, so that evaluations allocate nothing
/// and one mechanism serves many threads, each with its own data.

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

namespace fivebar::model {

using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

/// An int index (Eigen's and the coordinates' type) as a std::vector's.
constexpr std::size_t ix(int i) { return static_cast<std::size_t>(i); }

/// The actuator inputs u(t, q, v) (nu of them) of a mechanism run, into *u;
/// an empty function means u = 0 (both plants of a mechanism take one).
using MechanismInput = std::function<void(double t, const VecX& q, const VecX& v, VecX* u)>;

/// Thrown by an input law that cannot go on (a user's controller raised or
/// returned nonsense): the plants stop the run at once instead of retrying
/// the step, and the run passes it on.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An input law with a state of its own (an observer, an integral action):
///
///     xi' = f(t, xi, q, v),     u = g(t, xi, q, v)
///
/// with xi of state_size() entries (0 for a static law). Both general plants
/// integrate xi with the mechanism, in the same system and the same error
/// test. A law is handed the plant's whole state; an output-feedback law
/// reads only what it measures. input() and derivative() may use a workspace
/// of the law's own (hence non-const); each plant runs its own clone().
/// A law that cannot go on throws InputError (the run stops); any other
/// exception is a failed trial state, which a plant may retry.
class MechanismLaw {
 public:
  virtual ~MechanismLaw() = default;
  /// The number of state entries.
  virtual int state_size() const { return 0; }
  /// A name for state entry i, for output columns.
  virtual std::string state_name(int i) const { return "xi" + std::to_string(i + 1); }
  /// xi(t0) from the start's state into *xi (already sized); zero by default.
  virtual void initial_state(const VecX& q0, const VecX& v0, VecX* xi) const;
  /// u at (t, xi, q, v) into *u (nu entries, already sized).
  virtual void input(double t, const VecX& xi, const VecX& q, const VecX& v, VecX* u) = 0;
  /// xi' into *dxi (state_size() entries, already sized); nothing by default.
  virtual void derivative(double t, const VecX& xi, const VecX& q, const VecX& v, VecX* dxi);
  /// True if input() and derivative() do not read t: the ODE plant's
  /// rosenbrock4 then takes df/dt = 0 instead of differencing in t (one
  /// right-hand side fewer per Jacobian, and no difference of the
  /// right-hand side's rounding). False by default: a law that reads t must
  /// not say true.
  virtual bool time_invariant() const { return false; }
  /// An independent copy with its own workspace.
  virtual std::unique_ptr<MechanismLaw> clone() const = 0;
};

/// The static law u(t, q, v) of a MechanismInput as a MechanismLaw (each
/// clone a copy of the function); null for an empty function.
std::unique_ptr<MechanismLaw> make_law(MechanismInput input);

/// LU factors with partial pivoting of a small square matrix, in plain
/// loops (model/lu_kernels.hpp), for the dependent block of Phi_q and the
/// reduced mass matrix. Sized on first use; allocation-free after that.
class SmallLu {
 public:
  /// Factors the n x n matrix a(i, cols[j]) (the columns cols of a; all
  /// of a's columns when cols is null). False where a pivot is zero.
  bool compute(const MatX& a, const std::vector<int>* cols = nullptr);
  /// det of the factored matrix (0 where a pivot was zero)
  double determinant() const;
  /// b = A^-1 b in place (b has n entries)
  void solve_in_place(double* b) const;
  void solve_in_place(VecX& b) const { solve_in_place(b.data()); }
  int size() const { return n_; }

 private:
  int n_ = 0;
  std::vector<double> lu_;          ///< row-major factors
  std::vector<std::size_t> pivot_;  ///< the kernels' row swaps
  bool singular_ = false;
};

/// What one evaluation writes. The sizes are fixed by make_data().
struct MechanismData {
  virtual ~MechanismData() = default;
  MatX mass;        ///< M(q), nq x nq, symmetric positive definite
  VecX bias;        ///< h(q, v), nq [N m or N per coordinate]
  MatX actuation;   ///< B(q), nq x nu
  VecX phi;         ///< phi(q), nc [m or rad]
  MatX phi_q;       ///< Phi_q(q), nc x nq
  VecX gamma;       ///< (d/dt Phi_q) v, nc
  /// the power the dampers take out at (q, v) [W], >= 0 (h holds their forces)
  double dissipation = 0.0;
  /// Newton's workspace of assemble() and singularity_measure()
  SmallLu lu;                          ///< the factors of Phi_q's dependent columns, nc x nc
  VecX step;                           ///< the Newton step, nc
};

/// How assemble() ended.
enum class AssemblyOutcome {
  ok,            ///< |phi| within the tolerance
  not_converged, ///< Newton did not reach the tolerance in its iterations
  singular,      ///< the dependent block of Phi_q is singular on the way
  no_solution,   ///< a closed form shows the loop cannot close there
};

struct AssemblyReport {
  AssemblyOutcome outcome = AssemblyOutcome::ok;
  int iterations = 0;     ///< Newton iterations taken (0 for a closed form and for a q that already closed; the final chord step not counted)
  double residual = 0.0;  ///< max |phi_r| at the end [m or rad]
};

class Mechanism;

/// The reduced model of a mechanism in its independent coordinates at one
/// state on the constraint manifold (the general form of docs/model.md's
/// (5)): D = rho^T M rho and b = rho^T (h + M a0), where rho maps the
/// independent rates to all rates and a0 are the accelerations at zero
/// independent acceleration (Phi_q a0 + gamma = 0), so that
/// D a_i + b = rho^T B u.
struct ReducedMechanismTerms {
  MatX rho;   ///< nq x ni
  VecX acc0;  ///< nq
  MatX mass;  ///< D, ni x ni
  VecX bias;  ///< b, ni
  // workspace, sized on first use, so that repeated calls allocate nothing
  MatX mass_rho;       ///< M rho, nq x ni
  VecX force;          ///< h + M a0, nq
  VecX rest;           ///< a zero velocity, nq (calc_static_load)
  VecX dependent_solve; ///< Phi_d^-1 [Phi_i | gamma], nc x (ni + 1) column-major
  MatX reduced_input;  ///< rho^T B, ni x nu (calc_static_load)
  Eigen::PartialPivLU<MatX> input_lu;  ///< of reduced_input
};

/// Fills *out at (q, v) (v on the manifold: Phi_q v = 0); false where the
/// dependent block of Phi_q is singular. Evaluates the dynamics into d.
bool calc_reduced_terms(const Mechanism& m, const VecX& q, const VecX& v, MechanismData& d, ReducedMechanismTerms* out);

/// The same from what d already holds: the dynamics at (q, v)
/// (calc_dynamics) and the factors of the dependent block at q
/// (factor_dependent_block, not singular). The reduced ODE's evaluation has
/// both after its assembly, and factors nothing again.
void calc_reduced_terms_factored(const Mechanism& m, MechanismData& d, ReducedMechanismTerms* out);

/// The first half of calc_reduced_terms_factored, from the factors of the
/// dependent block in d alone (no dynamics needed): s = Phi_d^-1 Phi_i
/// (rho_d = -s), nc x ni, into the first ni columns of
/// out->dependent_solve. With it the dependent rates of any v are a
/// product (complete_velocity_mapped) instead of a solve.
void calc_dependent_map(const Mechanism& m, const MechanismData& d, ReducedMechanismTerms* out);
/// v_d = -s v_i from the map calc_dependent_map left in terms.
void complete_velocity_mapped(const Mechanism& m, const ReducedMechanismTerms& terms, VecX* v);
/// The second half: calc_reduced_terms_factored where out holds
/// calc_dependent_map's columns of the same factors already. The products
/// are unrolled for the shipped mechanisms' sizes, (nq, nc) = (3, 2), (4, 2)
/// and (7, 6); `unrolled` false takes the run-time-size loops at any size
/// (the same operations in the same order: the same results to the bit).
void calc_reduced_terms_mapped(const Mechanism& m, MechanismData& d, ReducedMechanismTerms* out, bool unrolled = true);

/// The inputs that hold a fully actuated mechanism (nu equal to its number
/// of independent coordinates) at rest at q: u with rho^T B u = rho^T h(q,
/// 0), the static load of gravity, springs and constant applied torques on
/// the reduced coordinates (b of the reduced model at rest), into *u (nu).
/// By virtual work, for joint actuators u_k = dV(q(q_i))/dq_i,k along the
/// assembled configurations. Uses *terms and d as workspace; false where
/// the dependent block is singular. Throws std::invalid_argument for a
/// mechanism that is not fully actuated.
bool calc_static_load(const Mechanism& m, const VecX& q, MechanismData& d, ReducedMechanismTerms* terms, VecX* u);

/// The reduced model's inverse dynamics at rest: the inputs u with rho^T B u
/// = D(q) acc + b(q, 0), which give a fully actuated mechanism at rest at q
/// the independent accelerations acc (ni); acc = 0 is calc_static_load. The
/// paper's compensator maps its v to inputs with it (u = D v + g, its (33)).
/// Same workspace, results and errors as calc_static_load.
bool calc_rest_inverse_dynamics(const Mechanism& m, const VecX& q, const VecX& acc, MechanismData& d,
                                ReducedMechanismTerms* terms, VecX* u);

/// The power of the forces E = T + V does not hold, at the state
/// calc_dynamics left in d: the inputs' (B u) . v less the dampers'
/// dissipation [W]. Along a motion dE/dt equals it (the constraint forces
/// do no work on velocities with Phi_q v = 0), so E - E0 - the integral of
/// this power is the energy balance both general plants check.
double calc_nonconservative_power(const MechanismData& d, const VecX& u, const VecX& v);

/// The acceleration-level system at the state calc_dynamics left in d,
/// with input u: [M Phi_q^T; Phi_q 0] [a; -lambda] = [B u - h; -gamma],
/// into *k and *rhs (resized to nq + nc). The DAE plant solves it for its
/// consistent start; the ODE plant takes the same a_i from the reduced model
/// (calc_reduced_terms_factored) at an ni-square solve.
void calc_acceleration_system(const MechanismData& d, const VecX& u, MatX* k, VecX* rhs);

class Mechanism {
 public:
  virtual ~Mechanism() = default;

  /// nq, the number of coordinates
  virtual int nq() const = 0;
  /// nc, the number of constraints (rows of phi)
  virtual int nc() const = 0;
  /// nu, the number of actuator inputs
  virtual int nu() const = 0;
  /// The independent coordinates' indices into q, nq - nc of them: the
  /// actuated joints first, in actuator order, then the free ones.
  virtual const std::vector<int>& independent() const = 0;
  /// The dependent coordinates' indices, in increasing order.
  virtual const std::vector<int>& dependent() const = 0;
  /// A name per coordinate, for columns and messages.
  virtual const std::vector<std::string>& coordinate_names() const = 0;

  /// True when calc_dynamics can report a dissipation (the mechanism has
  /// dampers): the plants then integrate the work for the energy balance.
  virtual bool dissipative() const { return false; }

  /// A workspace for this mechanism's evaluations.
  virtual std::unique_ptr<MechanismData> make_data() const = 0;

  /// Every term of the equations of motion at (q, v): mass, bias,
  /// actuation, phi, phi_q, gamma, dissipation.
  virtual void calc_dynamics(const VecX& q, const VecX& v, MechanismData& d) const = 0;
  /// phi and phi_q only (what Newton needs).
  virtual void calc_constraint(const VecX& q, MechanismData& d) const = 0;
  /// gamma alone at (q, w) into d.gamma, where d already holds the
  /// constraint at q (phi, phi_q: after assemble() or calc_constraint at
  /// q): the velocity product with Phi_q q'' + gamma = 0 along a motion
  /// through q with q' = w. It may overwrite d's other velocity-dependent
  /// fields (as of w), never d.lu. False, with d untouched, where the
  /// mechanism has no route cheaper than calc_dynamics (the base class):
  /// the ODE plant's predictor then stays of first order.
  virtual bool calc_velocity_product(const VecX& q, const VecX& w, MechanismData& d) const;
  /// T = 1/2 v^T M v [J]
  virtual double kinetic_energy(const VecX& q, const VecX& v, MechanismData& d) const = 0;
  /// V: gravity, springs and the constant applied torques (-tau q) [J]
  virtual double potential_energy(const VecX& q, MechanismData& d) const = 0;

  /// The dependent coordinates of *q from its independent ones, on the
  /// branch the mechanism defines (a closed form's rule; for Newton, the
  /// branch nearest the dependent values *q holds on entry). *q keeps its
  /// independent values; its dependent ones are overwritten when ok. The
  /// base class's Newton leaves a *q that closes within the tolerance as it
  /// is, and follows its last iteration by one chord step (the same
  /// factors) to the rounding floor unless that iteration reached it (a
  /// residual within 1e-3 of the tolerance); it ends with phi and phi_q of
  /// its result in d.
  virtual AssemblyReport assemble(VecX* q, MechanismData& d) const;

  /// A measure in [0, 1] of the distance to a singularity of the dependent
  /// coordinates: |det Phi_d| over the product of Phi_d's column norms
  /// (1 when the columns are orthogonal, 0 when Phi_d is singular; for the
  /// five-bar it is |sin(q1 + q3 - q2 - q4)|). Evaluates phi_q into d.
  virtual double singularity_measure(const VecX& q, MechanismData& d) const;

  /// Dependent velocities of *v from its independent ones, on the
  /// constraint Phi_q v = 0 at q (evaluates phi_q into d). False when
  /// Phi_d is singular.
  bool complete_velocity(const VecX& q, VecX* v, MechanismData& d) const;

  /// From the d.phi_q already evaluated (after assemble(), whose last
  /// evaluation is at its result): factors the dependent block into d.lu
  /// and returns the singularity measure (the base class's ratio; 0 when
  /// a column vanishes). The ODE plant factors once per evaluation here, for
  /// the measure, the rates, rho and a0 (and its next evaluation's tangent
  /// predictor); the base class's measure, velocity completion and Newton
  /// use it too.
  double factor_dependent_block(MechanismData& d) const;

 protected:
  /// Sizes the common fields of d for this mechanism.
  void size_data(MechanismData& d) const;
  /// Newton's tolerance on |phi| in assemble() [m or rad]
  virtual double assembly_tolerance() const { return 1e-13; }
};

/// Assembles *q at the independent coordinates qi (ni values) by
/// continuation from the assembled configuration `from`: along the straight
/// line in the independent coordinates, in steps of at most 0.02 (rad or m)
/// each, Newton from the previous step's result, so that the result stays
/// on from's branch where Newton from `from` itself can jump to another
/// one. Ends at the first step that does not assemble (that step's outcome)
/// or whose singularity measure falls below `threshold` or whose det Phi_d
/// has the other sign than at `from` (singular: the path passed a singular
/// configuration, where branches meet, and has no branch to follow).
AssemblyReport assemble_along(const Mechanism& m, const VecX& from, const VecX& qi, double threshold, MechanismData& d, VecX* q);

}  // namespace fivebar::model
