find_package(SUNDIALS 6.4 REQUIRED)

add_library(fivebar_dae options.cpp sundials.cpp system.cpp dae_plant.cpp)
target_link_libraries(fivebar_dae
  PUBLIC fivebar_model fivebar_controller fivebar_plant SUNDIALS::ida_shared SUNDIALS::nvecserial_shared
         SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  PRIVATE fivebar_flags)
