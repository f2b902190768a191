cmake_minimum_required(VERSION 3.16)
project(cell_hmi)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_msgs cell_process roscpp safety_channel std_msgs)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(SODIUM REQUIRED libsodium)
# Debian's libcpp-httplib-dev is a compiled library: its pkg-config flags must reach httplib.h's users.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES cell_hmi_core
  CATKIN_DEPENDS cell_msgs cell_process roscpp safety_channel std_msgs
)

include_directories(include ${catkin_INCLUDE_DIRS})

# The ROS-free core: logins, the live state and alarms, the API.
add_library(cell_hmi_core src/api.cpp src/auth.cpp src/live_state.cpp src/report.cpp src/uploads.cpp)
target_include_directories(cell_hmi_core PUBLIC ${SODIUM_INCLUDE_DIRS})
target_link_libraries(cell_hmi_core PUBLIC nlohmann_json::nlohmann_json ${SODIUM_LIBRARIES} ${catkin_LIBRARIES} Threads::Threads)

# The node: ROS and HTTP.
add_executable(cell_hmi src/ros/hmi_node.cpp)
target_link_libraries(cell_hmi cell_hmi_core PkgConfig::HTTPLIB ${catkin_LIBRARIES})
add_dependencies(cell_hmi ${catkin_EXPORTED_TARGETS})

# rosrun cell_hmi hmi_user DATABASE_URL add NAME ROLE | list | remove NAME   (the password on stdin)
add_executable(hmi_user src/tools/hmi_user.cpp)
target_link_libraries(hmi_user cell_hmi_core ${catkin_LIBRARIES})

# rosrun cell_hmi hmi_report DATABASE_URL SESSION_ID OUT.html [OUT.pdf]   (the PDF by headless Chromium)
add_executable(hmi_report src/tools/hmi_report.cpp)
target_link_libraries(hmi_report cell_hmi_core ${catkin_LIBRARIES})
target_compile_definitions(hmi_report PRIVATE CELL_HMI_WWW_DIR="${CMAKE_CURRENT_SOURCE_DIR}/www")

install(TARGETS cell_hmi hmi_report hmi_user RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS cell_hmi_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY www DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_hmi_auth test/test_auth.cpp)
  target_link_libraries(test_hmi_auth cell_hmi_core gtest_main)
  catkin_add_gtest(test_hmi_api test/test_api.cpp)
  target_link_libraries(test_hmi_api cell_hmi_core gtest_main)
  target_compile_definitions(test_hmi_api PRIVATE CELL_HMI_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  # The browser suite's history: one finished session with two QA measurements (hmi_browser.test,
  # ./cell hmi-screenshots).
  add_executable(hmi_seed_history test/seed_history.cpp)
  target_link_libraries(hmi_seed_history ${catkin_LIBRARIES})
  install(TARGETS hmi_seed_history RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  catkin_add_gtest(test_hmi_ros_json test/test_ros_json.cpp)
  target_include_directories(test_hmi_ros_json PRIVATE src/ros)
  target_link_libraries(test_hmi_ros_json cell_hmi_core gtest_main)
endif()
