cmake_minimum_required(VERSION 3.16)
project(robot_interface)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_model cell_msgs diagnostic_updater nodelet pluginlib roscpp safety_channel topic_tools)
find_package(PkgConfig REQUIRED)
# Debian's libcpp-httplib-dev, built with OpenSSL (Digest authentication): its pkg-config flags
# (CPPHTTPLIB_OPENSSL_SUPPORT, ...) must reach every user of httplib.h, hence the imported target.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(OpenSSL REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES robot_interface_core
  CATKIN_DEPENDS cell_model cell_msgs diagnostic_updater nodelet pluginlib roscpp safety_channel topic_tools
)

include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free core: the override policy, the RWS client and the fake controller.
add_library(robot_interface_core src/speed_override.cpp src/rws_client.cpp src/fake_rws_controller.cpp)
target_link_libraries(robot_interface_core PUBLIC PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto pthread)

# The node (a process of its own: a network client must never stall the safety chain).
add_executable(rws_speed_adapter src/rws_speed_adapter_node.cpp)
target_link_libraries(rws_speed_adapter robot_interface_core ${catkin_LIBRARIES})
add_dependencies(rws_speed_adapter ${catkin_EXPORTED_TARGETS})

# The devices' layouts as the stack's names (launch/hardware.launch): the relay nodelet.
add_library(robot_interface_nodelets src/nodelets/relay.cpp)
target_link_libraries(robot_interface_nodelets ${catkin_LIBRARIES})
add_dependencies(robot_interface_nodelets ${catkin_EXPORTED_TARGETS})

install(TARGETS robot_interface_core robot_interface_nodelets rws_speed_adapter ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_speed_override test/test_speed_override.cpp)
  target_link_libraries(test_speed_override robot_interface_core gtest_main)
  catkin_add_gtest(test_rws_client test/test_rws_client.cpp)
  target_link_libraries(test_rws_client robot_interface_core gtest_main)
endif()
