# Host tools: the design toolchain, plotting, benchmarks and the `nanoservo` program.
add_subdirectory(config)
add_subdirectory(plot)
add_subdirectory(design)
add_subdirectory(identify)
add_subdirectory(bench)
add_subdirectory(board)
add_subdirectory(cli)
