# model: the design file, internal-model units, antiwindup, the discrete loop and its analysis,
# and the `nanoservo design` subcommand.
add_library(nanoservo_design STATIC
  src/antiwindup.cpp
  src/antiwindup_search.cpp
  src/continuous_design.cpp
  src/dead_zone_cost.cpp
  src/design_spec.cpp
  src/discrete_design.cpp
  src/loop_analysis.cpp
  src/stabilizer.cpp
  src/pipeline.cpp
  src/report.cpp)
target_include_directories(nanoservo_design PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_link_libraries(nanoservo_design
  PUBLIC nanoservo_design_headers nanoservo_lti nanoservo_hinf nanoservo_realize nanoservo_plot
  PRIVATE nanoservo_config nanoservo_host_flags)

# `nanoservo design`
add_library(nanoservo_design_cli STATIC src/design_command.cpp)
target_link_libraries(nanoservo_design_cli PRIVATE nanoservo_design nanoservo_cli_support
  nanoservo_plot nanoservo_host_flags)
nanoservo_register_subcommand(nanoservo_design_cli NANOSERVO_HAVE_DESIGN)
