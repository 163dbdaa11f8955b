find_package(Boost 1.74 REQUIRED)

# Boost 1.74's uBLAS (needed by odeint's rosenbrock4) does not compile as
# C++20; the one file that includes it is built as C++17 (dense_stepper.hpp).
add_library(fivebar_odeint_backend OBJECT dense_stepper.cpp)
set_target_properties(fivebar_odeint_backend PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
target_include_directories(fivebar_odeint_backend PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fivebar_odeint_backend PRIVATE Boost::headers fivebar_flags)

add_library(fivebar_ode options.cpp system.cpp ode_plant.cpp $<TARGET_OBJECTS:fivebar_odeint_backend>)
target_link_libraries(fivebar_ode PUBLIC fivebar_model fivebar_controller fivebar_plant PRIVATE fivebar_flags)
