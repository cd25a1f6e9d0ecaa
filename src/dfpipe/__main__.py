import sys

from dfpipe.cli import main

sys.exit(main())
