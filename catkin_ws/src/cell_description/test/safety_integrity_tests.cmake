# Safety integrity (the black channel, input validation, the controller's watchdog), included by
# CMakeLists.txt inside if(CATKIN_ENABLE_TESTING).
add_executable(test_attacker EXCLUDE_FROM_ALL test/nodes/attacker.cpp)
target_link_libraries(test_attacker ${catkin_LIBRARIES})
add_dependencies(test_attacker ${catkin_EXPORTED_TARGETS})
add_dependencies(tests test_attacker)
# The attacker writes to the devel space like a test node, under cell_description.
set_target_properties(test_attacker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/cell_description)

add_rostest_gtest(test_fuzz_inputs test/fuzz_inputs.test test/nodes/fuzz_inputs.cpp)
target_link_libraries(test_fuzz_inputs ${catkin_LIBRARIES} yaml-cpp)
add_rostest_gtest(test_safety_link_loss test/safety_link_loss.test test/nodes/safety_link_loss.cpp)
target_link_libraries(test_safety_link_loss ${catkin_LIBRARIES})
add_rostest(test/safety_attack.test DEPENDENCIES test_safety_fig18 test_attacker)
add_rostest_gtest(test_safety_cell_io test/safety_cell_io.test test/nodes/safety_cell_io.cpp)
target_link_libraries(test_safety_cell_io ${catkin_LIBRARIES})
add_rostest_gtest(test_scanner_protective_zone test/scanner_protective_zone.test test/nodes/scanner_protective_zone.cpp)
target_link_libraries(test_scanner_protective_zone ${catkin_LIBRARIES})
