"""Design the hand: sweeps and optimisation over the parameters of a hand file.

Layers: axes (which hand values to try), evaluate (plan every target task with one hand, then
its twin campaign), sweep (a grid of hands, resumable, through the campaign pools), report
(sweep.json, table.csv, plots, index.html), optimize (the same evaluation in an optuna study).
"""
