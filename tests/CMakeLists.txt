find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(fivebar_tests
  model/parameters_test.cpp
  model/serial_dynamics_test.cpp
  model/constraint_test.cpp
  model/kinematics_test.cpp
  model/reduced_dynamics_test.cpp
  model/self_check_test.cpp
  model/planar_linkage_test.cpp
  model/cross_check_test.cpp
  app/model_command_test.cpp
  app/gains_command_test.cpp
  dae/system_test.cpp
  dae/dae_plant_test.cpp
  dae/kernels_test.cpp
  dae/mechanism_dae_test.cpp
  ode/ode_plant_test.cpp
  plant/driver_test.cpp
  ode/mechanism_ode_test.cpp
  controller/gain_design_test.cpp
  controller/output_feedback_test.cpp
  controller/closed_loop_test.cpp
  controller/mechanism_compensator_test.cpp
  validation/scenario_test.cpp
  validation/controller_types_test.cpp
  validation/runner_test.cpp
  validation/metrics_test.cpp
  validation/output_grid_test.cpp
  validation/replay_test.cpp
  validation/sweep_test.cpp
  validation/mechanism_file_test.cpp
  validation/linkage_scenario_test.cpp
  validation/linkage_sweep_test.cpp
  report/report_test.cpp
  ode/dense_stepper_test.cpp
  bench/work_precision_test.cpp)
target_include_directories(fivebar_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The LU kernels' test includes uBLAS, which Boost 1.74 cannot compile as
# C++20: built as C++17, like ode/dense_stepper.cpp.
add_library(fivebar_tests_cxx17 OBJECT ode/lu_kernels_test.cpp)
set_target_properties(fivebar_tests_cxx17 PROPERTIES CXX_STANDARD 17)
target_include_directories(fivebar_tests_cxx17 PRIVATE ${PROJECT_SOURCE_DIR})
find_package(Boost 1.74 REQUIRED)
target_link_libraries(fivebar_tests_cxx17 PRIVATE Boost::headers GTest::gtest fivebar_flags)
target_compile_definitions(fivebar_tests_cxx17 PRIVATE BOOST_UBLAS_NDEBUG)  # as ode/CMakeLists.txt says
target_sources(fivebar_tests PRIVATE $<TARGET_OBJECTS:fivebar_tests_cxx17>)
target_compile_definitions(fivebar_tests PRIVATE FIVEBAR_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# The report tests parse the page with libxml2, decode the browser's
# screenshot with libpng and need Debian's chromium (scripts/install-deps).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
find_program(FIVEBAR_CHROMIUM chromium)
if(NOT FIVEBAR_CHROMIUM)
  message(FATAL_ERROR "chromium not found: the browser test of report.html needs it (scripts/install-deps installs Debian's chromium)")
endif()
target_compile_definitions(fivebar_tests PRIVATE FIVEBAR_CHROMIUM="${FIVEBAR_CHROMIUM}")
target_link_libraries(fivebar_tests PRIVATE fivebar_report fivebar_work_precision PkgConfig::LIBXML2 PkgConfig::LIBPNG)
target_link_libraries(fivebar_tests PRIVATE fivebar_model fivebar_controller fivebar_dae fivebar_ode fivebar_validation fivebar_app GTest::gmock GTest::gtest_main fivebar_flags)
gtest_discover_tests(fivebar_tests DISCOVERY_TIMEOUT 60)
# The fault-injection suite checks that the verdicts catch faults: behaviour,
# not memory. Its libraries are a second copy of the same sources the main
# suite already runs under the sanitizers, so the sanitizer preset skips it
# (it would double that build's compile time and add its longest test).
if(NOT FIVEBAR_SANITIZE)
  add_subdirectory(faults)
endif()

# The command line is tested end to end through its exit codes and output.
add_test(NAME cli.model_default_prints_table COMMAND fivebar model)
set_tests_properties(cli.model_default_prints_table PROPERTIES
  PASS_REGULAR_EXPRESSION "sigma\\(q\\).*singularity margin")
add_test(NAME cli.help_lists_the_exit_codes COMMAND fivebar --help)
set_tests_properties(cli.help_lists_the_exit_codes PROPERTIES PASS_REGULAR_EXPRESSION "Exit codes.*\n.*0  done.*\n.*1  validate: a check failed.*\n.*2  bad input.*\n.*3  the run stopped early")
add_test(NAME cli.model_json COMMAND fivebar model --q-deg 120,130 --dq 0.5,-0.3 --json)
set_tests_properties(cli.model_json PROPERTIES PASS_REGULAR_EXPRESSION "\"reduced_mass_matrix\"")
set(expect_exit ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh)
function(fivebar_cli_rejects name pattern)
  add_test(NAME cli.${name} COMMAND ${expect_exit} 2 "${pattern}" -- $<TARGET_FILE:fivebar> ${ARGN})
endfunction()
fivebar_cli_rejects(model_rejects_three_angles "--q-deg takes exactly two" model --q-deg 1,2,3)
fivebar_cli_rejects(model_rejects_text "q-deg" model --q-deg abc,1)
fivebar_cli_rejects(model_rejects_nan_velocity "--dq must be finite" model --dq nan,0)
fivebar_cli_rejects(model_rejects_unassemblable "cannot assemble.*exceeds a3 \\+ a4" model --q-deg 180,0)
fivebar_cli_rejects(model_rejects_unknown_option "bogus" model --bogus)
fivebar_cli_rejects(rejects_missing_subcommand "subcommand" )
fivebar_cli_rejects(rejects_unknown_command "unknown command 'frobnicate'; the commands are model, gains, validate, simulate, report" frobnicate)
fivebar_cli_rejects(hints_a_misspelt_command "unknown command 'validat' .did you mean 'validate'.." validat)
add_test(NAME cli.version COMMAND fivebar --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "^fivebar ${PROJECT_VERSION} \\(SUNDIALS 6\\.[0-9.]+, Eigen 3\\.[0-9.]+\\)")
add_test(NAME cli.gains_default_table COMMAND fivebar gains)
set_tests_properties(cli.gains_default_table PROPERTIES PASS_REGULAR_EXPRESSION "L\\* = max.*9\n.*L > L\\*[ ]+yes")
add_test(NAME cli.gains_json COMMAND fivebar gains --L 800 --json)
set_tests_properties(cli.gains_json PROPERTIES PASS_REGULAR_EXPRESSION "\"L_exceeds_L_star\": true")
fivebar_cli_rejects(gains_rejects_small_L "OutputFeedbackGains::L = 0.5" gains --L 0.5)
fivebar_cli_rejects(gains_rejects_c1_with_velocity_bound "excludes" gains --c1 2 --velocity-bound 1)

# fivebar validate / simulate: exit codes 0 pass, 1 fail, 2 bad input, 3 aborted
set(cli_runs ${CMAKE_CURRENT_BINARY_DIR}/cli_runs)
set(shipped ${PROJECT_SOURCE_DIR}/scenarios)
function(fivebar_cli_exits name code)
  add_test(NAME cli.${name} COMMAND ${expect_exit} ${code} "" -- $<TARGET_FILE:fivebar> ${ARGN})
endfunction()
fivebar_cli_exits(validate_pass 0 validate ${shipped}/free-fall.yaml --out ${cli_runs}/pass --force)
fivebar_cli_exits(validate_fail 1 validate ${CMAKE_CURRENT_SOURCE_DIR}/cli/failing-check.yaml --out ${cli_runs}/fail --force)
fivebar_cli_exits(validate_aborted 3 validate ${CMAKE_CURRENT_SOURCE_DIR}/cli/singular-free-fall.yaml --out ${cli_runs}/aborted --force)
# --rtol moves the default limits: the PD baseline at rtol 1e-3 passes against limits of 1e-3
fivebar_cli_exits(validate_loose_rtol_passes_against_its_own_limits 0 validate ${shipped}/pd-gravity.yaml --rtol 1e-3 --out ${cli_runs}/rtol3 --force)
# a requirement failed before the stop: fail (1), not aborted (3)
fivebar_cli_exits(validate_stopped_run_failing_its_requirements 1 validate ${shipped}/paper-fig3-saturated.yaml --out ${cli_runs}/saturated --force)
fivebar_cli_exits(validate_builtin 0 validate --out ${cli_runs}/builtin --force)
fivebar_cli_exits(simulate_ode 0 simulate ${shipped}/free-fall.yaml --model ode --out ${cli_runs}/simulate --force)
fivebar_cli_rejects(validate_missing_file "scenario" validate /nonexistent.yaml)
fivebar_cli_rejects(validate_bad_rtol "--rtol must be in" validate ${shipped}/free-fall.yaml --rtol 2 --out ${cli_runs}/x --force)
fivebar_cli_rejects(validate_zero_rtol "--rtol must be in" validate ${shipped}/free-fall.yaml --rtol 0 --out ${cli_runs}/z --force)
fivebar_cli_rejects(validate_bad_formulation "unknown DAE formulation" validate ${shipped}/free-fall.yaml --formulation index2 --out ${cli_runs}/y --force)
fivebar_cli_rejects(validate_option_clashing_with_the_file
  "baumgarte.yaml: with --formulation ggl: simulation.dae.baumgarte_alpha = 10: must be 0 unless formulation is index1"
  validate ${CMAKE_CURRENT_SOURCE_DIR}/cli/baumgarte.yaml --formulation ggl --out ${cli_runs}/clash --force)
# index3 on the paper's L = 800 start: refused before a step, with the numbers (docs/dae.md)
fivebar_cli_rejects(validate_refuses_index3_on_the_stiff_start
  "paper-fig3.yaml: initial: the DAE plant cannot start: index3 cannot start this run: .* round-off floor h3 = .*use ggl"
  validate ${shipped}/paper-fig3.yaml --formulation index3 --out ${cli_runs}/index3 --force)
fivebar_cli_rejects(simulate_needs_model "model" simulate ${shipped}/free-fall.yaml)
fivebar_cli_rejects(gains_rejects_non_compensator "gain design applies to output_feedback only" gains ${shipped}/pd-gravity.yaml)
fivebar_cli_exits(gains_from_scenario 0 gains ${shipped}/paper-fig3.yaml)
# fivebar mechanism FILE: describe; with --t-end run both general plants and judge (0 / 1 / 2 / 3)
set(robots ${PROJECT_SOURCE_DIR}/scenarios/robots)
add_test(NAME cli.mechanism_describes_the_file COMMAND fivebar mechanism ${robots}/four-bar.yaml)
set_tests_properties(cli.mechanism_describes_the_file PROPERTIES
  PASS_REGULAR_EXPRESSION "3 coordinates, 2 closure equations, 1 actuators.*theta2 +revolute +actuated +60 deg.*theta4 +revolute +dependent +75.22")
fivebar_cli_exits(mechanism_passive_run_passes 0 mechanism ${robots}/slider-crank.yaml --t-end 0.5 --rtol 1e-9 --out ${cli_runs}/mech-slider --force)
fivebar_cli_exits(mechanism_pd_run_passes 0 mechanism ${robots}/five-bar.yaml --t-end 1 --kp 30,30 --kd 3,3 --target-deg 150,160 --out ${cli_runs}/mech-pd --force)
# the free five-bar swings into its parallel singularity: the ODE stops there (3), the DAE goes on
fivebar_cli_exits(mechanism_free_five_bar_stops_the_ode_at_the_singularity 3 mechanism ${robots}/five-bar.yaml --t-end 1.5 --out ${cli_runs}/mech-singular --force)
# a failed check is exit 1: index1's drift on Andrews (docs/mechanisms.md, the DAE forms' table)
fivebar_cli_exits(mechanism_index1_drift_fails_its_check 1 mechanism ${robots}/andrews.yaml --t-end 0.03 --formulation index1 --out ${cli_runs}/mech-i1 --force)
# at rtol 1e-4 the ODE's Newton stays on Andrews' branch (the tangent predictor): its energy balance holds
fivebar_cli_exits(mechanism_loose_tolerance_keeps_the_branch 0 mechanism ${robots}/andrews.yaml --t-end 0.05 --rtol 1e-4 --out ${cli_runs}/mech-loose --force)
# one plant alone: its report says so, the other plant's CSV holds its header alone, `fivebar report` reads it back
add_test(NAME cli.mechanism_one_plant_run_writes_its_files_and_report
  COMMAND sh -c "${expect_exit} 0 '' -- $<TARGET_FILE:fivebar> mechanism ${robots}/four-bar.yaml --t-end 0.2 --kp 0.5 --kd 0.05 --target-deg 90 --plants ode --out ${cli_runs}/mech-ode --force && grep -q 'The ODE plant alone' ${cli_runs}/mech-ode/report.html && grep -q 'not_run' ${cli_runs}/mech-ode/summary.json && [ $(wc -l < ${cli_runs}/mech-ode/dae.csv) -eq 1 ] && [ $(wc -l < ${cli_runs}/mech-ode/ode.csv) -eq 202 ] && ${expect_exit} 0 '' -- $<TARGET_FILE:fivebar> report ${cli_runs}/mech-ode")
fivebar_cli_rejects(mechanism_unknown_plants "--plants must be both, dae or ode, got 'odd'" mechanism ${robots}/four-bar.yaml --t-end 0.1 --plants odd --out ${cli_runs}/mech-p --force)
fivebar_cli_rejects(mechanism_unknown_formulation "unknown DAE formulation .index2.: expected ggl, index1 or index3" mechanism ${robots}/four-bar.yaml --t-end 0.1 --formulation index2 --out ${cli_runs}/mech-f --force)
fivebar_cli_rejects(mechanism_gravity_needs_the_pd_law "--gravity needs the PD law it adds to" mechanism ${robots}/four-bar.yaml --t-end 0.1 --gravity --out ${cli_runs}/mech-g --force)
fivebar_cli_rejects(mechanism_pd_needs_a_gain_per_actuator "kp .--kp. needs 2 values, one per actuated joint; got 1" mechanism ${robots}/five-bar.yaml --t-end 1 --kp 30 --kd 3,3 --target-deg 150,160 --out ${cli_runs}/mech-x --force)
fivebar_cli_rejects(mechanism_run_needs_out "--t-end needs --out" mechanism ${robots}/four-bar.yaml --t-end 1)
# --stepper names the ODE plant's stepper: a stiff PD (kd = 1000) passes on rosenbrock4; auto is the five-bar's rule only
fivebar_cli_exits(mechanism_stiff_pd_passes_on_rosenbrock4 0 mechanism ${robots}/four-bar.yaml --t-end 0.5 --kp 100 --kd 1000 --target-deg 70 --gravity --max-steps 20000 --stepper rosenbrock4 --out ${cli_runs}/mech-stiff --force)
fivebar_cli_rejects(mechanism_stepper_auto_is_the_five_bars "--stepper auto is for the five-bar's scenarios: a linkage's ODE plant takes dopri5 or rosenbrock4" mechanism ${robots}/four-bar.yaml --t-end 0.1 --stepper auto --out ${cli_runs}/mech-s --force)
# the gain design on the five-bar written as a linkage: the closed form's k_phi over the same box and grid
add_test(NAME cli.gains_on_the_five_bar_linkage_give_the_closed_forms_k_phi
  COMMAND sh -c "a=$($<TARGET_FILE:fivebar> gains | grep 'k_phi estimate') && b=$($<TARGET_FILE:fivebar> gains --mechanism ${robots}/five-bar.yaml --box-min 80,90 --box-max 160,170 --grid 41 | grep 'k_phi estimate') && echo \"$a\" && [ \"$a\" = \"$b\" ]")
fivebar_cli_rejects(gains_need_a_fully_actuated_mechanism "needs a fully actuated mechanism" gains --mechanism ${robots}/andrews.yaml)
fivebar_cli_rejects(gains_box_needs_a_value_per_coordinate "--box-min needs 1 values, one per independent coordinate; got 2" gains --mechanism ${robots}/four-bar.yaml --box-min 1,2)
# the paper's compensator on the five-bar as a linkage: the page names the law, the CSV carries the observer's state
add_test(NAME cli.mechanism_compensator_run_passes_and_names_its_law
  COMMAND sh -c "${expect_exit} 0 '' -- $<TARGET_FILE:fivebar> mechanism ${robots}/five-bar.yaml --t-end 0.6 --compensator --L 20 --target-deg 150,160 --out ${cli_runs}/mech-comp --force && head -1 ${cli_runs}/mech-comp/dae.csv && grep -c 'output-feedback compensator' ${cli_runs}/mech-comp/report.html")
set_tests_properties(cli.mechanism_compensator_run_passes_and_names_its_law PROPERTIES
  PASS_REGULAR_EXPRESSION "u_q2,z1hat_q1,z1hat_q2,z2hat_q1,z2hat_q2,energy")
# scenarios on a linkage (scenarios/linkages/): `fivebar validate` runs them as `fivebar mechanism` runs its flags
set(linkages ${PROJECT_SOURCE_DIR}/scenarios/linkages)
fivebar_cli_exits(validate_linkage_compensator_scenario_passes 0 validate ${linkages}/five-bar-compensator.yaml --out ${cli_runs}/ls-comp --force)
fivebar_cli_exits(validate_linkage_pd_gravity_scenario_passes 0 validate ${linkages}/slider-crank-pd-gravity.yaml --out ${cli_runs}/ls-pdg --force)
fivebar_cli_rejects(validate_linkage_stepper_unknown "--stepper: unknown ODE stepper .rk4.: expected dopri5 or rosenbrock4" validate ${linkages}/slider-crank-pd-gravity.yaml --stepper rk4 --out ${cli_runs}/ls-s --force)
add_test(NAME cli.linkage_scenario_is_the_mechanism_commands_run
  COMMAND sh -c "$<TARGET_FILE:fivebar> validate ${linkages}/five-bar-compensator.yaml --out ${cli_runs}/ls-a --force >/dev/null && $<TARGET_FILE:fivebar> mechanism ${robots}/five-bar.yaml --t-end 1 --compensator --L 20 --target-deg 150,160 --settle-within 1 --final-error 1e-4 --out ${cli_runs}/ls-b --force >/dev/null && cmp ${cli_runs}/ls-a/dae.csv ${cli_runs}/ls-b/dae.csv && cmp ${cli_runs}/ls-a/ode.csv ${cli_runs}/ls-b/ode.csv && echo same-rows")
set_tests_properties(cli.linkage_scenario_is_the_mechanism_commands_run PROPERTIES PASS_REGULAR_EXPRESSION "same-rows")
fivebar_cli_rejects(simulate_refuses_a_linkage_scenario "a scenario on a linkage runs on both general plants: use .fivebar validate." simulate ${linkages}/slider-crank-pd-gravity.yaml --model dae)
fivebar_cli_rejects(gains_of_a_linkage_scenario_need_the_compensator "controller.type is not output_feedback" gains ${linkages}/slider-crank-pd-gravity.yaml)
# gains SCENARIO on a linkage: the scenario's mechanism, its start and its compensator's gains (the same design as --mechanism on its file)
add_test(NAME cli.gains_of_a_linkage_scenario_are_its_mechanisms_design
  COMMAND sh -c "a=$($<TARGET_FILE:fivebar> gains ${linkages}/five-bar-compensator.yaml | grep 'k_phi estimate') && b=$($<TARGET_FILE:fivebar> gains --mechanism ${robots}/five-bar.yaml --L 20 | grep 'k_phi estimate') && echo \"$a\" && [ \"$a\" = \"$b\" ]")
add_test(NAME cli.linkage_scenario_refuses_an_unknown_controller_by_line_and_key
  COMMAND sh -c "printf 'name: x\\nrobot: {kind: linkage, file: ${robots}/four-bar.yaml}\\ncontroller: {type: lqr}\\nsimulation: {t_end: 1}\\n' > ${cli_runs}/bad-linkage.yaml && ${expect_exit} 2 'bad-linkage.yaml:3:.*controller.type: unknown type .lqr. for a linkage' -- $<TARGET_FILE:fivebar> validate ${cli_runs}/bad-linkage.yaml --out ${cli_runs}/bad-l --force")
add_test(NAME cli.linkage_scenario_refuses_a_start_that_cannot_be_assembled
  COMMAND sh -c "printf 'name: x\\nrobot: {kind: linkage, file: ${robots}/five-bar.yaml}\\ninitial: {q_deg: [180, 0]}\\nsimulation: {t_end: 1}\\n' > ${cli_runs}/far-linkage.yaml && ${expect_exit} 2 'far-linkage.yaml:3:.*initial: the mechanism cannot be assembled there' -- $<TARGET_FILE:fivebar> validate ${cli_runs}/far-linkage.yaml --out ${cli_runs}/far-l --force")
add_test(NAME cli.linkage_scenario_names_a_missing_robot_file
  COMMAND sh -c "printf 'name: x\\nrobot: {kind: linkage, file: nowhere.yaml}\\nsimulation: {t_end: 1}\\n' > ${cli_runs}/lost-linkage.yaml && ${expect_exit} 2 'lost-linkage.yaml:2:.*robot.file: .*nowhere.yaml' -- $<TARGET_FILE:fivebar> validate ${cli_runs}/lost-linkage.yaml --out ${cli_runs}/lost-l --force")
# a requirement the run misses fails the controller verdict and the run (exit 1)
add_test(NAME cli.mechanism_requirement_missed_fails_the_run
  COMMAND sh -c "${expect_exit} 1 '' -- $<TARGET_FILE:fivebar> mechanism ${robots}/four-bar.yaml --t-end 0.5 --compensator --target-deg 65 --max-input 1e-3 --settle-within 0.5 --out ${cli_runs}/mech-req --force && grep -o '\"controller_verdict\": \"fail\"' ${cli_runs}/mech-req/summary.json")
set_tests_properties(cli.mechanism_requirement_missed_fails_the_run PROPERTIES PASS_REGULAR_EXPRESSION "controller_verdict\": \"fail")
fivebar_cli_rejects(mechanism_settling_needs_a_target "need a target: the PD law or the compensator" mechanism ${robots}/four-bar.yaml --t-end 0.1 --settle-within 1 --out ${cli_runs}/mech-r2 --force)
fivebar_cli_rejects(mechanism_compensator_needs_full_actuation "the paper's compensator needs a fully actuated mechanism" mechanism ${robots}/andrews.yaml --t-end 0.1 --compensator --target-deg 1 --out ${cli_runs}/mech-c1 --force)
fivebar_cli_rejects(mechanism_compensator_is_not_the_pd "--compensator is a law of its own" mechanism ${robots}/four-bar.yaml --t-end 0.1 --compensator --kp 1 --target-deg 60 --out ${cli_runs}/mech-c2 --force)
fivebar_cli_rejects(mechanism_observer_gain_needs_the_compensator "--L requires --compensator" mechanism ${robots}/four-bar.yaml --t-end 0.1 --L 20 --out ${cli_runs}/mech-c3 --force)
add_test(NAME cli.mechanism_bad_file_names_line_and_key
  COMMAND sh -c "printf 'kind: linkage\\nbodies:\\n  - {name: a, mas: 1, inertia: 1}\\n' > ${cli_runs}/bad-mechanism.yaml && ${expect_exit} 2 'bad-mechanism.yaml:3:15: bodies.0..mas: unknown key .mas. .did you mean .mass..' -- $<TARGET_FILE:fivebar> mechanism ${cli_runs}/bad-mechanism.yaml")
add_test(NAME cli.report_writes_a_mechanism_runs_page_again
  COMMAND sh -c "$<TARGET_FILE:fivebar> mechanism ${robots}/four-bar.yaml --t-end 0.1 --out ${cli_runs}/mech-report --force | tail -1 && rm ${cli_runs}/mech-report/report.html && $<TARGET_FILE:fivebar> report ${cli_runs}/mech-report && grep -c 'PASS: four-bar' ${cli_runs}/mech-report/report.html")
set_tests_properties(cli.report_writes_a_mechanism_runs_page_again PROPERTIES
  PASS_REGULAR_EXPRESSION "verdict: pass \\([^)]*mech-report/report.html\\)\n[^\n]*mech-report/report.html\n1\n")
add_test(NAME cli.mechanism_run_writes_columns_named_after_the_coordinates
  COMMAND sh -c "$<TARGET_FILE:fivebar> mechanism ${robots}/four-bar.yaml --t-end 0.1 --out ${cli_runs}/mech-columns --force >/dev/null && head -1 ${cli_runs}/mech-columns/dae.csv")
set_tests_properties(cli.mechanism_run_writes_columns_named_after_the_coordinates PROPERTIES
  PASS_REGULAR_EXPRESSION "^t,q_theta2,q_theta3,q_theta4,v_theta2,v_theta3,v_theta4,u_theta2,energy,work,closure,velocity_closure")
# --force: a second run into the same directory is refused without it
add_test(NAME cli.validate_refuses_overwrite
  COMMAND sh -c "$<TARGET_FILE:fivebar> validate ${shipped}/free-fall.yaml --out ${cli_runs}/twice --force >/dev/null && ${expect_exit} 2 'already holds a run.*--force' -- $<TARGET_FILE:fivebar> validate ${shipped}/free-fall.yaml --out ${cli_runs}/twice")
# The progress line appears on a terminal (script(1) provides one) and not
# in a pipe; FIVEBAR_PROGRESS_AFTER_S=0 shows it from the first output time.
add_test(NAME cli.validate_progress_line_on_a_terminal
  COMMAND env FIVEBAR_PROGRESS_AFTER_S=0 script -qec "$<TARGET_FILE:fivebar> validate ${shipped}/free-fall.yaml --out ${cli_runs}/progress --force" /dev/null)
set_tests_properties(cli.validate_progress_line_on_a_terminal PROPERTIES PASS_REGULAR_EXPRESSION "fivebar: t = [0-9.]+ / 0.500 s")
add_test(NAME cli.validate_no_progress_line_in_a_pipe
  COMMAND sh -c "FIVEBAR_PROGRESS_AFTER_S=0 $<TARGET_FILE:fivebar> validate ${shipped}/free-fall.yaml --out ${cli_runs}/progress-pipe --force 2>&1 | grep -c 'fivebar: t =' ; true")
set_tests_properties(cli.validate_no_progress_line_in_a_pipe PROPERTIES PASS_REGULAR_EXPRESSION "^0\n")

# fivebar report DIR: the same page as validate wrote; exit 2 without a run
add_test(NAME cli.report_reproduces_the_validate_page
  COMMAND sh -c "$<TARGET_FILE:fivebar> validate ${shipped}/free-fall.yaml --out ${cli_runs}/report --force >/dev/null && cp ${cli_runs}/report/report.html ${cli_runs}/report-first.html && $<TARGET_FILE:fivebar> report ${cli_runs}/report && cmp ${cli_runs}/report/report.html ${cli_runs}/report-first.html")
# every `$ build/fivebar ...` example of README.md and docs/, and the demo's numbers README.md quotes
add_test(NAME docs.examples_print_what_the_docs_show COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/doctest.sh $<TARGET_FILE:fivebar> ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.examples_print_what_the_docs_show PROPERTIES TIMEOUT 300)
add_test(NAME cli.report_of_a_one_plant_simulate_run
  COMMAND sh -c "$<TARGET_FILE:fivebar> simulate ${shipped}/free-fall.yaml --model ode --out ${cli_runs}/simulate-report --force >/dev/null && $<TARGET_FILE:fivebar> report ${cli_runs}/simulate-report >/dev/null && grep -q 'id=\"fig-tracking\"' ${cli_runs}/simulate-report/report.html && ! grep -q 'id=\"fig-disagreement\"' ${cli_runs}/simulate-report/report.html && ! grep -q 'id=\"fig-drift\"' ${cli_runs}/simulate-report/report.html")
add_test(NAME cli.report_refuses_a_directory_without_a_run
  COMMAND sh -c "mkdir -p ${cli_runs}/no-run && ${expect_exit} 2 'holds no run .no summary.json.' -- $<TARGET_FILE:fivebar> report ${cli_runs}/no-run")
fivebar_cli_rejects(report_refuses_a_missing_directory "no such directory" report ${cli_runs}/does-not-exist)
fivebar_cli_rejects(report_needs_a_directory "dir is required" report)

# The run lifecycle attacked: kills, locks, signals, full disks, read-only
# and symlinked directories, budgets, non-finite values (tests/cli/lifecycle.sh);
# exit 77 is a skip (no root or no mount namespace for the tmpfs cases).
foreach(case kill_keeps_previous_run second_run_is_locked_out out_is_checked_before_the_run read_only_directory
        full_disk_is_a_clean_write_error file_size_limit_is_a_clean_write_error planted_symlinks_are_not_followed
        sigint_writes_what_was_computed second_sigint_exits_at_once budgets_stop_cleanly mechanism_stops_cleanly
        non_finite_values_are_refused_or_stopped inputs_are_checked report_never_outlives_its_run report_refuses_mixed_files memory_stays_flat)
  add_test(NAME cli.lifecycle.${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/lifecycle.sh $<TARGET_FILE:fivebar> ${shipped} ${CMAKE_CURRENT_BINARY_DIR}/lifecycle ${case})
  set_tests_properties(cli.lifecycle.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()

add_test(NAME cli.sweep_progress_line_on_a_terminal
  COMMAND script -qec "$<TARGET_FILE:fivebar> sweep ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep-tiny.yaml --out ${cli_runs}/sweep-progress --force --jobs 1" /dev/null)
set_tests_properties(cli.sweep_progress_line_on_a_terminal PROPERTIES PASS_REGULAR_EXPRESSION "tiny: [1-6]/6 samples, [0-9.]+/s, ETA [0-9]+s, not_converged [1-6]")
fivebar_cli_exits(sweep_complete 0 sweep ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep-tiny.yaml --out ${cli_runs}/sweep-tiny --force)
fivebar_cli_rejects(sweep_needs_a_file "sweep: give a sweep file" sweep)
# a sweep over a linkage scenario, and one of its samples extracted and
# validated on its own (the robot written inline)
fivebar_cli_exits(sweep_linkage 0 sweep ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep-linkage.yaml --out ${cli_runs}/sweep-linkage --force)
add_test(NAME cli.sweep_linkage_extract_reproduces_the_row
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_linkage_extract.sh $<TARGET_FILE:fivebar> ${CMAKE_CURRENT_BINARY_DIR}/sweep_linkage_extract)
# fivebar sweep on the command line: signals and --resume, shards and merge,
# extract, memory, bad input (tests/cli/sweep_lifecycle.sh)
foreach(case signals_then_resume_give_the_fresh_file shards_merge_to_the_threaded_file extract_reproduces_the_row
        memory_is_independent_of_the_sample_count bad_input_exits_2_before_anything_runs)
  add_test(NAME cli.sweep.${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_lifecycle.sh $<TARGET_FILE:fivebar> ${CMAKE_CURRENT_BINARY_DIR}/sweep_lifecycle ${case})
  set_tests_properties(cli.sweep.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
# mpirun -n 2 and 3 (tests/cli/sweep_mpi.sh): the same samples.csv as
# threads, a rank killed half-way, bad input; without FIVEBAR_MPI a run
# under a launcher is refused
if(FIVEBAR_MPI)
  find_program(FIVEBAR_MPIRUN mpirun REQUIRED)
  foreach(case same_samples_as_threads a_dead_rank_fails_clearly_and_keeps_the_samples bad_input_exits_2_once
          a_linkage_sweep_gives_the_threads_samples)
    add_test(NAME cli.sweep_mpi.${case}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_mpi.sh $<TARGET_FILE:fivebar> ${CMAKE_CURRENT_BINARY_DIR}/sweep_mpi ${case})
    set_tests_properties(cli.sweep_mpi.${case} PROPERTIES TIMEOUT 300 PROCESSORS 2)
  endforeach()
else()
  add_test(NAME cli.sweep_under_a_launcher_needs_FIVEBAR_MPI
    COMMAND ${CMAKE_COMMAND} -E env OMPI_COMM_WORLD_SIZE=2
            ${expect_exit} 2 "built without FIVEBAR_MPI" -- $<TARGET_FILE:fivebar> sweep ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep-tiny.yaml --out ${cli_runs}/no-mpi)
endif()

# The installed package, used from a project of its own (examples/), and the
# SUNDIALS version gate. The example links the installed static libraries
# as they are: not in a sanitizer build, whose libraries need the sanitizer
# runtime at link time.
if(NOT FIVEBAR_SANITIZE)
  add_test(NAME package.example_builds_against_the_installed_package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/consume_installed_package.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(package.example_builds_against_the_installed_package PROPERTIES TIMEOUT 600)
endif()
set(sundials_check ${CMAKE_CURRENT_SOURCE_DIR}/package/sundials_version_check.cmake)
add_test(NAME package.sundials_7_is_refused COMMAND ${CMAKE_COMMAND} -DVERSION=7.1.1 -P ${sundials_check})
set_tests_properties(package.sundials_7_is_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "needs SUNDIALS 6.4 or a later 6.x .it uses the SUNDIALS 6 API.; found SUNDIALS 7.1.1 at /made/up/prefix")
add_test(NAME package.sundials_6_3_is_refused COMMAND ${CMAKE_COMMAND} -DVERSION=6.3.0 -P ${sundials_check})
set_tests_properties(package.sundials_6_3_is_refused PROPERTIES PASS_REGULAR_EXPRESSION "found SUNDIALS 6.3.0")
add_test(NAME package.sundials_6_4_is_accepted COMMAND ${CMAKE_COMMAND} -DVERSION=6.4.1 -P ${sundials_check})
set_tests_properties(package.sundials_6_4_is_accepted PROPERTIES PASS_REGULAR_EXPRESSION "SUNDIALS 6.4.1 accepted")
