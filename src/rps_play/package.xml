<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rps_play</name>
  <version>0.1.0</version>
  <description>Playing against the robot: the play page (aiohttp, a WebSocket) that shows the camera, the robot's move, its words and face and the learning live, and turns a held key or button into forearm touches; "teach me your hand".</description>
  <maintainer email="rps@example.org">rps team</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rps_common</exec_depend>
  <exec_depend>rps_perception</exec_depend>
  <exec_depend>rps_tutor_sim</exec_depend>
  <exec_depend>rps_motion</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-aiohttp</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
