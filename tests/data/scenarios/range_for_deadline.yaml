# Broken on purpose: only the team sizes take a range; a deadline is one number.
type: surveillance
name: deadline_range
humans: {min: 5, max: 20}
deadline_s: {min: 600.0, max: 1800.0}
