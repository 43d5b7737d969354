# `nanoservo sim --all` (a README command) runs every scenario and writes report.md whose tables
# hold the paper's Tables I and II beside the simulated figures.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${NANOSERVO} sim --all --no-plots --no-trace --out ${OUT}
                RESULT_VARIABLE status OUTPUT_QUIET ERROR_VARIABLE errors)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "nanoservo sim --all exited ${status}: ${errors}")
endif()
file(READ ${OUT}/report.md report)
foreach(expected "## Table I" "## Table II" "231.8 nm" "## Fig. 19" "## Fig. 14"
                 "## Fig. 14 with the robust-mode design" "## Fig. 19 with the robust-mode design"
                 "| linear loop f32 / q31 |" "## The paper's claim" "**Verdict.**"
                 # The Q31 table2 run without antiwindup is stopped by the supervisor; the
                 # report must say so next to its "diverged" verdict.
                 "run without antiwindup counts as diverged because the supervisor latched"
                 # The Q31-against-f32 rule on every pair (report_format_rule.cpp), and
                 # Table I's clip counts.
                 "## Q31 against float32" "**Summary:** " "| table1-5hz | nominal | robust | paper |"
                 "| f32 clipped σ1 / σ2, sat[u]_m |"
                 # Fig. 17 beside the paper's loop shape (report_loop_shape.cpp): the comparison
                 # runs, their table rows and the verdict sentence drawn from them.
                 "## Fig. 17 beside the paper's loop shape"
                 # The saturation-depth sweep (report_depth_sweep.cpp) and its verdict at 6.75 V.
                 "## Fig. 17: saturation-depth sweep" "**Fig. 17 at the scenario's σ2 = 6.75 V.**"
                 "| table2-saturation none | e_m |" "| table1-50hz robust | L2[e] |"
                 "V (f32).** The report's controller "
                 # The raster scans' scan indices (report_raster.cpp), single internal model.
                 "## Raster scans: triangle references" "| raster-10hz | raster_10hz | paper | "
                 "| raster-10hz-harmonic | raster_10hz_harmonic | paper | ")
  string(FIND "${report}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "report.md lacks '${expected}'")
  endif()
endforeach()
# Every table names its rows by the index (the stress table printed the lookup keys "l2" and
# "sat"), and no tracking index below 1 nm is rounded to one decimal (Fig. 12's L2[e] of
# 0.02 nm read "0.0 nm").
foreach(unexpected "\n| l2 |" "\n| sat |" " 0.0 nm |")
  string(FIND "${report}" "${unexpected}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "report.md has '${unexpected}'")
  endif()
endforeach()
# The comparison rows are runs, not placeholders: each has its metrics.json.
foreach(run table2-saturation/none-f32-paper table2-saturation/robust-q31-paper
            table1-50hz/robust-f32-paper)
  if(NOT EXISTS ${OUT}/paper-loop-shape/${run}/metrics.json)
    message(FATAL_ERROR "sim --all wrote no paper-loop-shape/${run}/metrics.json")
  endif()
endforeach()
if(NOT EXISTS ${OUT}/all.json)
  message(FATAL_ERROR "sim --all wrote no all.json")
endif()
