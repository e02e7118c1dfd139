# Power-line pylons after a storm (needs the aehrl-inspection plugin): 3 inspectors, 4 drones, 40 pylons
# on 4 lines across an 8 km square, the reviews due an hour after take-off.
type: inspection
name: pylons
description: 3 inspectors, 4 drones (quadcopter or fixed-wing), 40 pylons on 4 lines, report due at 1 h
inspectors: 3
drones: 4
pylons: 40
lines: 4
area: [8000, 8000]
range_m: {quadcopter: 9000, fixed_wing: 20000}
report_s: 3600
