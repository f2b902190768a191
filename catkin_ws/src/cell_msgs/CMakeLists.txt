cmake_minimum_required(VERSION 3.16)
project(cell_msgs)

find_package(catkin REQUIRED COMPONENTS geometry_msgs message_generation std_msgs)

add_message_files(FILES
  CalibrationCheck.msg
  CameraDistance.msg
  CellIO.msg
  DoorCommand.msg
  FusedDistance.msg
  HumanRobotDistance.msg
  PersonArray.msg
  PersonDistance.msg
  PersonState.msg
  ProcessMessage.msg
  ProcessStep.msg
  ProgramWaypoint.msg
  QaMeasurement.msg
  RenderInfo.msg
  RobotProgramCommand.msg
  RobotProgramStatus.msg
  RobotStatus.msg
  SafeIO.msg
  SafetyChallenge.msg
  SafetyCommand.msg
  SafetyEvent.msg
  SafetyRequest.msg
  SafetyState.msg
  SafetyTelegram.msg
  ScannerPerson.msg
  ScannerZones.msg
  SensorHealth.msg
  SessionState.msg
  SimStatus.msg
  SpeedCommand.msg
)
add_service_files(FILES SessionCommand.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS geometry_msgs message_runtime std_msgs)
