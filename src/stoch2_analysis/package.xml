<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>stoch2_analysis</name>
  <version>0.1.0</version>
  <description>Stoch 2 analysis: MCAP recording and reading, gait metrics, evaluation and the spine-versus-rigid study.</description>
  <maintainer email="stoch2-maintainers@example.org">Stoch 2 stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>stoch2_sim</exec_depend>
  <exec_depend>stoch2_policy</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
