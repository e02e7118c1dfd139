# Broken on purpose: 'mx' is a typo of 'max'.
type: surveillance
name: unknown_key
humans: {min: 5, mx: 20}
