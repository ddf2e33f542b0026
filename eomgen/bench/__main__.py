"""``python -m eomgen.bench``: the same as ``eomgen bench``."""

import sys

from .run import main

sys.exit(main())
