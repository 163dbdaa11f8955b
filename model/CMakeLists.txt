add_library(fivebar_model
  errors.cpp
  parameters.cpp
  serial_dynamics.cpp
  constraint.cpp
  kinematics.cpp
  reduced_dynamics.cpp
  self_check.cpp)
add_library(fivebar::model ALIAS fivebar_model)
target_include_directories(fivebar_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fivebar_model PUBLIC Eigen3::Eigen PRIVATE fivebar_flags)
