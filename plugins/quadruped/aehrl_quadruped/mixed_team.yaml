# Setting (a) with quadrupeds in the robot pool (needs the aehrl-quadruped plugin).
type: surveillance
name: mixed_team
description: 5 humans, 7 robots drawn from uav/ugv/quadruped, 50 POIs
humans: 5
robots: 7
tasks: 50
robot_types: [uav, ugv, quadruped]
