cmake_minimum_required(VERSION 3.16)
project(cell_model)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS kdl_parser)
find_package(Eigen3 REQUIRED)
find_package(assimp REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}
  CATKIN_DEPENDS kdl_parser
  DEPENDS EIGEN3 orocos_kdl urdfdom
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR} ${urdfdom_INCLUDE_DIRS}
  ${orocos_kdl_INCLUDE_DIRS})

add_library(${PROJECT_NAME}
  src/cell_model.cpp
  src/config_reader.cpp
  src/joint_states.cpp
  src/conversions.cpp
  src/mesh_loader.cpp
  src/resource_path.cpp
  src/triangle_mesh.cpp
  src/pinhole.cpp
  src/robot_parts.cpp
  src/safety_commands.cpp
  src/sensor_health.cpp
)
target_link_libraries(${PROJECT_NAME} ${catkin_LIBRARIES} ${urdfdom_LIBRARIES} ${orocos_kdl_LIBRARIES} assimp::assimp
  yaml-cpp PkgConfig::SODIUM)

install(TARGETS ${PROJECT_NAME} ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_cell_model test/test_cell_model.cpp)
  target_link_libraries(test_cell_model ${PROJECT_NAME} gtest_main)
  catkin_add_gtest(test_joint_states test/test_joint_states.cpp)
  target_link_libraries(test_joint_states ${PROJECT_NAME} gtest_main)
  catkin_add_gtest(test_config_reader test/test_config_reader.cpp)
  target_link_libraries(test_config_reader ${PROJECT_NAME} gtest_main)
  catkin_add_gtest(test_latest_job_worker test/test_latest_job_worker.cpp)
  target_link_libraries(test_latest_job_worker ${PROJECT_NAME} gtest_main pthread)
  # The input checks are templates over the message types: tested on ROS's own (headers only).
  find_package(sensor_msgs REQUIRED)
  catkin_add_gtest(test_sensor_health test/test_sensor_health.cpp)
  target_include_directories(test_sensor_health PRIVATE ${sensor_msgs_INCLUDE_DIRS})
  target_link_libraries(test_sensor_health ${PROJECT_NAME} gtest_main)
endif()
