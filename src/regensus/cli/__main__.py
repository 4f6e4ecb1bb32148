"""``python -m regensus.cli``: the same as the ``regensus`` console script."""

import sys

from regensus.cli import main

sys.exit(main())
