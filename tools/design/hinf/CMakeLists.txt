# H-infinity stabilizer synthesis: Riccati solver, γ-iteration, mixed-sensitivity problem builder.
add_library(nanoservo_hinf STATIC
  riccati.cpp
  synthesis.cpp
  sweep.cpp
  mixed_sensitivity.cpp
  discrete_loop.cpp
  stage_designs.cpp
  uncertainty_weight.cpp
)
target_link_libraries(nanoservo_hinf PUBLIC nanoservo_lti nanoservo_design_headers nanoservo_host_flags)
# The robustness certificate uses the documented stage mass split (header only).
