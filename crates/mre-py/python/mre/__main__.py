"""``python -m mre``: the main job (``mre.main``): the El Centro comparison, printed."""

import sys

from . import main

sys.exit(main())
