# The ODE plant's options: no Boost needed (see dae/CMakeLists.txt).
add_library(fivebar_ode_options options.cpp)
add_library(fivebar::ode_options ALIAS fivebar_ode_options)
target_link_libraries(fivebar_ode_options PUBLIC fivebar_model PRIVATE $<BUILD_INTERFACE:fivebar_flags>)
if(FIVEBAR_FUZZ)
  return()
endif()

find_package(Boost 1.74 REQUIRED)

# Boost 1.74's uBLAS (needed by odeint's rosenbrock4) does not compile as
# C++20; the one file that includes it is built as C++17 (dense_stepper.hpp).
# Its objects go into fivebar_ode: Boost stays a build-time, header-only need.
add_library(fivebar_odeint_backend OBJECT dense_stepper.cpp)
set_target_properties(fivebar_odeint_backend PROPERTIES CXX_STANDARD 17)
target_include_directories(fivebar_odeint_backend PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fivebar_odeint_backend PRIVATE Boost::headers fivebar_flags)
# Without NDEBUG (the sanitizer and debug presets) uBLAS re-verifies every
# LU by a matrix product against a sqrt(eps) tolerance, which the
# ill-conditioned iteration matrices of stiff runs can fail; the stepper and
# the test of its LU loops (tests/CMakeLists.txt) compile without those
# self-checks in every build type, so both see the same uBLAS.
target_compile_definitions(fivebar_odeint_backend PRIVATE BOOST_UBLAS_NDEBUG)

add_library(fivebar_ode system.cpp ode_plant.cpp stepper_choice.cpp mechanism_ode.cpp $<TARGET_OBJECTS:fivebar_odeint_backend>)
add_library(fivebar::ode ALIAS fivebar_ode)
target_link_libraries(fivebar_ode PUBLIC fivebar_ode_options fivebar_model fivebar_controller fivebar_plant
                      PRIVATE $<BUILD_INTERFACE:fivebar_flags>)
