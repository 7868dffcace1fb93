<!-- The closed loop over ROS: flctune_ros_sim runs scenario `index` of the set
     `scenarios` in the flctune simulator and publishes /clock, scan, odom and
     the goal; flctune_ros_controller drives it from the controller file.
     The simulator writes the episode record (as `flctune eval - -json`) to
     `result` and exits, which ends the launch.
       ROS_PACKAGE_PATH=build/ros roslaunch flctune_ros sim.launch \
           controller:=$PWD/configs/controllers/paper_handmade.fll scenarios:=room:count=5,seed=3 -->
<launch>
  <arg name="controller"/>
  <arg name="scenarios"/>
  <arg name="index" default="0"/>
  <arg name="count" default="1"/>
  <arg name="seed" default="1"/>
  <arg name="no_noise" default="false"/>
  <arg name="robot" default=""/>
  <arg name="realtime_factor" default="0"/>
  <arg name="result" default="$(env PWD)/flctune_ros_sim.json"/>
  <param name="use_sim_time" value="true"/>

  <node pkg="flctune_ros" type="flctune_ros_sim" name="flctune_ros_sim" output="screen" required="true">
    <param name="scenarios" value="$(arg scenarios)"/>
    <param name="index" value="$(arg index)"/>
    <param name="count" value="$(arg count)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="no_noise" value="$(arg no_noise)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="realtime_factor" value="$(arg realtime_factor)"/>
    <param name="result" value="$(arg result)"/>
  </node>
  <node pkg="flctune_ros" type="flctune_ros_controller" name="flctune_ros_controller" output="screen">
    <param name="controller" value="$(arg controller)"/>
    <param name="robot" value="$(arg robot)"/>
  </node>
</launch>
