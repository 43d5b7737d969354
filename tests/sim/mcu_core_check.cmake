# The simulated plant's stepping core builds for the MCU (processor in the loop) with the strict
# firmware flags, and its object references no libm symbol: only + - * / and libgcc's IEEE
# soft-double helpers, so host and target results can be bit-identical.
# Inputs: CXX (arm-none-eabi-g++), NM, SOURCE, INCLUDES_FILE (the include roots, one a line),
# WORK.
set(flags -std=c++20 -O2 -mthumb -fno-exceptions -fno-rtti -ffp-contract=off -Wall -Wextra
          -Wpedantic -Wconversion -Wsign-conversion -Wdouble-promotion -Wshadow -Wcast-align
          -Wnull-dereference -Wold-style-cast -Werror)
file(STRINGS "${INCLUDES_FILE}" include_dirs)
set(includes "")
foreach(dir IN LISTS include_dirs)
  list(APPEND includes "-I${dir}")
endforeach()
file(MAKE_DIRECTORY "${WORK}")
foreach(cpu m4f m3)
  if(cpu STREQUAL "m4f")
    set(arch -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard)
  else()
    set(arch -mcpu=cortex-m3)
  endif()
  execute_process(COMMAND "${CXX}" ${flags} ${arch} ${includes} -c "${SOURCE}" -o "${WORK}/plant_${cpu}.o"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "plant core does not build for ${cpu}:\n${err}")
  endif()
  execute_process(COMMAND "${NM}" -u "${WORK}/plant_${cpu}.o" OUTPUT_VARIABLE undefined
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "nm failed on the plant core (${cpu}, exit ${rc}):\n${err}")
  endif()
  string(REGEX MATCHALL "[ \t]U [A-Za-z_0-9]+" symbols "${undefined}")
  foreach(symbol IN LISTS symbols)
    string(REGEX REPLACE ".*U " "" name "${symbol}")
    if(NOT name MATCHES "^(__aeabi_[a-z0-9]+|memcpy|memset|memmove)$")
      message(FATAL_ERROR "plant core (${cpu}) references ${name}: not allowed in the step")
    endif()
  endforeach()
endforeach()
