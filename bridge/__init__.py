"""The MAVLink bridge: fly a scenario's defenders on ArduPilot vehicles (or the emulator).

Installed as ``stringnet.bridge``; it uses only the public ``stringnet`` API.
"""

import os

# MAVLink 2 for every connection this package makes (pymavlink reads this on import).
os.environ.setdefault("MAVLINK20", "1")
