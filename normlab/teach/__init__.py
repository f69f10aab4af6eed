"""Teaching sessions: the controller, its file format and limits, world descriptions, scripted people."""
