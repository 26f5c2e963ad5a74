"""A shear engine for the interruption tests: it records that it started, then sleeps.

``SLOW_ENGINE_SECONDS`` (default 60) is the sleep; afterwards it is the synthetic engine.
"""

import os
import time
from pathlib import Path

from hoomd_confsusp.workflow import synthetic

STARTED = "slow_engine_started"


def run_shear(spec, out_dir, progress: bool = True) -> dict:
    """Write ``slow_engine_started`` (this process's id), sleep, then run the synthetic engine."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / STARTED).write_text(str(os.getpid()))
    time.sleep(float(os.environ.get("SLOW_ENGINE_SECONDS", "60")))
    return synthetic.run_shear(spec, out_dir, progress)
