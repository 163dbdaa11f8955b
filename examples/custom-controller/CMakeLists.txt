# A project of its own that uses an installed fivebar: a user-written PID
# controller, a GoogleTest that runs it against both plants, and a program
# that writes the run's files and report.html. Configure with
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<where fivebar is installed>
cmake_minimum_required(VERSION 3.25)
project(fivebar_custom_controller LANGUAGES CXX)

find_package(fivebar 0.1 CONFIG REQUIRED)
find_package(GTest REQUIRED)

add_library(pid_controller pid_controller.cpp)
target_link_libraries(pid_controller PUBLIC fivebar::controller)

add_executable(run_pid run_pid.cpp)
target_link_libraries(run_pid PRIVATE pid_controller fivebar::fivebar)

enable_testing()
add_executable(pid_controller_test pid_controller_test.cpp)
target_link_libraries(pid_controller_test PRIVATE pid_controller fivebar::validation GTest::gmock GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(pid_controller_test)
