# Install rules and the exported CMake package: after
#   cmake --install <build> --prefix P
# a project finds fivebar with find_package(fivebar CONFIG REQUIRED) and
# CMAKE_PREFIX_PATH=P, and links fivebar::fivebar or one room's target
# (docs/library.md).
include(CMakePackageConfigHelpers)

set(_fivebar_libraries
  fivebar_model fivebar_controller fivebar_plant fivebar_dae_options fivebar_dae
  fivebar_ode_options fivebar_ode fivebar_scenario fivebar_validation fivebar_report)
foreach(lib ${_fivebar_libraries})
  string(REGEX REPLACE "^fivebar_" "" _name ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${_name})
endforeach()

install(TARGETS ${_fivebar_libraries} fivebar_all EXPORT fivebarTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS fivebar RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# the headers, by room, under include/fivebar (the include directory the
# targets carry), so that "model/parameters.hpp" resolves as in the tree;
# not the MPI engine's, whose library only the command links, nor the YAML
# reader's (it includes yaml-cpp, a private dependency of the parsers)
foreach(room model controller plant dae ode validation report)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${room}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fivebar/${room}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "sweep_mpi.hpp" EXCLUDE PATTERN "yaml_reader.hpp" EXCLUDE)
endforeach()

set(_fivebar_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/fivebar)
install(EXPORT fivebarTargets NAMESPACE fivebar:: DESTINATION ${_fivebar_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fivebarConfig.cmake.in
  ${PROJECT_BINARY_DIR}/fivebarConfig.cmake INSTALL_DESTINATION ${_fivebar_cmake_dir})
# 0.x: a minor version may change the API, so only the same minor matches
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fivebarConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fivebarConfig.cmake ${PROJECT_BINARY_DIR}/fivebarConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/sundials_version.cmake
        DESTINATION ${_fivebar_cmake_dir})
