# Broken on purpose: a range beyond the most POIs a setting may have (10000).
type: surveillance
name: over_limit
tasks: {min: 50, max: 20000}
