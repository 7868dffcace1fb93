<!-- flctune_ros_controller on a TurtleBot2 (Kobuki base + Asus Xtion), next to
     turtlebot_bringup minimal.launch and a depth-to-laser conversion
     (depthimage_to_laserscan, e.g. turtlebot_bringup 3dsensor.launch), which
     publish odom and scan. The command goes to the velocity multiplexer's
     navigation input. Send a goal in the odometry frame, e.g. with
       rostopic pub -1 /move_base_simple/goal geometry_msgs/PoseStamped \
         '{header: {frame_id: odom}, pose: {position: {x: 2.0, y: 0.5}, orientation: {w: 1}}}'
       roslaunch flctune_ros turtlebot2.launch controller:=$PWD/runs/quick/best_controller.toml -->
<launch>
  <arg name="controller"/>
  <arg name="robot" default=""/>
  <arg name="rate_hz" default="30"/>
  <arg name="goal_tolerance_m" default="0.25"/>
  <arg name="scan_timeout_s" default="0.5"/>
  <!-- a global planner's nav_msgs/Path, followed by a controller in guidance
       mode "map" (e.g. move_base/NavfnROS/plan); others ignore it -->
  <arg name="plan" default="plan"/>

  <node pkg="flctune_ros" type="flctune_ros_controller" name="flctune_ros_controller" output="screen">
    <param name="controller" value="$(arg controller)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="rate_hz" value="$(arg rate_hz)"/>
    <param name="goal_tolerance_m" value="$(arg goal_tolerance_m)"/>
    <param name="scan_timeout_s" value="$(arg scan_timeout_s)"/>
    <remap from="cmd_vel" to="cmd_vel_mux/input/navi"/>
    <remap from="scan" to="scan"/>
    <remap from="odom" to="odom"/>
    <remap from="plan" to="$(arg plan)"/>
  </node>
</launch>
