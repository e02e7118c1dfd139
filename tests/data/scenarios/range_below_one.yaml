# Broken on purpose: a range that allows a team without robots.
type: surveillance
name: below_one
humans: {min: 5, max: 20}
robots: {min: 0, max: 24}
tasks: {min: 50, max: 200}
