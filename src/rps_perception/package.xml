<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rps_perception</name>
  <version>0.1.0</version>
  <description>Seeing the tutor's hand: MediaPipe's hand landmarks run by LiteRT, or the paper's skin-colour filter and hand finder (section II.D), read by an extreme learning machine; the gesture, camera and skin_reader nodes.</description>
  <maintainer email="rps@example.org">rps team</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rps_common</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-threadpoolctl</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-ai-edge-litert-pip</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>rps_session</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
