# The paper's 60 s sequence (§4, Fig. 9): EP0 0-15 s, EP1 16-30 s, EP2 31-45 s, EP3 46-60 s, then
# EP0, with a disturbance in each phase. Needs a trained policy: `controller --mode policy
# --policy run.rdpol` (the LQR alone cannot swing between equilibria). At every hold, a 3 s
# window in which the commanded arm acceleration's standard deviation must be at most 1 rad/s^2
# and the rms of its rate of change at most 500 rad/s^3 (issue 26: through the encoders the
# deployed controller chattered at 2-4 rad/s^2 at EP1 and EP3 until the bridge's observer got its
# rest bandwidth and dead zone; scenarios/README.md, "Quiet holds").
name: paper_sequence_60s
description: EP0 -> EP1 -> EP2 -> EP3 -> EP0 with an impulse in every phase (paper Fig. 9)
duration: 66.0
initial_state: [0.0, -3.14159265, 0.0, 0.0, 0.0, 0.0]
events:
  - {at: 0.0, target: 0}
  - {at: 8.0, impulse: {dalpha: 3.0}}
  - {at: 16.0, target: 1}
  - {at: 24.0, impulse: {dbeta: 2.0}}
  - {at: 31.0, target: 2}
  - {at: 39.0, impulse: {dalpha: 1.0}}
  - {at: 46.0, target: 3}
  - {at: 54.0, impulse: {dalpha: 0.5}}
  - {at: 60.0, target: 0}
checks:
  - {name: EP0 settles, kind: reach, target: 0, from: 0.0, within: 6.0, hold: 1.0, tolerance: 0.2}
  - {name: EP0 recovers, kind: recover, target: 0, after: 8.0, within: 6.0, hold: 1.0, tolerance: 0.2}
  - {name: reaches EP1, kind: reach, target: 1, from: 16.0, within: 6.0, hold: 1.0, tolerance: 0.1}
  - {name: EP1 recovers, kind: recover, target: 1, after: 24.0, within: 5.0, hold: 1.0, tolerance: 0.1}
  - {name: reaches EP2, kind: reach, target: 2, from: 31.0, within: 6.0, hold: 1.0, tolerance: 0.1}
  - {name: EP2 recovers, kind: recover, target: 2, after: 39.0, within: 5.0, hold: 1.0, tolerance: 0.1}
  - {name: reaches EP3, kind: reach, target: 3, from: 46.0, within: 6.0, hold: 1.0, tolerance: 0.1}
  - {name: EP3 recovers, kind: recover, target: 3, after: 54.0, within: 5.0, hold: 1.0, tolerance: 0.1}
  - {name: back to EP0, kind: reach, target: 0, from: 60.0, within: 5.0, hold: 0.5, tolerance: 0.3}
  - {name: EP0 quiet, kind: quiet, from: 5.0, duration: 3.0, max_std: 1.0, max_rate_rms: 500}
  - {name: EP0 quiet after the impulse, kind: quiet, from: 13.0, duration: 3.0, max_std: 1.0, max_rate_rms: 500}
  - {name: EP1 quiet, kind: quiet, from: 21.0, duration: 3.0, max_std: 1.0, max_rate_rms: 500}
  - {name: EP1 quiet after the impulse, kind: quiet, from: 28.0, duration: 3.0, max_std: 1.0, max_rate_rms: 500}
  - {name: EP2 quiet, kind: quiet, from: 36.0, duration: 3.0, max_std: 1.0, max_rate_rms: 500}
  - {name: EP2 quiet after the impulse, kind: quiet, from: 42.0, duration: 3.0, max_std: 1.0, max_rate_rms: 500}
  - {name: EP3 quiet, kind: quiet, from: 51.0, duration: 3.0, max_std: 1.0, max_rate_rms: 500}
  - {name: EP3 quiet after the impulse, kind: quiet, from: 57.0, duration: 3.0, max_std: 1.0, max_rate_rms: 500}
  - {name: back at EP0 quiet, kind: quiet, from: 63.0, duration: 3.0, max_std: 1.0, max_rate_rms: 500}
