# The fault-injection suite (docs/validation.md, "Fault injection"): its own
# copy of the libraries, compiled with FIVEBAR_FAULT_INJECTION so that
# fault::on() can be switched; the libraries everyone else links are built
# without it and carry no live fault path.
fivebar_find_sundials()
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED)

set(faulty_sources "")
foreach(room fivebar_model fivebar_controller fivebar_dae_options fivebar_dae fivebar_ode_options fivebar_ode fivebar_scenario fivebar_validation)
  get_target_property(dir ${room} SOURCE_DIR)
  get_target_property(sources ${room} SOURCES)
  foreach(src ${sources})
    if(src MATCHES "^\\$<")  # generator expressions (the odeint backend's objects): built again below
      continue()
    endif()
    if(src MATCHES "^sweep")  # sweeps have no fault site and the suite runs none: not built twice
      continue()
    endif()
    list(APPEND faulty_sources ${dir}/${src})
  endforeach()
endforeach()

# the odeint backend again, optimised like the rest (no fault sites in it)
add_library(fivebar_faulty_odeint OBJECT ${PROJECT_SOURCE_DIR}/ode/dense_stepper.cpp)
set_target_properties(fivebar_faulty_odeint PROPERTIES CXX_STANDARD 17)
target_include_directories(fivebar_faulty_odeint PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fivebar_faulty_odeint PRIVATE -O2)
target_link_libraries(fivebar_faulty_odeint PRIVATE Boost::headers fivebar_flags)

add_library(fivebar_faulty STATIC ${faulty_sources} $<TARGET_OBJECTS:fivebar_faulty_odeint>)
target_compile_definitions(fivebar_faulty PUBLIC FIVEBAR_FAULT_INJECTION)
# optimised in every preset (debug and asan too): the suite integrates the
# full default run about twenty times, which takes minutes at -O0
target_compile_options(fivebar_faulty PRIVATE -O2)
target_include_directories(fivebar_faulty PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fivebar_faulty
  PUBLIC Eigen3::Eigen fivebar_plant nlohmann_json::nlohmann_json SUNDIALS::ida_shared SUNDIALS::nvecserial_shared
         SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  PRIVATE yaml-cpp fivebar_flags)

add_executable(fivebar_fault_tests fault_test.cpp)
target_link_libraries(fivebar_fault_tests PRIVATE fivebar_faulty GTest::gtest_main fivebar_flags)
gtest_discover_tests(fivebar_fault_tests DISCOVERY_TIMEOUT 60)
