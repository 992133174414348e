import sys

from curgen.report.tables import main

sys.exit(main())
