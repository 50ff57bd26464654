<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rps_experiments</name>
  <version>0.1.0</version>
  <description>The offline experiments without middleware: the paper's simulation (Fig. 6), parameter sweeps and calibration.</description>
  <maintainer email="rps@example.org">rps team</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rps_common</exec_depend>
  <exec_depend>rps_learner</exec_depend>
  <exec_depend>rps_tutor_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-optuna</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
