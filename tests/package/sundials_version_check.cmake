# cmake -DVERSION=x.y.z -P sundials_version_check.cmake: runs fivebar's
# SUNDIALS version check on a made-up version (tests/CMakeLists.txt).
include(${CMAKE_CURRENT_LIST_DIR}/../../cmake/sundials_version.cmake)
fivebar_check_sundials_version("${VERSION}" "/made/up/prefix")
message(STATUS "SUNDIALS ${VERSION} accepted")
