<?xml version="1.0"?>
<package format="2">
  <name>cell_hmi</name>
  <version>0.1.0</version>
  <description>
    The cell's HMI in the browser (paper section 7): a node of its own serving the in-process view
    (session, steps, parameters, tools, doors, safety state, distance, scanners, gestures, alarms,
    message log) and the after-process view (sessions, QA results, CSV) over HTTP with Server-Sent
    Events. Users with roles and argon2id password hashes, HttpOnly SameSite=Strict session cookies,
    a CSRF token on every state-changing request, rate-limited logins, every action audited. It
    only requests: the session executor and the safety manager decide.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>cell_msgs</depend>
  <depend>cell_process</depend>
  <depend>roscpp</depend>
  <depend>safety_channel</depend>
  <depend>std_msgs</depend>
  <build_depend>nlohmann-json3-dev</build_depend>
  <build_depend>libcpp-httplib-dev</build_depend>
  <depend>libsodium-dev</depend>
  <test_depend>rosunit</test_depend>
  <test_depend>rostest</test_depend>
</package>
