# Twice setting (c): 40 humans, 48 robots, 400 POIs in the same 2 km x 2 km area. Outside the team sizes WP1 is
# trained on (setting_mix: (a) to (c)): the planners' zero-shot test of a larger team.
type: surveillance
name: setting_2c
description: twice setting (c), 40 humans, 48 robots, 400 POIs
humans: 40
robots: 48
tasks: 400
area: [2000.0, 2000.0]
robot_types: [uav, ugv]
human_model:
  type: paper
  fatigue_clock: shift      # time on shift; "busy" is the authors' Webots harness clock
route_planner: nearest_neighbour
fidelity: kinematic
deadline_s: null            # the paper's objective has no deadline
