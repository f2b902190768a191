cmake_minimum_required(VERSION 3.16)
project(safety_channel)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_model cell_msgs image_geometry roscpp sensor_msgs tf2_msgs tf2_ros)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES safety_channel_core safety_channel_ros
  CATKIN_DEPENDS cell_model cell_msgs image_geometry roscpp sensor_msgs tf2_msgs tf2_ros
)

include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free core: telegrams, challenges, sender and receiver, the key file.
add_library(safety_channel_core src/channel.cpp)
target_link_libraries(safety_channel_core PkgConfig::SODIUM)

# The ROS boundary's one piece that is not header-only: the process's shared TF buffer (one per
# process, so in a library every plugin links rather than in each plugin).
add_library(safety_channel_ros src/shared_transforms.cpp)
target_link_libraries(safety_channel_ros ${catkin_LIBRARIES})

# `rosrun safety_channel make_key FILE`: a new key (mode 0600).
add_executable(make_key src/make_key.cpp)
target_link_libraries(make_key safety_channel_core)

install(TARGETS safety_channel_core safety_channel_ros make_key
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_safety_channel test/test_safety_channel.cpp)
  target_link_libraries(test_safety_channel safety_channel_core gtest_main)
  catkin_add_gtest(test_checked_tf test/test_checked_tf.cpp)
  target_link_libraries(test_checked_tf safety_channel_ros ${catkin_LIBRARIES} gtest_main)
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_shared_tf test/shared_tf.test test/test_shared_tf.cpp)
  target_link_libraries(test_shared_tf safety_channel_ros ${catkin_LIBRARIES})
  catkin_add_gtest(test_ros_camera test/test_ros_camera.cpp)
  target_link_libraries(test_ros_camera ${catkin_LIBRARIES} gtest_main)
endif()
