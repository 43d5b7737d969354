# Every column of the trace.csv that `nanoservo sim` writes is named in sim/README.md's
# "trace.csv" table (the file's header carries no units; the table is where a user finds them).
# The adaptive mode's trace, whose header is every other mode's plus model_gain.
# Inputs: NANOSERVO, README, OUT.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${NANOSERVO} sim --scenario table1-50hz --aw adaptive --no-plots --out ${OUT}
                RESULT_VARIABLE status OUTPUT_QUIET ERROR_VARIABLE errors)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "nanoservo sim exited ${status}: ${errors}")
endif()
file(STRINGS ${OUT}/trace.csv header LIMIT_COUNT 1)
string(REPLACE "," ";" columns "${header}")
file(READ ${README} readme)
string(FIND "${readme}" "### trace.csv" section)
if(section EQUAL -1)
  message(FATAL_ERROR "${README} has no '### trace.csv' section")
endif()
string(SUBSTRING "${readme}" ${section} 3000 table)
foreach(column IN LISTS columns)
  string(FIND "${table}" "`${column}`" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "trace.csv column '${column}' is not in ${README}'s trace.csv table")
  endif()
endforeach()
file(REMOVE_RECURSE ${OUT})
