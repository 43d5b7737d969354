# Host tools: strict, but Eigen and the other header libraries are system includes.
add_library(nanoservo_host_flags INTERFACE)
target_compile_options(nanoservo_host_flags INTERFACE -Wall -Wextra -Wshadow -Werror -ffp-contract=off)

# float-cast-overflow is named explicitly: GCC's -fsanitize=undefined leaves it out, and an
# out-of-range float-to-integer conversion is exactly what a configuration value can cause
# (PhaseAccumulator::phase_for had one).
option(NANOSERVO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(NANOSERVO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

# A library that provides one `nanoservo` subcommand registers itself here; tools/cli links it
# into the program and defines the macro that makes main() call its add_*_command().
function(nanoservo_register_subcommand library define)
  set_property(GLOBAL APPEND PROPERTY NANOSERVO_SUBCOMMANDS ${library})
  set_property(GLOBAL APPEND PROPERTY NANOSERVO_SUBCOMMAND_DEFINES ${define})
endfunction()
