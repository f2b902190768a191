# Strategies (strategy.h: the catalogue, parsing and checking strategy files) and the session
# state machine (session.h) the ROS executor drives. ROS-free; needs yaml-cpp.
add_library(cell_process_session src/strategy.cpp src/session.cpp)
target_link_libraries(cell_process_session cell_process_types ${YAML_CPP_LIBRARIES})
set_target_properties(cell_process_session PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Their data: strategies/, test/strategies/, modules/shipped/ and the catalogue in cell_description.
if(CATKIN_ENABLE_TESTING)
  cell_process_test(test_strategy test/test_strategy.cpp)
  cell_process_test(test_session test/test_session.cpp)
  foreach(t test_strategy test_session)
    if(TARGET ${t})  # catkin_add_gtest makes none without gtest
      target_link_libraries(${t} cell_process_session)
    endif()
  endforeach()
endif()

# A strategy with its modules, checked as a session runs it (strategy_package.h): the session
# executor's load and the HMI's upload.
add_library(cell_process_package src/strategy_package.cpp)
target_link_libraries(cell_process_package cell_process_session cell_process_rapid cell_process_qa)
set_target_properties(cell_process_package PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(CATKIN_ENABLE_TESTING)
  cell_process_test(test_strategy_package test/test_strategy_package.cpp)
  if(TARGET test_strategy_package)
    target_link_libraries(test_strategy_package cell_process_package)
  endif()
endif()
