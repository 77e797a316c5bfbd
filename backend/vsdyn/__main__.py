import sys

from vsdyn.cli import main

sys.exit(main())
