import sys

from rombench.cli import main

sys.exit(main())
