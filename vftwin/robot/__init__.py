"""Robot trials in, a calibrated twin out: records (vftwin-robot-trials/1), importers from a
lab's CSV and from ROS 2 bags, and the calibration of the noise profile's physical parameters
against the robot's outcomes (docs/robot.md)."""
