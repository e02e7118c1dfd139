# Setting (c) of the paper: 20 humans, 24 robots, 200 POIs in a 2 km x 2 km area (docs/model.md §2).
type: surveillance
name: setting_c
description: paper setting (c), 20 humans, 24 robots, 200 POIs
humans: 20
robots: 24
tasks: 200
area: [2000.0, 2000.0]
robot_types: [uav, ugv]
human_model:
  type: paper
  fatigue_clock: shift      # time on shift; "busy" is the authors' Webots harness clock
route_planner: nearest_neighbour
fidelity: kinematic
deadline_s: null            # the paper's objective has no deadline
