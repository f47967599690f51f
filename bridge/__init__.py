"""The MAVLink bridge: fly a scenario's defenders on ArduPilot vehicles (or the emulator).

Installed as ``stringnet.bridge``; it uses only the public ``stringnet`` API.
"""
