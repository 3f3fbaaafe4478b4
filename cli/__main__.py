"""python -m curvedfold.cli"""

from . import main

main()
