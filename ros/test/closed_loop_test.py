#!/usr/bin/python3
"""rostest ros.closed_loop: flctune_ros_sim + flctune_ros_controller over a
ROS master give, on every scenario, the outcome `flctune eval --no-noise`
gives, and the same time within ~time_tolerance_s.

Why a tolerance at all: the loop over ROS carries the same numbers as the
in-process loop except the yaw, which goes through a quaternion in
nav_msgs/Odometry (a round-off of ~1e-16 rad), and the episode time, which
goes through ROS's integer nanoseconds; a trajectory that grazes an obstacle
may amplify such a round-off. The time itself is a whole number of physics
steps (1/60 s), so any difference is a multiple of that; 0.2 s is 12
physics steps, 6 control steps.
"""
import json
import os
import subprocess
import time
import unittest

import rospy
import rostest


class ClosedLoop(unittest.TestCase):
    def test_outcomes_and_times_match_eval(self):
        rospy.init_node("closed_loop_test", anonymous=True)
        param = lambda name: rospy.get_param("~" + name)
        result = param("result")
        tolerance = float(param("time_tolerance_s"))
        run = subprocess.run(
            [param("flctune"), "eval", param("controller"), "--scenarios", param("scenarios"),
             "--no-noise", "--json", "-", "--quiet"],
            check=True, capture_output=True, text=True)
        expected = json.loads(run.stdout)["episodes"]
        deadline = time.time() + float(param("wait_s"))
        while not os.path.exists(result) and time.time() < deadline:
            time.sleep(0.1)
        self.assertTrue(os.path.exists(result), "flctune_ros_sim wrote no %s" % result)
        with open(result) as f:
            got = json.load(f)["episodes"]
        self.assertEqual(len(got), len(expected))
        for e, g in zip(expected, got):
            self.assertEqual(g["index"], e["index"])
            self.assertEqual(g["name"], e["name"])
            self.assertEqual(g["outcome"], e["outcome"], "scenario %s" % e["name"])
            self.assertLessEqual(abs(g["time_s"] - e["time_s"]), tolerance, "scenario %s" % e["name"])
            print("%s: %s %.4f s over ROS, %s %.4f s in eval" %
                  (e["name"], g["outcome"], g["time_s"], e["outcome"], e["time_s"]))


if __name__ == "__main__":
    rostest.rosrun("flctune_ros", "closed_loop", ClosedLoop)
