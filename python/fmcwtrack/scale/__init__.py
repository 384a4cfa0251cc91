"""Many recordings at once: batch evaluation, parameter sweeps and tuning on Dask.

A *recording* is one input to the chain (a detections CSV, a raw capture with its ``.cfg``, a TI
people-counting CSV or UART log, an MCAP file) with optional truth and ego files and tags such as
``train``/``test`` (:mod:`.recordings`). A *configuration* is one parameter table (the ``[detect]``,
``[cluster]``, ``[track]`` and ``[ego]`` tables of a params file). The unit of work is one
recording × one configuration (:mod:`.task`): it runs the same commands a user runs
(``detect``/``import`` → ``track`` → ``evaluate``) and returns one result row. :mod:`.engine` runs
the units on a ``dask.distributed`` cluster (an embedded ``LocalCluster`` by default, or an
existing scheduler), keeps every finished row as a part file so that a re-run skips it, and
merges the parts into one table (Parquet and CSV). Guide: docs/scale.md.
"""

from .recordings import Recording, discover
from .space import Space, load_space

__all__ = ["Recording", "Space", "discover", "load_space"]
