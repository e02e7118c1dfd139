# The minimal test scenario with the improver hook (an ImprovingScenario): 2 humans, 2 robots, 4 tasks.
type: minimal
name: minimal_improving
improves: true
humans: 2
robots: 2
tasks: 4
