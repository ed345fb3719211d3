"""``python -m hybridvs.bench SUITE ...`` (see :mod:`hybridvs.bench.cli`)."""

import sys

from hybridvs.bench.cli import main

sys.exit(main())
