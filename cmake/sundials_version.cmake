# fivebar is written against the SUNDIALS 6 API (SUNContext created with
# SUNContext_Create(void*, ...), realtype, IDA's 6.x linear-solver calls);
# SUNDIALS 7 changed those signatures. Any other major version is refused at
# configure time with the version found and where, instead of failing later
# inside dae/sundials.cpp. Also included by the installed package's config
# and run by a test with made-up versions (tests/package/).
function(fivebar_check_sundials_version version where)
  if(NOT version MATCHES "^6\\.([0-9]+)")
    message(FATAL_ERROR
      "fivebar needs SUNDIALS 6.4 or a later 6.x (it uses the SUNDIALS 6 API); "
      "found SUNDIALS ${version} at ${where}. Install Debian 12's libsundials-dev "
      "(6.4) or point CMAKE_PREFIX_PATH at a SUNDIALS 6 install.")
  endif()
  if(version VERSION_LESS 6.4)
    message(FATAL_ERROR
      "fivebar needs SUNDIALS 6.4 or a later 6.x; found SUNDIALS ${version} at ${where}.")
  endif()
endfunction()

macro(fivebar_find_sundials)
  # no version in the call: a SUNDIALS 7 must reach the check above, not be
  # skipped as "not found" by its config's same-major compatibility rule
  find_package(SUNDIALS CONFIG REQUIRED)
  fivebar_check_sundials_version("${SUNDIALS_VERSION}" "${SUNDIALS_DIR}")
endmacro()
