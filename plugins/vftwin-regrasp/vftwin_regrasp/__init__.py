"""vftwin-regrasp: put the object down on the table and grasp it again on another face pair.

Two halves, two entry points (pyproject.toml). `planner.py` is the planner half (group
`vftwin`): the primitives `regrasp_ccw` and `regrasp_cw` (model in `model.py`) and the
heuristic `unfold-regrasp`. `executors.py` is the twin half (group `vftwin.twin`): their
executor (`twin.py`, imported when a step needs it). This package module imports neither, so
the twin, loading `executors.py`, never imports the planner half.
"""
