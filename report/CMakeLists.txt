add_library(fivebar_report run_files.cpp figures.cpp report.cpp)
target_link_libraries(fivebar_report
  PUBLIC fivebar_model nlohmann_json::nlohmann_json
  PRIVATE fivebar_validation fivebar_flags)
