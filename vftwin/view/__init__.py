"""`vftwin view`: self-contained interactive HTML pages (plotly, plotly.js inlined) of objects,
plans, twin trials and campaigns."""
