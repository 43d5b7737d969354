# HAL driver tests on the host: each MCU driver runs against a recording fake register file
# (fake_register_bus.hpp); the same templates run against MMIO on the target.
add_executable(hal_driver_tests
  ad5791_test.cpp clock_test.cpp quadrature_encoder_test.cpp control_tick_test.cpp
  usart_dma_sink_test.cpp usart_dma_receiver_test.cpp cmsdk_uart_test.cpp flash_test.cpp)
target_link_libraries(hal_driver_tests PRIVATE nanoservo_hal nanoservo_host_flags GTest::gtest_main)
gtest_discover_tests(hal_driver_tests TEST_PREFIX "hal.")
