# Broken on purpose: min equals max (a fixed count is written as a number).
type: surveillance
name: empty
humans: 5
robots: {min: 7, max: 7}
tasks: 50
