# The Buzz-Wire scenario for a cell (vg-drake controller / robot-sim, docs/real_cell.md): the default
# scenario on the iiwa14 at drake-iiwa-driver's 5 ms status period (the controller runs at it), with the
# force filter's cutoff D/M lowered from 400 to 100 1/s (M = 0.2 kg for D = 20 N s/m), so that every zone's
# loop with the operator's hand, the arm and a raw F/T reading (the tool's weight removed, its inertia not)
# is stable at 5 ms with one tick of link delay, and at 1 ms. With the default's 400 1/s it is not: the
# controller refuses it at 5 ms (`python -m vg_drake.tasks.buzzwire.cell_rates` prints the margins).
# Everything else is the default scenario's (`vg-drake scenario buzzwire` prints it).
arm: iiwa14
control_period_s: 0.005  # the arm's status period [s] (1 ms where FRI runs at 1 ms: check the gains)
admittance:
  filter_cutoff_per_s: 100.0  # D/M [1/s] (default: 400)
