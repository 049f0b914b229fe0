"""`python -m vftwin.schemas`: rewrite docs/schemas/ from the models."""

from vftwin.schemas.generate import write

for p in write():
    print(p)
