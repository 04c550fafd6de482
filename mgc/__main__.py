import sys

from mgc.cli import main

sys.exit(main())
