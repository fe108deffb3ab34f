# A rig that is not Table 2 (issue 28's second parameter file): every Table 2 parameter but g
# times its own factor within +-15 % (the factor after each value). rdip make-policy --params
# tests/data/rig_b.yaml makes a policy for it; rdip evaluate --params evaluates on it.
M1: 0.20944  # x1.12
M2: 0.12012  # x0.91
Ixx1: 0.00111441  # x1.07
Iyy1: 0.00383407  # x0.88
Izz1: 0.00364969  # x1.10
Ixz1: 0.000355038  # x0.94
Ixx2: 0.000996773  # x1.13
Iyy2: 0.00448137  # x0.90
Izz2: 0.00505869  # x1.05
Ixz2: 0.000225982  # x1.14
l1: 0.06696  # x0.93
l2: 0.14364  # x1.08
L1: 0.176015  # x1.07
R1: 0.154375  # x0.95
r1: 0.153312  # x0.96
r2: 0.023199  # x1.11
c1: 2.7715e-06  # x1.15
c2: 9.483e-07  # x0.87
g: 9.81  # x1.00
