import sys

from curgen.report.cli import main

sys.exit(main())
