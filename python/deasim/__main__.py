import sys

from deasim.cli import main

sys.exit(main())
