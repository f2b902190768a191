# The ROS layer: the session executor (a node of its own, not in the safety chain's manager).
add_executable(session_executor src/ros/session_executor.cpp)
target_link_libraries(session_executor cell_process_toolpath cell_process_package cell_process_session cell_process_qa cell_process_db
  cell_process_rapid cell_process_types ${catkin_LIBRARIES})
target_include_directories(session_executor PRIVATE ${catkin_INCLUDE_DIRS})
add_dependencies(session_executor ${catkin_EXPORTED_TARGETS})
install(TARGETS session_executor RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
