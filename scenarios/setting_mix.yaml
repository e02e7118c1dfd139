# Team sizes from setting (a) to setting (c), drawn per context (docs/model.md §2.2): one size level scales
# the three ranges together, so every context keeps the paper's proportions (10 POIs per human, 1.2-1.4
# robots per human): 5..20 humans, 7..24 robots, 50..200 POIs (setting (a) at the lowest level, (c) at the
# highest, 10 humans with 13 robots and 100 POIs between). The paper's settings share one 2 km x 2 km area:
# a larger team surveys denser POIs, so the area stays fixed here too.
type: surveillance
name: setting_mix
description: team sizes from setting (a) to (c), 5-20 humans, 7-24 robots, 50-200 POIs, drawn per context
humans: {min: 5, max: 20}
robots: {min: 7, max: 24}
tasks: {min: 50, max: 200}
area: [2000.0, 2000.0]
robot_types: [uav, ugv]
human_model:
  type: paper
  fatigue_clock: shift      # time on shift; "busy" is the authors' Webots harness clock
route_planner: nearest_neighbour
fidelity: kinematic
deadline_s: null            # the paper's objective has no deadline
