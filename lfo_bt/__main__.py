import sys

from lfo_bt.cli import main

sys.exit(main())
