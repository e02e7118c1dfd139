# Setting (a) of the paper: 5 humans, 7 robots, 50 POIs in a 2 km x 2 km area (docs/model.md §2).
type: surveillance
name: setting_a
description: paper setting (a), 5 humans, 7 robots, 50 POIs
humans: 5
robots: 7
tasks: 50
area: [2000.0, 2000.0]
robot_types: [uav, ugv]
human_model:
  type: paper
  fatigue_clock: shift      # time on shift; "busy" is the authors' Webots harness clock
route_planner: nearest_neighbour
fidelity: kinematic
deadline_s: null            # the paper's objective has no deadline
