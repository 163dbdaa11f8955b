# The DAE plant's options (parsed from scenarios) need no SUNDIALS: a
# library of their own, which the scenario parser and its fuzz build link.
add_library(fivebar_dae_options options.cpp)
add_library(fivebar::dae_options ALIAS fivebar_dae_options)
target_link_libraries(fivebar_dae_options PUBLIC fivebar_model PRIVATE $<BUILD_INTERFACE:fivebar_flags>)
if(FIVEBAR_FUZZ)
  return()
endif()

fivebar_find_sundials()

add_library(fivebar_dae sundials.cpp kernels.cpp system.cpp dae_plant.cpp mechanism_dae.cpp)
add_library(fivebar::dae ALIAS fivebar_dae)
target_link_libraries(fivebar_dae
  PUBLIC fivebar_dae_options fivebar_model fivebar_controller fivebar_plant SUNDIALS::ida_shared SUNDIALS::nvecserial_shared
         SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  PRIVATE $<BUILD_INTERFACE:fivebar_flags>)
