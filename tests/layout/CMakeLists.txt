# The declared dependency order (cmake/ComponentOrder.cmake) holds for every #include.
add_library(nanoservo_include_direction STATIC include_direction.cpp)
target_link_libraries(nanoservo_include_direction PRIVATE nanoservo_host_flags)
target_compile_features(nanoservo_include_direction PUBLIC cxx_std_20)

add_executable(include_direction_check include_direction_main.cpp)
target_link_libraries(include_direction_check PRIVATE nanoservo_include_direction nanoservo_host_flags)
add_test(NAME layout.include_direction
         COMMAND include_direction_check ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/components.txt)

add_executable(include_direction_test include_direction_test.cpp)
target_link_libraries(include_direction_test PRIVATE nanoservo_include_direction
                      nanoservo_host_flags GTest::gtest_main)
gtest_discover_tests(include_direction_test TEST_PREFIX "layout.")
