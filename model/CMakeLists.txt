add_library(fivebar_model
  errors.cpp
  parameters.cpp
  serial_dynamics.cpp
  constraint.cpp
  kinematics.cpp
  reduced_dynamics.cpp
  self_check.cpp
  mechanism.cpp
  planar_linkage.cpp
  five_bar_mechanism.cpp
  cross_check.cpp
  lu_kernels.cpp)
add_library(fivebar::model ALIAS fivebar_model)
# Headers are included by their room's path ("model/parameters.hpp"), from
# the source tree when building and from <prefix>/include/fivebar installed.
target_include_directories(fivebar_model PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fivebar>)
target_compile_features(fivebar_model PUBLIC cxx_std_20)
target_link_libraries(fivebar_model PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:fivebar_flags>)
