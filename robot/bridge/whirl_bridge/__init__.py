"""whirl-bridge: the robot side of the Stretch link (docs/robot-link.md) in Python, with the same
rules as the C++ robot side (`whirl sim serve`): protocol.py and messages.py the messages and their
checks, server.py and handlers.py the loop and the requests, curve.py who may command, backend.py
the robot under it (stretch_backend.py the real Stretch, file_backend.py a playback for tests)."""
