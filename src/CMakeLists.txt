# libhaselsim (all physics, files and reports) and the thin haselsim CLI.
# Every file of effects/ is an effect (or the registry): a new one is picked up without a line here.
file(GLOB HASEL_EFFECT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/effects/*.c)
set(HASEL_LIB_SOURCES
  circuit/ngspice_bridge.c circuit/netlist.c circuit/netlist_cards.c circuit/audit.c circuit/netlist_policy.c
  status.c units.c name_index.c sys/cleanup.c sys/blob.c sys/sandbox.c
  fibre/fibre.c fibre/geometry.c fibre/capacitance.c fibre/force.c fibre/breakdown.c fibre/energy.c fibre/elastica.c fibre/lens_modes.c fibre/pocket.c fibre/pocket_field.c
  muscle/muscle.c muscle/frechet.c
  scene/inifile.c scene/modelfile.c scene/scene.c scene/scene_optimize.c
  ${HASEL_EFFECT_SOURCES}
  drive/drive.c solve/model.c solve/transient.c solve/cosim.c solve/cosim_child.c solve/cosim_scene.c
  analysis/freqresp.c report/freqresp_report.c
  analysis/analysis.c analysis/curve.c analysis/sweep.c analysis/ringdown.c analysis/severity.c analysis/bundle.c analysis/root.c analysis/muscle_circuit.c
  optimize/es.c optimize/cost.c optimize/distribute.c analysis/optimize_circuit.c analysis/optimize_driver.c analysis/optimize.c
  report/outfile.c report/json.c report/outdir.c report/plot.c report/curve_report.c report/spice_export.c report/run_report.c report/cosim_report.c
  report/sweep_report.c report/severity_report.c report/muscle_report.c report/optimize_report.c)

add_library(haselsim SHARED ${HASEL_LIB_SOURCES})
set_target_properties(haselsim PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  C_VISIBILITY_PRESET default)
target_include_directories(haselsim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/haselsim>)
target_compile_definitions(haselsim PUBLIC _POSIX_C_SOURCE=200809L)
target_link_libraries(haselsim PUBLIC PkgConfig::GSL
  PRIVATE SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
  SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixband_shared SUNDIALS::sunlinsolband_shared PkgConfig::INIH PkgConfig::CJSON m hasel_warnings)

# The ngspice bridge (src/circuit/) is the only user of libngspice.
target_link_libraries(haselsim PRIVATE PkgConfig::NGSPICE)
# The confined child (sys/sandbox.c): seccomp filters; the folders ngspice reads its code models
# and start-up scripts from are allowed to it (solve/cosim_child.c).
target_link_libraries(haselsim PRIVATE PkgConfig::SECCOMP)
pkg_get_variable(HASEL_NGSPICE_LIBDIR ngspice libdir)
pkg_get_variable(HASEL_NGSPICE_PREFIX ngspice prefix)
target_compile_definitions(haselsim PRIVATE HASEL_NGSPICE_CODEMODEL_DIR="${HASEL_NGSPICE_LIBDIR}/ngspice"
  HASEL_NGSPICE_SCRIPT_DIR="${HASEL_NGSPICE_PREFIX}/share/ngspice")

# optimize/distribute.c spreads an optimisation's evaluations over MPI ranks when MPI is found.
if(MPI_C_FOUND)
  target_link_libraries(haselsim PRIVATE MPI::MPI_C)
  target_compile_definitions(haselsim PRIVATE HASEL_HAVE_MPI=1)
endif()

add_executable(haselsim_cli cli/main.c cli/curve.c cli/run.c)
set_target_properties(haselsim_cli PROPERTIES OUTPUT_NAME haselsim RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(haselsim_cli PRIVATE HASEL_VERSION="${PROJECT_VERSION}"
  # The folders a netlist may include from by default (cli/run.c, circuit/netlist_policy.h).
  HASEL_NETLISTS_DIR="${PROJECT_SOURCE_DIR}/netlists"
  HASEL_INSTALLED_NETLISTS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/haselsim/netlists")
target_link_libraries(haselsim_cli PRIVATE haselsim PkgConfig::CJSON hasel_warnings)
set_target_properties(haselsim_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

install(TARGETS haselsim haselsim_cli
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/haselsim
  FILES_MATCHING PATTERN "*.h" PATTERN "cli" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/haselsim/models)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/netlists/ DESTINATION ${CMAKE_INSTALL_DATADIR}/haselsim/netlists)
# The .pc file finds its prefix from its own location, so an installed tree can be moved.
file(RELATIVE_PATH HASEL_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
configure_file(haselsim.pc.in ${PROJECT_BINARY_DIR}/haselsim.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/haselsim.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
