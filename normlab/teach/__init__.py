"""Teaching sessions: the controller, its views, replay and file format, limits, world descriptions, scripted people."""
