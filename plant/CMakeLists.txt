add_library(fivebar_plant INTERFACE)
add_library(fivebar::plant ALIAS fivebar_plant)
target_link_libraries(fivebar_plant INTERFACE fivebar_model)
