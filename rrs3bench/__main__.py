"""`python -m rrs3bench` is the `rrs3bench` command."""

import sys

from .cli.main import main

sys.exit(main())
