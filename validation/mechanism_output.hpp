#pragma once
/// A mechanism run's files (docs/mechanisms.md, "fivebar mechanism"):
/// dae.csv and ode.csv (a row per output time, columns named after the
/// mechanism's coordinates), linkage.json (the drawing's frames) and
/// summary.json (the file's description, each plant's end, the checks, the
/// verdict and the run record of the files' sizes and digests), written as
/// one run directory. Shared by `fivebar mechanism` and the Python module.

#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "validation/mechanism_file.hpp"
#include "validation/mechanism_run.hpp"

namespace fivebar::validation {

/// Whether coordinate i of the file's mechanism is revolute (else prismatic).
bool is_revolute(const MechanismFile& f, int i);

/// "actuated", "free" or "dependent": coordinate i's role.
std::string coordinate_role(const MechanismFile& f, int i);

/// The file at its configuration, as summary.json begins: "kind":
/// "mechanism", file, nq, nc, nu, bodies, coordinates [{name, joint, role,
/// value, unit}], assembly {newton_iterations, max_abs_phi},
/// singularity_measure, potential_energy.
nlohmann::json describe_mechanism(const MechanismFile& f);

/// The header of dae.csv and ode.csv: t, q_<name>, v_<name> per coordinate,
/// u_<name> per actuator, the input law's state entries by their names
/// (the compensator's z1hat_<name>, z2hat_<name>), energy, work, closure,
/// velocity_closure; in dae.csv (dae) then lambda1 .. lambda<nc>, the DAE's
/// closure multipliers in the order of phi's rows.
std::string mechanism_csv_header(const MechanismFile& f, const MechanismRunOptions& o, bool dae);

/// summary.json of a finished run, but for the record of its files: the
/// description, "run" {t_end, output_dt, rtol, rows, formulation}, "input"
/// (law none, user, pd or pd_gravity with kp, kd, target in SI, or
/// compensator with L, a, b, c1, target), "plants" (each one's status,
/// reason, t_reached), "metrics" (per plant peak_input, and with a target
/// final_error and settling_time, null where there is none;
/// settle_tolerance), "checks" and "verdict".
nlohmann::json make_mechanism_summary(const MechanismFile& f, const MechanismRunOptions& o, const MechanismRunResult& r);

struct MechanismOutputs {
  MechanismRunResult result;
  nlohmann::json summary;  ///< as written to summary.json
};

/// Runs f under o (refused first by validate_mechanism_run) and writes
/// dae.csv, ode.csv, linkage.json and summary.json into dir as one
/// RunDirectory: a directory holding a run is refused unless force, and
/// nothing is visible there until every file is written. `finish`, when
/// set, is called with the staging directory before the commit (to add
/// report.html); `on_row` also sees every row. With one plant
/// (o.plants) the other's CSV holds its header alone and its metrics are
/// null. Throws std::invalid_argument for bad options, OutputDirError,
/// WriteError.
MechanismOutputs write_mechanism_run(const MechanismFile& f, const MechanismRunOptions& o, const std::filesystem::path& dir, bool force,
                                     const std::function<void(const std::filesystem::path& staging)>& finish = {},
                                     const std::function<void(const std::string& plant, const Row&)>& on_row = {});

}  // namespace fivebar::validation
