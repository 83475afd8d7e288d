"""``python -m sprayer_drake.cli``: the ``sprayer-drake`` command."""

import sys

from sprayer_drake.cli.main import main

sys.exit(main())
