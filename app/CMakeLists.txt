add_library(fivebar_app STATIC model_command.cpp gains_command.cpp validate_command.cpp stop_signals.cpp sweep_command.cpp mechanism_command.cpp)
target_link_libraries(fivebar_app PUBLIC fivebar_model fivebar_controller fivebar_validation fivebar_report nlohmann_json::nlohmann_json PRIVATE $<BUILD_INTERFACE:fivebar_flags>)
if(FIVEBAR_MPI)
  target_link_libraries(fivebar_app PRIVATE fivebar_sweep_mpi)
  target_compile_definitions(fivebar_app PRIVATE FIVEBAR_HAVE_MPI)
endif()

add_executable(fivebar main.cpp)
target_link_libraries(fivebar PRIVATE fivebar_app CLI11::CLI11 fivebar_flags)
target_compile_definitions(fivebar PRIVATE FIVEBAR_VERSION="${PROJECT_VERSION}")
# scripts/demo and the docs call build/fivebar: keep the executable at the top of the build tree.
set_target_properties(fivebar PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
