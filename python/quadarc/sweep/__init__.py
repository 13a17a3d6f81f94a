"""Many flights at once: ``sweep(base, grid)`` or ``sweep([scenario, ...])``.

The flights run in Rust, in parallel on a thread pool with the GIL released; each returns the
metrics the core computed during its flight, gathered here into one table (a column of numbers
per metric), so a sweep of 10⁵ flights needs no logs and its memory stays bounded: scenarios are
built lazily and flown in batches. Logs come back only when asked for (``log=True``, decimated
by ``record_every``).

Given an ``executor`` (a ``dask.distributed.Client`` or any ``concurrent.futures`` executor),
the same flights run as tasks of ``task_size`` flights each; what crosses to the workers is
plain data (the scenario's spec dict with the vehicle as numbers), and the results come back as
arrays. The results are the same bits whatever the number of threads, workers or tasks.

Ctrl-C stops a local sweep within a fraction of a second (the Rust side checks for signals
while the flights run); with an executor, the pending tasks are cancelled.

The package, one job a module: ``grid`` (grid keys into scenarios and parameter columns),
``columns`` (the core's metrics dicts into columns), ``batches`` (flying batches of specs here or
on an executor's workers), ``progress`` (the progress bar), ``table`` (``SweepResult``) and
``run`` (``sweep`` itself).
"""

# The constants too, importable from quadarc.sweep as before the split.
from quadarc.sweep.batches import MAX_PENDING
from quadarc.sweep.run import BATCH, TASK_SIZE, sweep
from quadarc.sweep.table import SweepResult

__all__ = ["SweepResult", "sweep"]
