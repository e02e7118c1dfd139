# Broken on purpose: a count's bound is not an integer.
type: surveillance
name: not_integer
humans: {min: 5, max: 20}
robots: {min: 7, max: 24.5}
