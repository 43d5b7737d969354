# The persistent record store (firmware/store) on a fake NOR flash with the G474's rules and power
# cuts (fake_nor_flash.hpp).
add_executable(store_tests slot_layout_test.cpp slot_store_test.cpp power_cut_test.cpp)
target_link_libraries(store_tests PRIVATE nanoservo_store nanoservo_host_flags GTest::gtest_main)
gtest_discover_tests(store_tests TEST_PREFIX "store.")
