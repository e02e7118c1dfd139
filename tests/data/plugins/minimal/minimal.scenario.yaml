# The minimal test scenario (tests/data/plugins/minimal): 2 humans, 2 robots, 4 tasks.
type: minimal
name: minimal_small
humans: 2
robots: 2
tasks: 4
