"""The per-primitive feasibility atlas: lattice states sampled per primitive family, each one's
primitive executed once in the twin from a grasp established by physics, and the model's
verdict (feasible or not) set against what the twin measured (`tools/feasibility_atlas.py`).
"""
