"""`python -m rrs3bench` is the `rrs3bench` command."""

import sys

from .cli import main

sys.exit(main())
