# LQR baseline: hold down-up (EP1) and recover from an impulse on beta'.
name: lqr_hold_recover_ep1
description: LQR holds EP1 from a small offset and recovers from an impulse on beta'
duration: 6.0
initial_state: [0.0, -3.11, -3.11, 0.0, 0.0, 0.0]
events:
  - {at: 0.0, target: 1}
  - {at: 3.0, impulse: {dbeta: 1.0}}
checks:
  - {name: catches EP1, kind: reach, target: 1, from: 0.0, within: 1.5, hold: 1.0, tolerance: 0.05}
  - {name: holds EP1, kind: stay, target: 1, from: 1.5, duration: 1.5, tolerance: 0.05}
  - {name: recovers EP1 after the impulse, kind: recover, target: 1, after: 3.0, within: 2.0, hold: 0.8, tolerance: 0.05}
