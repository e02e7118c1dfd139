# Setting (b) of the paper: 10 humans, 12 robots, 100 POIs in a 2 km x 2 km area (docs/model.md §2).
type: surveillance
name: setting_b
description: paper setting (b), 10 humans, 12 robots, 100 POIs
humans: 10
robots: 12
tasks: 100
area: [2000.0, 2000.0]
robot_types: [uav, ugv]
human_model:
  type: paper
  fatigue_clock: shift      # time on shift; "busy" is the authors' Webots harness clock
route_planner: nearest_neighbour
fidelity: kinematic
deadline_s: null            # the paper's objective has no deadline
