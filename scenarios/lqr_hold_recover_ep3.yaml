# LQR baseline, no trained policy needed: hold up-up (EP3) from a small offset, take an impulse on
# alpha' and recover. Run with `controller --mode lqr` (see scenarios/README.md).
name: lqr_hold_recover_ep3
description: LQR holds EP3 from a small offset and recovers from an impulse on alpha'
duration: 6.0
initial_state: [0.0, 0.03, -0.03, 0.0, 0.0, 0.0]
events:
  - {at: 0.0, target: 3}
  - {at: 3.0, impulse: {dalpha: 0.5}}
checks:
  - {name: catches EP3, kind: reach, target: 3, from: 0.0, within: 1.5, hold: 1.0, tolerance: 0.05}
  - {name: holds EP3, kind: stay, target: 3, from: 1.5, duration: 1.5, tolerance: 0.05}
  - {name: recovers EP3 after the impulse, kind: recover, target: 3, after: 3.0, within: 2.0, hold: 0.8, tolerance: 0.05}
