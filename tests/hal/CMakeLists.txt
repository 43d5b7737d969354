# HAL driver tests on the host: each MCU driver runs against a recording fake register file
# (fake_register_bus.hpp); the same templates run against MMIO on the target.
add_executable(hal_driver_tests
  ad5791_test.cpp clock_test.cpp quadrature_encoder_test.cpp control_tick_test.cpp
  usart_dma_sink_test.cpp usart_dma_receiver_test.cpp cmsdk_uart_test.cpp flash_test.cpp)
target_link_libraries(hal_driver_tests PRIVATE nanoservo_hal nanoservo_host_flags GTest::gtest_main)
gtest_discover_tests(hal_driver_tests TEST_PREFIX "hal.")

# The NUCLEO's command link end to end: link::BoardRuntime over the USART2 port (receive ring and
# transmit sink against the fake register file), on the link tests' fake board.
add_executable(hal_link_port_tests usart_link_runtime_test.cpp)
target_include_directories(hal_link_port_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/firmware-runtime)
target_link_libraries(hal_link_port_tests PRIVATE nanoservo_hal nanoservo_firmware nanoservo_host_flags
                      GTest::gtest_main)
gtest_discover_tests(hal_link_port_tests TEST_PREFIX "hal.")
