#!/usr/bin/env bash
# The main job, from a fresh clone: installs missing Debian packages (as root), builds the host
# tools, and runs the host-in-the-loop simulation of the paper's 50 Hz saturation scenario with
# the robust antiwindup compensator. Prints its metrics; plots and trace go to out/main/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
tools/setup/ensure-packages.sh host
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)}
# The main job needs none of the programs only tests run (the cross compiler, QEMU), which the
# host package set leaves out.
cmake --preset host -DNANOSERVO_REQUIRE_ALL_TOOLS=OFF >/dev/null
cmake --build --preset host --target nanoservo
build/host/bin/nanoservo sim --scenario table2-saturation --aw robust --out out/main "$@"
