<?xml version="1.0"?>
<package format="2">
  <name>flctune_ros</name>
  <version>0.1.0</version>
  <description>flctune's tuned fuzzy controllers on a ROS 1 robot (flctune_ros_controller) and the flctune simulator over ROS (flctune_ros_sim). Built with plain CMake by flctune, not by catkin.</description>
  <maintainer email="flctune@example.org">flctune</maintainer>
  <license>unspecified</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <test_depend>rostest</test_depend>
</package>
