cmake_minimum_required(VERSION 3.16)
project(cell_process)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

# The ROS-free core also builds on its own (cmake -DCELL_PROCESS_STANDALONE=ON
# -DCATKIN_ENABLE_TESTING=ON): plain CMake and GoogleTest, for working on the core without the
# workspace.
option(CELL_PROCESS_STANDALONE "build the ROS-free core and its tests without catkin" OFF)

find_package(Eigen3 REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)

if(CELL_PROCESS_STANDALONE)
  enable_testing()
  find_package(GTest REQUIRED)
  macro(cell_process_test name)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} GTest::gtest GTest::gtest_main)
    add_test(NAME ${name} COMMAND ${name})
  endmacro()
else()
  find_package(catkin REQUIRED COMPONENTS cell_msgs roscpp safety_channel std_msgs)
  catkin_package(
    INCLUDE_DIRS include
    LIBRARIES cell_process_types cell_process_toolpath cell_process_rapid cell_process_qa cell_process_session cell_process_package cell_process_db
    CATKIN_DEPENDS cell_msgs roscpp safety_channel std_msgs
  )
  if(CATKIN_ENABLE_TESTING)
    macro(cell_process_test name)
      catkin_add_gtest(${name} ${ARGN})
      target_link_libraries(${name} gtest_main)
    endmacro()
  endif()
endif()

include_directories(include ${EIGEN3_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIRS})
# Tests find their data (modules, strategies, config) here.
add_compile_definitions(CELL_PROCESS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# The shared plain types (phases, QA results, verdicts).
add_library(cell_process_types src/process_types.cpp)
set_target_properties(cell_process_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

# One fragment per part of the core (each: its library, its tools, its tests).
include(cmake/rapid.cmake)     # RAPID import, rapid_check
include(cmake/qa.cmake)        # the QA model: height maps, Sa, process models, thresholds
include(cmake/session.cmake)   # strategies and the session state machine
include(cmake/database.cmake)  # the database (SOCI: SQLite, PostgreSQL), suggestions, CSV / X3P

# RAPID moves to the controller's program, TCP strokes on the part, and the simulated part.
add_library(cell_process_toolpath src/toolpath.cpp src/simulated_part.cpp)
target_link_libraries(cell_process_toolpath cell_process_rapid cell_process_qa cell_process_types)
set_target_properties(cell_process_toolpath PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(CATKIN_ENABLE_TESTING)
  cell_process_test(test_toolpath test/test_toolpath.cpp)
  target_link_libraries(test_toolpath cell_process_toolpath)
  # Suggestions on a database filled by sessions simulated with the process model.
  cell_process_test(test_suggestions test/test_suggestions.cpp)
  target_link_libraries(test_suggestions cell_process_toolpath cell_process_db)
endif()

if(NOT CELL_PROCESS_STANDALONE)
  include(cmake/ros.cmake)     # the session executor (ROS layer)
  install(TARGETS cell_process_types cell_process_toolpath cell_process_qa cell_process_session cell_process_package cell_process_db
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
  install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
  install(DIRECTORY strategies DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
endif()
