add_library(fivebar_controller controller.cpp sensitivities.cpp baselines.cpp saturation.cpp output_feedback.cpp gain_design.cpp sampled.cpp mechanism_compensator.cpp)
add_library(fivebar::controller ALIAS fivebar_controller)
target_link_libraries(fivebar_controller PUBLIC fivebar_model PRIVATE $<BUILD_INTERFACE:fivebar_flags>)
