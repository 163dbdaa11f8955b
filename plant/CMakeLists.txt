add_library(fivebar_plant INTERFACE)
target_include_directories(fivebar_plant INTERFACE ${PROJECT_SOURCE_DIR})
