"""``python -m hoomd_confsusp.cli``: the ``confsusp`` command."""

import sys

from hoomd_confsusp.cli import main

sys.exit(main())
