<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pwc_sim_ros</name>
  <version>0.1.0</version>
  <description>Simulator of the PWC virtual leash: the thesis's 6-DOF personal-watercraft plant with currents, pulse and irregular waves and jet ventilation; a simulated lead boat with GNSS; a simulated MAVLink craft; scenarios, evaluator and benchmarks.</description>
  <maintainer email="pwc-leash@example.org">PWC virtual leash developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>pwc_msgs_py</exec_depend>
  <exec_depend>pwc_autopilot_ros</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-pymavlink</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
