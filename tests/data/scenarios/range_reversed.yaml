# Broken on purpose: the range's min is above its max.
type: surveillance
name: reversed
humans:
  min: 20
  max: 5
robots: 7
tasks: 50
