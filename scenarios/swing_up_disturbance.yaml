# Swing-up from down-down to up-up and a disturbance while balancing (paper Fig. 8). Needs a
# trained policy: `controller --mode policy --policy run.rdpol`.
name: swing_up_disturbance
description: EP0 -> EP3 swing-up, then an impulse on alpha' and recovery (paper Fig. 8)
duration: 15.0
initial_state: [0.0, -3.14159265, 0.0, 0.0, 0.0, 0.0]
events:
  - {at: 0.0, target: 3}
  - {at: 8.0, impulse: {dalpha: 2.0}}
checks:
  - {name: swings up to EP3, kind: reach, target: 3, from: 0.0, within: 6.0, hold: 1.0, tolerance: 0.1}
  - {name: recovers EP3, kind: recover, target: 3, after: 8.0, within: 5.0, hold: 1.0, tolerance: 0.1}
