# Fails, listing the files, if clang-format would change any firmware, HAL or closed-loop source
# (the code that builds for the MCU).
file(GLOB_RECURSE sources
  ${ROOT}/firmware/*.hpp ${ROOT}/firmware/*.cpp ${ROOT}/hal/*.hpp ${ROOT}/hal/*.cpp
  ${ROOT}/sim/closed_loop/*.hpp)
set(unformatted "")
foreach(source IN LISTS sources)
  execute_process(COMMAND ${CLANG_FORMAT} --dry-run --Werror ${source}
                  RESULT_VARIABLE result OUTPUT_QUIET ERROR_QUIET)
  if(NOT result EQUAL 0)
    list(APPEND unformatted ${source})
  endif()
endforeach()
if(unformatted)
  string(REPLACE ";" "\n  " listing "${unformatted}")
  message(FATAL_ERROR "clang-format would change these files (run clang-format -i):\n  ${listing}")
endif()
list(LENGTH sources count)
message(STATUS "${count} firmware/HAL files are formatted")
