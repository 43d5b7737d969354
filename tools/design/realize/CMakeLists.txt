# realize: second-order sections, structure choice, Q31 scaling, quantization, verification and
# code generation (README.md).
add_library(nanoservo_realize STATIC
  src/section_plan.cpp
  src/section_math.cpp
  src/structure.cpp
  src/delta_system.cpp
  src/loop_simulation.cpp
  src/block_scaling.cpp
  src/controller_realization.cpp
  src/codegen.cpp
  src/controller_table.cpp)
# The firmware headers are public (the tables are firmware types). This is host code: it gets the
# host warning set, not the firmware's (-Wnull-dereference misfires on libstdc++ containers).
target_link_libraries(nanoservo_realize
  PUBLIC nanoservo_design_headers nanoservo_lti nlohmann_json::nlohmann_json
  PRIVATE nanoservo_host_flags)
