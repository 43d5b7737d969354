# A design file's [adaptive] table reaches design.json (blocks.adaptive), the generated header
# (.adaptive) and both controllers of controller.bin (firmware/blob/README.md, "Controller":
# the eight f32 parameters end each controller, so the blob's last 32 bytes are the Q31
# controller's and the 32 before its six scalars the f32 controller's).
#   -DNANOSERVO=<program> -DDESIGN=<paper-50hz.toml> -DWORK=<scratch dir>
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
file(READ "${DESIGN}" text)
# step_size 0.25 = 0x3E800000, forgetting_rate 2^-12 = 0x39800000 (little-endian in the blob).
string(APPEND text "\n[adaptive]\nstep_size = 0.25\nforgetting_rate = 0.000244140625\n")
file(WRITE "${WORK}/tuned.toml" "${text}")
execute_process(
  COMMAND "${NANOSERVO}" design "${WORK}/tuned.toml" --out "${WORK}/out" --no-plots --quiet
  RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "nanoservo design failed (${status}):\n${out}${err}")
endif()
file(READ "${WORK}/out/design.json" json)
string(JSON step GET "${json}" blocks adaptive step_size)
string(JSON rate GET "${json}" blocks adaptive forgetting_rate)
string(JSON floor GET "${json}" blocks adaptive power_floor_um2)
if(NOT step MATCHES "^0\\.250*$" OR NOT rate MATCHES "^0\\.0002441406250*$"
   OR NOT floor MATCHES "^2(\\.0*)?$")
  message(FATAL_ERROR "design.json blocks.adaptive: step_size ${step}, forgetting_rate ${rate}, "
                      "power_floor_um2 ${floor}; expected 0.25, 0.000244140625, 2")
endif()
file(READ "${WORK}/out/controller.hpp" header)
set(tuned "{0x1p+0F, 0x1p-1F, 0x1.8p+0F, 0x1p-12F, 0x1p-12F, 0x1p-2F, 0x1p+1F, 0x1p+0F}")
string(FIND "${header}" "/* .adaptive = */ ${tuned}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "controller.hpp has no .adaptive with the tuned step_size and forgetting_rate")
endif()
file(SIZE "${WORK}/out/controller.bin" size)
math(EXPR q31_at "${size} - 32")
# The f32 controller's parameters end where the Q31 controller's sections start, unknown here;
# the Q31 controller's are the blob's last 32 bytes.
file(READ "${WORK}/out/controller.bin" q31 OFFSET ${q31_at} HEX)
set(expected "0000803f0000003f0000c03f00008039000080390000803e000000400000803f")
if(NOT q31 STREQUAL expected)
  message(FATAL_ERROR "controller.bin's last 32 bytes are ${q31}, expected ${expected}")
endif()
file(READ "${WORK}/out/controller.bin" version OFFSET 4 LIMIT 4 HEX)
if(NOT version STREQUAL "02000000")
  message(FATAL_ERROR "controller.bin format version ${version}, expected 02000000")
endif()
message(STATUS "[adaptive] reached design.json, controller.hpp and controller.bin (${size} bytes)")
