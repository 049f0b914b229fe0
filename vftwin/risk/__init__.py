"""Predicted success of plan steps (issue 32): the features of a step (`features`), the
success model fitted from feasibility-atlas samples and stored as data (`model`,
vftwin/data/success/), and the risk term `lambda * -log p` a plan's cost may add (`cost`)."""
