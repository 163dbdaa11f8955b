add_library(fivebar_report run_files.cpp figures.cpp report.cpp text.cpp sweep_report.cpp mechanism_report.cpp)
add_library(fivebar::report ALIAS fivebar_report)
target_link_libraries(fivebar_report
  PUBLIC fivebar_model nlohmann_json::nlohmann_json
  PRIVATE fivebar_validation $<BUILD_INTERFACE:fivebar_flags>)

# scripts/reproduce-paper: the paper's Section IV runs and docs/paper-reproduction.md
if(FIVEBAR_BUILD_TOOLS)
  add_executable(fivebar-paper-page paper_reproduction.cpp)
  target_link_libraries(fivebar-paper-page PRIVATE fivebar_report fivebar_validation fivebar_controller fivebar_flags)
  set_target_properties(fivebar-paper-page PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
