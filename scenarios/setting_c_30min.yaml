# Setting (c) of the paper with a 30-minute mission: 20 humans, 24 robots, 200 POIs in a 2 km x 2 km area (docs/model.md §2).
# A copy of setting_c.yaml (scenario files cannot inherit from another) but for its name and deadline_s:
# a classification that ends after 1800 s scores 0 (docs/model.md §4.6). Any setting takes another deadline
# the same way.
type: surveillance
name: setting_c_30min
description: paper setting (c), 20 humans, 24 robots, 200 POIs, 30-minute deadline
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
deadline_s: 1800.0          # 30 minutes: the realistic variant of the paper's setting
