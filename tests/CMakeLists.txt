# Unit tests (cmocka, one program per module), CLI tests (shell), the FE validation and benchmarks.
# Every numeric assertion compares against an independent reference with a stated tolerance.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

function(hasel_add_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE HASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE haselsim PkgConfig::CMOCKA PkgConfig::GSL PkgConfig::CJSON m hasel_warnings)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

hasel_add_test(test_units test_units.c)
hasel_add_test(test_sandbox sys/test_sandbox.c)
hasel_add_test(test_geometry fibre/test_geometry.c)
hasel_add_test(test_capacitance fibre/test_capacitance.c)
hasel_add_test(test_force_energy fibre/test_force_energy.c)
hasel_add_test(test_elastica fibre/test_elastica.c)
hasel_add_test(test_lens_modes fibre/test_lens_modes.c)
hasel_add_test(test_muscle muscle/test_muscle.c)
hasel_add_test(test_frechet muscle/test_frechet.c)
hasel_add_test(test_modelfile scene/test_modelfile.c)
hasel_add_test(test_scene scene/test_scene.c)
hasel_add_test(test_plot report/test_plot.c)
hasel_add_test(test_reports report/test_reports.c)
hasel_add_test(test_curve analysis/test_curve.c)
hasel_add_test(test_spice_export analysis/test_spice_export.c)
hasel_add_test(test_ringdown analysis/test_ringdown.c)
hasel_add_test(test_sweep_dynamics analysis/test_sweep_dynamics.c)
hasel_add_test(test_sweep analysis/test_sweep.c)
hasel_add_test(test_severity analysis/test_severity.c)
set_tests_properties(test_severity PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
hasel_add_test(test_muscle_bundle analysis/test_muscle_bundle.c)
hasel_add_test(test_muscle_circuit analysis/test_muscle_circuit.c)
set_tests_properties(test_muscle_circuit PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
hasel_add_test(test_capacitance_fe validation/test_capacitance_fe.c)
hasel_add_test(test_lens_mass validation/test_lens_mass.c)
hasel_add_test(test_pocket_fe validation/test_pocket_fe.c)
hasel_add_test(test_elastica_fe validation/test_elastica_fe.c)
hasel_add_test(test_seal2d_fe validation/test_seal2d_fe.c)
hasel_add_test(test_lens_modes_fe validation/test_lens_modes_fe.c)
# All ngspice bridge tests in one program: ngspice's state is global to the process.
hasel_add_test(test_ngspice_bridge circuit/test_ngspice_bridge.c)
set_tests_properties(test_ngspice_bridge PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
hasel_add_test(test_netlist circuit/test_netlist.c)
hasel_add_test(test_netlist_policy circuit/test_netlist_policy.c)
hasel_add_test(test_netlist_cards circuit/test_netlist_cards.c)
hasel_add_test(test_name_index test_name_index.c)
hasel_add_test(test_effects effects/test_effects.c)
hasel_add_test(test_lens_modes_effect effects/test_lens_modes_effect.c)
hasel_add_test(test_transient solve/test_transient.c)
hasel_add_test(test_waveforms solve/test_waveforms.c)
hasel_add_test(test_drive solve/test_drive.c)
hasel_add_test(test_cosim_circuit solve/test_cosim_circuit.c)
hasel_add_test(test_cosim_scale solve/test_cosim_scale.c)
set_tests_properties(test_cosim_scale PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
set_tests_properties(test_cosim_circuit PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
# The fixed-angle test compares with the ngspice program itself, run as a separate process.
find_program(NGSPICE_EXECUTABLE ngspice)
hasel_add_test(test_audit_devices circuit/test_audit_devices.c)
set_tests_properties(test_audit_devices PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
hasel_add_test(test_audit_currents circuit/test_audit_currents.c)
set_tests_properties(test_audit_currents PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
if(NGSPICE_EXECUTABLE)
  target_compile_definitions(test_cosim_circuit PRIVATE HASEL_NGSPICE_EXE="${NGSPICE_EXECUTABLE}")
  target_compile_definitions(test_audit_devices PRIVATE HASEL_NGSPICE_EXE="${NGSPICE_EXECUTABLE}")
  target_compile_definitions(test_audit_currents PRIVATE HASEL_NGSPICE_EXE="${NGSPICE_EXECUTABLE}")
  # The exported fibre (curve --format spice) in the ngspice program against the co-simulation.
  add_test(NAME cli_spice_export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_spice_export.sh
    $<TARGET_FILE:haselsim_cli> ${PROJECT_SOURCE_DIR} ${NGSPICE_EXECUTABLE} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(cli_spice_export PROPERTIES
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
endif()

add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sys/test_layers.sh ${PROJECT_SOURCE_DIR}/src)
add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:haselsim_cli>
  ${PROJECT_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# It runs netlists too: ngspice's own leaks are suppressed as for the bridge tests.
set_tests_properties(cli_errors PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
# The netlist policy against what ngspice itself opens and runs (strace; skipped without it).
hasel_add_test(policy_vs_ngspice circuit/policy_vs_ngspice.c)
set_tests_properties(policy_vs_ngspice PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
# The netlist policy's refusals through the command (issue 11's routes), and include folders.
add_test(NAME cli_netlist_policy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_netlist_policy.sh
  $<TARGET_FILE:haselsim_cli> ${PROJECT_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_netlist_policy PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")

# The confined children through the CLI: hang classes end, crashes are one line, nothing escapes.
add_test(NAME cli_confinement COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_confinement.sh
  $<TARGET_FILE:haselsim_cli> ${PROJECT_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_confinement PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")

# Stored answers of every example (tests/examples/answers/; refresh: build/tests/answers build/haselsim . --refresh).
# Normal build only: the sanitizer build runs the same code paths through the unit and CLI tests.
add_executable(answers examples/answers.c examples/schema.c)
target_link_libraries(answers PRIVATE PkgConfig::CJSON m hasel_warnings)
if(NOT HASEL_SANITIZE)
  add_test(NAME examples_answers COMMAND answers $<TARGET_FILE:haselsim_cli> ${PROJECT_SOURCE_DIR})
endif()

add_test(NAME cli_outdir COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_outdir.sh $<TARGET_FILE:haselsim_cli>
  ${PROJECT_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# SPICE conventions of netlist drives through the CLI (.tran, .meas, parameters, refused keys, sweeps).
add_test(NAME cli_conventions COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_conventions.sh $<TARGET_FILE:haselsim_cli>
  ${PROJECT_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_conventions PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")

# Charge retention in the force: closed form, ngspice alone, the exact ODE with the mechanics' C(t).
add_test(NAME cli_retention COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_retention.sh $<TARGET_FILE:haselsim_cli>
  ${PROJECT_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_retention PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")

# Fuzz harnesses: replayed on their seeds and saved crashes in every build, fuzzed with HASEL_FUZZ.
add_subdirectory(fuzz)
# The hard-case suite (stress scenes).
add_subdirectory(stress)

find_program(FREEFEM_EXECUTABLE FreeFem++-nw)
if(FREEFEM_EXECUTABLE)
  # Each stored FreeFEM table is recomputed on one row and checked against the table
  # (validation/check-freefem.sh), so a table cannot drift from the script that made it.
  function(hasel_freefem_check name edp csv row tolerance args results)
    add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validation/check-freefem.sh ${FREEFEM_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/validation/${edp} ${CMAKE_CURRENT_SOURCE_DIR}/validation/${csv} ${row} ${tolerance}
      ${args} ${results} ${ARGN}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endfunction()
  # The capacitance (reference-states.csv, refine 4) on the second row, partly zipped, at refine 1:
  # seconds instead of minutes; refine 1 differs from 4 by at most 2.3e-4
  # (validation/capacitance2d-convergence.md), so 5e-4.
  hasel_freefem_check(freefem_reproduces_reference capacitance2d.edp reference-states.csv 2 5e-4
    Lp=Lp_m,Le=Le_m,t=t_m,alpha0=alpha0_rad,alpha=alpha_rad,epsf=epsf,epsl=epsl,epso=epso
    C_per_width_F_per_m=C_per_width_F_per_m -refine 1)
  # The liquid's potential-flow moving mass (lensflow-states.csv, N = 800), second row, at N = 200
  # (two seconds): 2.5e-5 from N = 800 at rest, so 1e-4.
  hasel_freefem_check(freefem_reproduces_lensflow lensflow2d.edp lensflow-states.csv 2 1e-4
    Lp=Lp_m,alpha0=alpha0_rad,alpha=alpha_rad mass_over_rho_w_A=mass_over_rho_w_A -n 200)
  # The fluid pocket's elastica corner (pocket-corners.csv, N = 6000), 1.2 rad, at N = 1000
  # (a second): 1.8e-5 from N = 6000 at most, so 5e-5.
  hasel_freefem_check(freefem_reproduces_pocket pocket2d.edp pocket-corners.csv 4 5e-5 alpha=alpha_rad
    virtual_kink_over_lambda=virtual_kink_over_lambda,extra_length_over_lambda=extra_length_over_lambda,fillet_area_over_lambda2=fillet_area_over_lambda2
    -n 1000)
  # The zipping front's corner in the field (pocket-field-corners.csv, N = 1000), 1.2 rad on the
  # optimum's stroke, at N = 250 (seconds): 6e-8 from N = 500 and 1000 at most, so 1e-6.
  hasel_freefem_check(freefem_reproduces_pocketfield pocketfield2d.edp pocket-field-corners.csv 3 1e-6
    alpha=alpha_rad,b=g_over_lambda
    far_tension=far_tension_over_T,front_reaction=front_reaction_over_T,virtual_kink_over_lambda=virtual_kink_over_lambda,extra_length_over_lambda=extra_length_over_lambda,fillet_area_over_lambda2=fillet_area_over_lambda2
    -n 250)
  # The film's elastica at the seal (elastica-states.csv, n = 2000), the paper's optimum, at
  # n = 200 (a fraction of a second): 4e-10 from n = 2000, so 1e-8.
  hasel_freefem_check(freefem_reproduces_elastica elastica2d.edp elastica-states.csv 1 1e-8
    T=T_N_m,theta=theta_rad,t=t_m,E=E_Pa,nu=nu peak_stress_Pa=peak_stress_Pa -n 200)
  # The 2-D film at the seal (seal2d-states.csv), the optimum at a corner element of t/100, at
  # t/10 (three seconds): the beam stresses t/2 to 2t from the corner move by 8e-4 at most, and by
  # 3e-3 at most over the table's corner meshes t/10 to t/1000 (the mesh's scatter), so 5e-3.
  hasel_freefem_check(freefem_reproduces_seal2d seal2d.edp seal2d-states.csv 4 5e-3
    T=T_N_m,theta=theta_rad,t=t_m,E=E_Pa,nu=nu beam_d0.5_Pa=beam_t2_Pa,beam_d1_Pa=beam_t_Pa,beam_d2_Pa=beam_2t_Pa
    -hc 0.1)
  # The coupled transient of the lens modes (lensmodes-transient.csv, N = 200, 23 shapes, dt 5 us):
  # a time series, not a row, so its own script re-runs it coarser (a second) over the whole record.
  add_test(NAME freefem_reproduces_lensmodes
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validation/check-lensmodes.sh ${FREEFEM_EXECUTABLE}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()

add_executable(bench_curve bench/bench_curve.c)
target_include_directories(bench_curve PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bench_curve PRIVATE haselsim m hasel_warnings)

add_executable(bench_cosim bench/bench_cosim.c)
target_include_directories(bench_cosim PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(bench_cosim PRIVATE HASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_cosim PRIVATE haselsim m hasel_warnings)

# Work-precision (docs/accuracy.md): the full sweep is a benchmark; its --quick smoke run is a test.
add_executable(bench_accuracy bench/bench_accuracy.c)
target_include_directories(bench_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(bench_accuracy PRIVATE HASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_accuracy PRIVATE haselsim m hasel_warnings)
add_test(NAME bench_accuracy_quick COMMAND bench_accuracy --quick --out ${CMAKE_CURRENT_BINARY_DIR}/accuracy-quick)
set_tests_properties(bench_accuracy_quick PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")

add_executable(bench_effects bench/bench_effects.c)
target_include_directories(bench_effects PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(bench_effects PRIVATE haselsim m hasel_warnings)

# What each refinement of the lumped fibre costs per run (docs/accuracy.md): one row per refinement.
add_executable(bench_refinements bench/bench_refinements.c)
target_include_directories(bench_refinements PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(bench_refinements PRIVATE HASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_refinements PRIVATE haselsim PkgConfig::CJSON PkgConfig::GSL m hasel_warnings)

# Packaging, not memory: a consumer program built without sanitizers cannot load an ASan library.
if(NOT HASEL_SANITIZE)
  add_test(NAME install_and_link COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check-install.sh ${PROJECT_BINARY_DIR})
endif()

# The optimiser: unit tests, its benchmark, and the same search on 1 and 2 MPI ranks compared bit for bit.
hasel_add_test(test_es optimize/test_es.c)
hasel_add_test(test_cost optimize/test_cost.c)
hasel_add_test(test_optimize optimize/test_optimize.c)
hasel_add_test(test_driver optimize/test_driver.c)
set_tests_properties(test_driver PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
add_executable(bench_optimize bench/bench_optimize.c)
target_include_directories(bench_optimize PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(bench_optimize PRIVATE HASEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_optimize PRIVATE haselsim PkgConfig::GSL m hasel_warnings)
add_test(NAME cli_optimize COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_optimize.sh $<TARGET_FILE:haselsim_cli>
  ${PROJECT_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_optimize PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
add_test(NAME optimize_constrained COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/optimize/test_constrained.sh
  $<TARGET_FILE:haselsim_cli> ${PROJECT_SOURCE_DIR} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(optimize_constrained PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/circuit/lsan.supp:print_suppressions=0")
if(MPI_C_FOUND)
  add_test(NAME mpi_optimize_bit_identical
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/optimize/test_mpi.sh $<TARGET_FILE:haselsim_cli> ${PROJECT_SOURCE_DIR}
      ${MPIEXEC_EXECUTABLE}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # Open MPI's and ngspice's own allocations are not ours to audit.
  set_tests_properties(mpi_optimize_bit_identical PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
