#pragma once
// The multi-mode designs the timing benchmark runs beside the single-model step
// (tools/design/README.md, "Multi-mode internal model" and "MCU cost"): paper-50hz-harmonic-123
// (three internal-model pairs, {1, 2, 3}) and paper-50hz-harmonic (five, {1, 3, 5, 7, 9}). The
// counts depend on the section kinds and counts only, so these give the cost per added harmonic.
#if __has_include("nanoservo/generated/paper_50hz_harmonic.hpp") && \
                  __has_include("nanoservo/generated/paper_50hz_harmonic_123.hpp")
#include "nanoservo/generated/paper_50hz_harmonic.hpp"
#include "nanoservo/generated/paper_50hz_harmonic_123.hpp"
#define NANOSERVO_BENCH_HARMONIC_TABLES 1
#else
#define NANOSERVO_BENCH_HARMONIC_TABLES 0
#endif
