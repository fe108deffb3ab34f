# LQR baseline: hold up-down (EP2) and recover from an impulse on alpha'.
name: lqr_hold_recover_ep2
description: LQR holds EP2 from a small offset and recovers from an impulse on alpha'
duration: 6.0
initial_state: [0.0, 0.03, -3.11, 0.0, 0.0, 0.0]
events:
  - {at: 0.0, target: 2}
  - {at: 3.0, impulse: {dalpha: 0.5}}
checks:
  - {name: catches EP2, kind: reach, target: 2, from: 0.0, within: 1.5, hold: 1.0, tolerance: 0.05}
  - {name: holds EP2, kind: stay, target: 2, from: 1.5, duration: 1.5, tolerance: 0.05}
  - {name: recovers EP2 after the impulse, kind: recover, target: 2, after: 3.0, within: 2.0, hold: 0.8, tolerance: 0.05}
