# Broken on purpose: a range written as a list, not as {min, max}.
type: surveillance
name: as_list
humans: 5
robots: 7
tasks: [50, 200]
